"""Bad inputs raise RockjointError with the CLI's messages, never crash."""

import numpy as np
import pandas as pd
import pytest

import rockjoint


def cli_error(p):
    assert p.returncode != 0
    return p.stderr.strip().removeprefix("error: ")


@pytest.mark.parametrize(
    "kwargs, flags, message",
    [
        (dict(angle_deg=80), ["--angle", 80], "must be in [0, 75) degrees, got 80"),
        (dict(normal_stress_mpa=-2), ["--normal-stress", -2], "must be in (0, 100] MPa, got -2"),
        (dict(resolution="fine"), ["--resolution", "fine"], "got `fine`"),
        (dict(effects=["telekinesis"]), ["--effects", "telekinesis"], "unknown DEM effect `telekinesis`"),
        (dict(max_disp_mm=float("nan")), ["--max-disp-mm", "NaN"], "must be in (0, 50] mm, got NaN"),
    ],
)
def test_a_bad_option_names_its_keyword_with_the_cli_reason(cli, tmp_path, kwargs, flags, message):
    with pytest.raises(rockjoint.RockjointError) as e:
        rockjoint.shear(**kwargs)
    cli_msg = cli_error(cli("shear", *flags, "--out", tmp_path / "x", check=False))
    keyword = next(iter(kwargs))
    py_reason = str(e.value).split(": ", 1)
    cli_reason = cli_msg.split(": ", 1)
    assert py_reason[0] == keyword
    assert py_reason[1] == cli_reason[1], (str(e.value), cli_msg)
    assert message in py_reason[1]


def test_a_misspelt_parameter_is_refused_as_the_cli_refuses_it(cli, tmp_path):
    toml = tmp_path / "typo.toml"
    toml.write_text("[material]\nparticle_frction = 0.3\n")
    cli_msg = cli_error(cli("shear", "--config", toml, "--out", tmp_path / "x", check=False))
    with pytest.raises(rockjoint.RockjointError) as from_file:
        rockjoint.shear(config=toml)
    assert str(from_file.value) == cli_msg
    assert "unknown field `particle_frction`" in cli_msg
    with pytest.raises(rockjoint.RockjointError) as from_dict:
        rockjoint.shear(config={"material": {"particle_frction": 0.3}})
    assert str(from_dict.value).startswith("config: unknown field `particle_frction`")


def test_a_bad_table_names_its_line_and_column_as_the_cli_does(cli, table2_path, tmp_path):
    df = rockjoint.table2()
    df.loc[3, "peak_mpa"] = np.nan
    bad = tmp_path / "nan.csv"
    on_file = df.astype({"peak_mpa": object})
    on_file.loc[3, "peak_mpa"] = "NaN"  # a NaN cell; the empty residuals stay empty
    on_file.to_csv(bad, index=False)
    cli_msg = cli_error(cli("diagnose", "--measurements", bad, check=False))
    with pytest.raises(rockjoint.RockjointError) as from_frame:
        rockjoint.diagnose(df)
    with pytest.raises(rockjoint.RockjointError) as from_file:
        rockjoint.diagnose(bad)
    assert str(from_file.value) == cli_msg
    # Row 3 of the frame is line 5 of its CSV (header on line 1), as in the file.
    assert str(from_frame.value) == cli_msg.replace(str(bad), "DataFrame")
    assert ":5: column `peak_mpa`: `NaN` is not a finite number" in cli_msg

    with pytest.raises(rockjoint.RockjointError, match="missing column `cycles`"):
        rockjoint.Rom.fit(df.drop(columns=["cycles"]))
    with pytest.raises(rockjoint.RockjointError, match="unknown effect `telekinesis`"):
        rockjoint.Rom.fit(rockjoint.table2(), effects=["telekinesis"])


def test_bad_conditions_and_rom_files_are_errors(tmp_path):
    rom = rockjoint.Rom.fit(rockjoint.table2(), effects="shear_through")
    with pytest.raises(rockjoint.RockjointError, match=r"normal_stress_mpa\[1\]"):
        rom.predict([30, 30], [2, -1])
    with pytest.raises(rockjoint.RockjointError, match="not a valid ROM file"):
        rockjoint.Rom.from_json("{}")
    with pytest.raises(rockjoint.RockjointError, match="cannot read"):
        rockjoint.Rom.load(tmp_path / "none.json")
    with pytest.raises(rockjoint.RockjointError, match="amplitude: must be a fraction"):
        rockjoint.cyclic(amplitude=1.5, cycles=2)
    with pytest.raises(rockjoint.RockjointError, match="cycles: must be a whole number"):
        rockjoint.cyclic(amplitude=0.5, cycles=-1)
