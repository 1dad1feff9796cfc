"""The ROM and diagnose from Python give the CLI's numbers, bit for bit."""

import json

import numpy as np
import pandas as pd
import pytest

import rockjoint


def test_a_rom_fitted_in_python_is_the_one_the_cli_fits(cli, table2_path, tmp_path):
    out = tmp_path / "cli-rom.json"
    cli("fit", "--runs", table2_path, "--out", out)
    py = rockjoint.Rom.fit(str(table2_path))
    assert json.loads(py.to_json()) == json.loads(out.read_text())
    assert [s["effect"] for s in py.selection] == py.effects


def test_predictions_equal_rockjoint_predict_bit_for_bit(cli, table2_path, tmp_path):
    rom = rockjoint.Rom.fit(rockjoint.table2())
    path = tmp_path / "rom.json"
    rom.save(path)
    assert rockjoint.Rom.load(path).to_json() == rom.to_json()
    conditions = [(15, 1, 0, 0), (30, 2, 0.5, 20), (45, 4, 0.8, 500), (22.5, 3.3, 0.3, 7)]
    angle, sigma, amp, n = (np.array(c, dtype=float) for c in zip(*conditions))
    pred = rom.predict(angle, sigma, amp, n)
    for i, (a, s, A, N) in enumerate(conditions):
        p = cli("predict", "--rom", path, "--angle", a, "--normal-stress", s,
                "--amplitude", A, "--cycles", N, "--json")
        cli_pred = json.loads(p.stdout)
        assert pred.peak_mpa[i] == cli_pred["peak_mpa"]
        assert pred.residual_mpa[i] == cli_pred["residual_mpa"]
    scalar = rom.predict(30, 2, 0.5, 20)
    assert scalar.peak_mpa == pred.peak_mpa[1]


def test_predictions_broadcast_over_a_million_conditions():
    rom = rockjoint.Rom.fit(rockjoint.table2())
    sigma = np.linspace(0.5, 5.0, 1_000_000)
    pred = rom.predict(30.0, sigma)
    assert pred.peak_mpa.shape == sigma.shape
    # Patton's law and shear-through: strength rises with the normal stress.
    assert np.all(np.diff(pred.peak_mpa) > 0)
    angles, stresses = np.array([[15.0], [45.0]]), np.array([1.0, 2.0, 4.0])
    grid = rom.predict(angles, stresses, 0.5, 100)
    assert grid.peak_mpa.shape == (2, 3)
    for i, a in enumerate(angles[:, 0]):
        for j, s in enumerate(stresses):
            assert grid.peak_mpa[i, j] == rom.predict(a, s, 0.5, 100).peak_mpa


def test_saving_never_overwrites_silently(tmp_path):
    rom = rockjoint.Rom.fit(rockjoint.table2())
    path = tmp_path / "rom.json"
    path.write_text("precious")
    with pytest.raises(rockjoint.RockjointError, match="exists"):
        rom.save(path)
    assert path.read_text() == "precious"
    rom.save(path, overwrite=True)
    assert rockjoint.Rom.load(path).effects == rom.effects


def hidden_degradation_table(path, seed=3):
    """Patton (phi_b 32 deg) on cycled joints whose asperities survive exp(-(N/700)^0.9):
    the generator's form, not the ROM's, with 3 % noise."""
    rng = np.random.default_rng(seed)
    rows = []
    k = 0
    for angle in (15.0, 30.0, 45.0):
        for sigma in (1.0, 2.0, 4.0):
            for amp, n in [(0, 0), (0.5, 20), (0.5, 100), (0.5, 500), (0.8, 200), (0.8, 1000), (0.3, 2000)]:
                survive = np.exp(-((n / 700.0) ** 0.9))
                peak = sigma * np.tan(np.radians(32.0 + angle * survive)) * (1 + 0.03 * rng.standard_normal())
                k += 1
                rows.append(dict(test_id=f"H{k:02d}", angle_deg=angle, normal_stress_mpa=sigma,
                                 amplitude=amp, cycles=n, peak_mpa=round(peak, 4)))
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_diagnose_on_a_hidden_effect_table_gives_the_cli_report(cli, tmp_path):
    path = hidden_degradation_table(tmp_path / "hidden.csv")
    cli_report = json.loads(cli("diagnose", "--measurements", path, "--json").stdout)
    py_report = rockjoint.diagnose(str(path))
    assert py_report == cli_report
    assert py_report["verdict"]["kind"] == "missing_effect"
    assert py_report["verdict"]["effect"] == "asperity_degradation"
    # From a DataFrame the report is the same but for the table's name.
    from_frame = rockjoint.diagnose(pd.read_csv(path))
    assert from_frame["verdict"]["effect"] == "asperity_degradation"
    assert from_frame["candidates"] == cli_report["candidates"]


def two_missing_table(path, seed=5):
    """Two effects hidden at once, in forms unlike the ROM's: a primary angle sheared
    through as exp(-sigma / 7 MPa) and asperities surviving exp(-(N / 700)^0.9)."""
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(60):
        angle = (15.0, 30.0, 45.0)[k % 3]
        sigma = 1.0 + 3.0 * rng.uniform()
        n = (0, 10, 20, 50, 100, 200, 500)[k % 7]
        amp = 0.0 if n == 0 else (0.3, 0.5, 0.8)[k % 3]
        i = angle * np.exp(-sigma / 7.0) * np.exp(-((n / 700.0) ** 0.9))
        peak = sigma * np.tan(np.radians(26.0 + i)) * (1 + 0.03 * rng.standard_normal())
        rows.append(dict(test_id=f"D{k:02d}", angle_deg=angle, normal_stress_mpa=round(sigma, 4),
                         amplitude=amp, cycles=n, peak_mpa=round(peak, 4)))
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_two_missing_effects_are_named_together_as_the_cli_names_them(cli, tmp_path):
    path = two_missing_table(tmp_path / "two.csv")
    cli_report = json.loads(cli("diagnose", "--measurements", path, "--json").stdout)
    py_report = rockjoint.diagnose(str(path))
    assert py_report == cli_report
    v = py_report["verdict"]
    assert v["kind"] == "missing_effect" and v["rule"] == "combination", v["explanation"]
    assert v["effects"] == ["asperity_degradation", "shear_through"]
    # Adding both, the loop ends: nothing more is missing, and the error fell.
    book = tmp_path / "ledger.csv"
    before = rockjoint.compare(str(path), ledger=book)
    after = rockjoint.compare(str(path), effects=v["effects"], ledger=book)
    assert after["rmse_mpa"] < 0.3 * before["rmse_mpa"]
    again = rockjoint.diagnose(str(path), effects=v["effects"])["verdict"]
    assert again["kind"] in ("no_missing_effect", "weak_evidence"), again["explanation"]
    assert rockjoint.ledger(book)["rmse_mpa"].is_monotonic_decreasing


def test_compare_gives_the_cli_report_and_the_ledger_the_cli_line(cli, table2_path, tmp_path):
    table = tmp_path / "lab.csv"
    table.write_bytes(table2_path.read_bytes())
    cli_report = json.loads(cli("compare", "--measurements", table, "--json").stdout)
    py_report = rockjoint.compare(str(table))
    assert py_report == cli_report
    # Both appended to the default ledger beside the table, in one format.
    lines = rockjoint.ledger(tmp_path / "rockjoint-ledger.csv")
    assert len(lines) == 2
    assert lines["rmse_mpa"].tolist() == [cli_report["rmse_mpa"]] * 2
    assert lines["model"].tolist() == ["calibrated"] * 2
    assert cli("ledger", "--ledger", tmp_path / "rockjoint-ledger.csv").returncode == 0


def test_the_workflow_adds_the_missing_effect_and_the_error_falls(tmp_path):
    path = hidden_degradation_table(tmp_path / "hidden.csv")
    book = tmp_path / "ledger.csv"
    before = rockjoint.compare(str(path), ledger=book)
    verdict = rockjoint.diagnose(str(path))["verdict"]
    after = rockjoint.compare(str(path), effects=[verdict["effect"]], ledger=book)
    assert after["rmse_mpa"] < 0.5 * before["rmse_mpa"]
    lines = rockjoint.ledger(book)
    assert lines["effects"].tolist() == ["baseline", "asperity_degradation"]
    assert lines["rmse_mpa"].is_monotonic_decreasing
    # A ROM as fitted from elsewhere, and refitted with an effect added.
    rom = rockjoint.Rom.fit(rockjoint.table2(), effects="shear_through")
    as_fitted = rockjoint.compare(pd.read_csv(path), rom=rom)
    refit = rockjoint.compare(pd.read_csv(path), rom=rom, effects="asperity_degradation",
                              calibrate=True)
    assert as_fitted["model_source"] == "rom:<python>"
    assert refit["rmse_mpa"] < as_fitted["rmse_mpa"]
    with pytest.raises(rockjoint.RockjointError, match="pass calibrate=True"):
        rockjoint.compare(pd.read_csv(path), rom=rom, effects="asperity_degradation")


def test_the_docs_workflow_example_runs_and_the_error_falls(tmp_path):
    import subprocess
    import sys

    from conftest import REPO

    p = subprocess.run([sys.executable, str(REPO / "docs" / "python_workflow.py"), str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "diagnose: missing_effect: shear_through" in p.stdout
    lines = rockjoint.ledger(tmp_path / "rockjoint-ledger.csv")
    assert lines["effects"].tolist() == ["baseline", "shear_through"]
    assert lines["rmse_mpa"].iloc[1] < lines["rmse_mpa"].iloc[0]
    assert rockjoint.Rom.load(tmp_path / "rom.json").effects == ["shear_through"]
