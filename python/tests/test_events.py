"""A test driven event by event, and its checkpoints: the same bits as an uninterrupted
run, resumable by the CLI, and CLI checkpoints resumable from Python."""

import json

import pytest

import rockjoint

COARSE = dict(angle_deg=30, normal_stress_mpa=2, resolution="coarse", seed=1, max_disp_mm=1.0)


def test_events_come_in_order_and_end_with_the_runs_bits(cache_dir):
    whole = rockjoint.shear(**COARSE, cache=cache_dir)
    t = rockjoint.Test.direct(**COARSE, cache=cache_dir)
    assert t.kind == "direct" and not t.finished
    events = list(t)
    kinds = [e["kind"] for e in events]
    assert kinds[0] == "consolidated" and kinds[-1] == "finished"
    assert set(kinds[1:-1]) == {"point"}
    points = [e for e in events if e["kind"] == "point"]
    assert len(points) == len(whole.curve)
    # The CSV rounds to 6 decimals; the events carry the full value.
    assert [p["shear_stress_mpa"] for p in points] == pytest.approx(
        whole.curve["shear_stress_mpa"].tolist(), abs=5e-7)
    assert all(a["step"] < b["step"] for a, b in zip(points, points[1:]))
    r = t.result()
    assert r.state_hash == whole.state_hash == t.state_hash
    assert t.next_event()["kind"] == "finished"


def test_a_checkpoint_saved_from_python_resumes_in_the_cli_to_the_same_bits(cli, cache_dir, tmp_path):
    whole = rockjoint.shear(**COARSE, cache=cache_dir)
    t = rockjoint.Test.direct(**COARSE, cache=cache_dir)
    for event in t:
        if event["kind"] == "point" and event["shear_disp_mm"] > 0.4:
            break
    saved = tmp_path / "half.rjck"
    t.save_checkpoint(saved)
    with pytest.raises(rockjoint.RockjointError, match="exists"):
        t.save_checkpoint(saved)
    out = tmp_path / "resumed"
    cli("shear", "--resume", saved, "--out", out)
    assert json.loads((out / "summary.json").read_text())["state_hash"] == whole.state_hash
    # And from Python, with another thread count.
    again = rockjoint.Test.load_checkpoint(saved, threads=1)
    assert again.step == t.step and again.state_hash == t.state_hash
    assert again.result().state_hash == whole.state_hash


def test_a_cli_cyclic_checkpoint_resumes_from_python(cli, cache_dir, tmp_path):
    out = tmp_path / "cli"
    cli("cyclic", "--angle", 30, "--normal-stress", 2, "--resolution", "coarse", "--seed", 1,
        "--max-disp-mm", 1.0, "--amplitude", 0.5, "--cycles", 2, "--peak-mpa", 2.5,
        "--cache-dir", cache_dir, "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    t = rockjoint.Test.load_checkpoint(out / "checkpoint.rjck")
    assert t.kind == "cyclic"
    assert t.state_hash == summary["cyclic"]["state_hash_after_cycling"]
    r = t.result()
    assert r.state_hash == summary["state_hash"]
    assert r.summary["cyclic"]["cycles_completed"] == 2


def test_cyclic_events_report_each_cycle(cache_dir):
    t = rockjoint.Test.cyclic(**COARSE, amplitude=0.5, cycles=2, peak_mpa=2.5, cache=cache_dir)
    cycles = [e for e in t if e["kind"] == "cycle"]
    assert [c["cycle"] for c in cycles] == [1, 2]
    for c in cycles:
        assert c["stress_max_mpa"] == pytest.approx(0.5 * 2.5, rel=0.1)
        assert c["disp_max_mm"] > c["disp_min_mm"]
        # The joint's contacts slip to and fro in every cycle (docs/cyclic-damage.md).
        assert c["joint_work_j"] > 0
    whole = rockjoint.cyclic(**COARSE, amplitude=0.5, cycles=2, peak_mpa=2.5, cache=cache_dir)
    assert t.result().state_hash == whole.state_hash


def test_damaged_checkpoints_are_refused_with_the_reason(tmp_path, cache_dir):
    t = rockjoint.Test.direct(**COARSE, cache=cache_dir)
    t.next_event()
    data = bytearray(t.checkpoint())
    with pytest.raises(rockjoint.RockjointError, match="checkpoint"):
        rockjoint.Test.from_checkpoint(b"not a checkpoint")
    data[len(data) // 2] ^= 0xFF
    bad = tmp_path / "bad.rjck"
    bad.write_bytes(bytes(data))
    with pytest.raises(rockjoint.RockjointError, match=str(bad)):
        rockjoint.Test.load_checkpoint(bad)
    with pytest.raises(rockjoint.RockjointError, match="cannot read"):
        rockjoint.Test.load_checkpoint(tmp_path / "missing.rjck")
