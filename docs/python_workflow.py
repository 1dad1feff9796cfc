"""Model vs measurement from Python, on the paper's Table 2 (bundled with the package):
compare -> diagnose -> add the missing effect -> the ledger, then a ROM and one DEM run.

    python docs/python_workflow.py [OUT_DIR]

Every number below is also what the CLI prints for the same commands (docs/python.md).
"""

import pathlib
import sys
import tempfile

import numpy as np

import rockjoint

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="rockjoint-"))
out.mkdir(parents=True, exist_ok=True)

# The lab's table: the measurement format (test_id, angle_deg, normal_stress_mpa,
# amplitude, cycles, peak_mpa[, residual_mpa], any other column). A DataFrame works as
# well as a file; a file gets its ledger beside it, as with the CLI.
lab = out / "table2.csv"
rockjoint.table2().to_csv(lab, index=False)
book = out / "rockjoint-ledger.csv"

# 1. Where does the model fail? Patton's law, calibrated to the table.
before = rockjoint.compare(lab, ledger=book)
print(f"baseline: RMSE {before['rmse_mpa']:.3f} MPa, MAPE {before['mape_pct']:.1f} %")
for t in before["trends"]:
    print(f"  residual vs {t['covariate']:<18} slope {t['slope_mpa_per_unit']:+.3f}, p = {t['p_value']:.2g}")

# 2. Which physical effect is missing? The verdict says which and why, with its numbers.
report = rockjoint.diagnose(lab)
verdict = report["verdict"]
print(f"diagnose: {verdict['kind']}: {verdict['effect']}")
print(f"  {verdict['explanation']}")

# 3. Add it, and compare again: the ledger gets a second line.
effects = [verdict["effect"]] if verdict["effect"] else []
after = rockjoint.compare(lab, effects=effects, ledger=book)
print(f"with {'+'.join(effects) or 'nothing'}: RMSE {after['rmse_mpa']:.3f} MPa")

# 4. The ledger: the error, model after model.
print(rockjoint.ledger(book)[["model", "effects", "rmse_mpa", "mape_pct"]].to_string(index=False))

# 5. The ROM with that effect, saved as the CLI's rom.json, evaluated over a grid at once.
rom = rockjoint.Rom.fit(lab, effects=effects)
rom.save(out / "rom.json", overwrite=True)
sigma = np.linspace(0.5, 5.0, 10)
pred = rom.predict(angle_deg=30.0, normal_stress_mpa=sigma)
print(f"{rom.describe()}: peak at 30 deg, 0.5-5 MPa:", np.round(pred.peak_mpa, 3))

# 6. One DEM direct shear test (coarse, to 2 mm: seconds), its curve as a DataFrame.
r = rockjoint.shear(angle_deg=30, normal_stress_mpa=2, resolution="coarse", max_disp_mm=2.0)
print(f"DEM 30 deg / 2 MPa (coarse, 2 mm): peak {r.peak_mpa:.3f} MPa, state {r.state_hash}")
r.curve.to_csv(out / "curve.csv", index=False)
print(f"files in {out}")
