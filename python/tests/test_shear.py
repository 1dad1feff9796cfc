"""Shear tests from Python give the CLI's bits: the same state hash, summary and curve."""

import json
import threading

import pandas as pd
import pytest

import rockjoint

COARSE = dict(angle_deg=30, normal_stress_mpa=2, resolution="coarse", seed=1, max_disp_mm=1.0)
FLAGS = ["--angle", 30, "--normal-stress", 2, "--resolution", "coarse", "--seed", 1,
         "--max-disp-mm", 1.0]


def test_a_direct_test_has_the_cli_state_hash_summary_and_files(cli, cache_dir, tmp_path):
    r = rockjoint.shear(**COARSE, cache=cache_dir)
    out = tmp_path / "cli"
    cli("shear", *FLAGS, "--cache-dir", cache_dir, "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    assert r.state_hash == summary["state_hash"]
    assert len(r.state_hash) == 16
    for key in ["peak_mpa", "residual_mpa", "cracks_tensile", "cracks_shear", "steps",
                "particles", "bonds", "params"]:
        assert r.summary[key] == summary[key], key
    pd.testing.assert_frame_equal(r.curve, pd.read_csv(out / "curve.csv"))
    pd.testing.assert_frame_equal(r.cracks, pd.read_csv(out / "cracks.csv"))
    assert r.peak_mpa > 0 and len(r.curve) > 10


def test_a_cyclic_test_has_the_cli_state_hash_and_cycles(cli, cache_dir, tmp_path):
    cyc = dict(amplitude=0.5, cycles=2, peak_mpa=2.5, reversal="instant")
    r = rockjoint.cyclic(**COARSE, **cyc, cache=cache_dir)
    out = tmp_path / "cli"
    cli("cyclic", *FLAGS, "--amplitude", 0.5, "--cycles", 2, "--peak-mpa", 2.5,
        "--reversal", "instant", "--cache-dir", cache_dir, "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    assert r.state_hash == summary["state_hash"]
    assert r.summary["cyclic"] == summary["cyclic"]
    assert r.summary["cyclic"]["cycles_completed"] == 2
    assert r.summary["cyclic"]["reversal"] == "instant"
    pd.testing.assert_frame_equal(r.cycles, pd.read_csv(out / "cycles.csv"))
    pd.testing.assert_frame_equal(r.curve, pd.read_csv(out / "curve.csv"))


def test_the_thread_count_and_the_packing_cache_change_no_bit(cache_dir):
    one = rockjoint.shear(**COARSE, threads=1, cache=False)
    two = rockjoint.shear(**COARSE, threads=2, cache=cache_dir)
    assert one.state_hash == two.state_hash
    assert one.summary["threads"] == 1 and two.summary["threads"] == 2


def test_a_config_dict_sets_parameters_as_a_toml_file_does(cli, cache_dir, tmp_path):
    toml = tmp_path / "soft.toml"
    toml.write_text("[material]\nparticle_friction = 0.3\n")
    from_dict = rockjoint.shear(**COARSE, config={"material": {"particle_friction": 0.3}},
                                cache=cache_dir)
    from_file = rockjoint.shear(**COARSE, config=toml, cache=cache_dir)
    default = rockjoint.shear(**COARSE, cache=cache_dir)
    assert from_dict.state_hash == from_file.state_hash
    assert from_dict.state_hash != default.state_hash
    assert from_dict.summary["params"]["material"]["particle_friction"] == 0.3


def test_progress_is_reported_and_a_failing_callback_raises(cache_dir):
    seen = []
    rockjoint.shear(**COARSE, cache=cache_dir, progress=lambda s, d, t: seen.append((s, d, t)))
    assert seen and seen[0][0] == "shearing" and seen[-1][2] == pytest.approx(1.0)
    assert seen[-1][1] > 0.9 * seen[-1][2]

    def stop(*_):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        rockjoint.shear(**COARSE, cache=cache_dir, progress=stop)


def test_the_gil_is_released_while_the_dem_runs(cache_dir):
    done = threading.Event()
    ticks = 0

    def work():
        rockjoint.shear(**COARSE, cache=cache_dir, threads=1)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
    t.join()
    # Holding the GIL for the whole run would leave this loop a handful of turns at most.
    assert ticks > 10_000
