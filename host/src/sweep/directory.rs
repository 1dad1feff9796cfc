//! A sweep's output directory: `sweep.json` (which plan and shard it holds), one
//! `results/<test_id>.json` per finished run, and `table.csv`.

use crate::io::output::{write_atomic, OutputDir};
use crate::io::plan::Condition;
use crate::InputError;
use rockjoint_run::measurements::residual_strength_mpa;
use std::path::Path;

/// `sweep.json`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct SweepInfo {
    pub plan_hash: String,
    pub conditions: usize,
    /// `[K, N]`, or none for the whole plan.
    pub shard: Option<[usize; 2]>,
}

/// One finished run.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct RunRecord {
    pub condition: Condition,
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    /// Every crack of the run, at its end (after the post-cycling shear of a cyclic run).
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    /// The cracks made up to the end of the last cycle (the paper's Figs. 11-16): none for a
    /// direct test; absent from the records of earlier versions, an empty cell in the table.
    #[serde(default)]
    pub cycling_cracks_tensile: Option<u64>,
    #[serde(default)]
    pub cycling_cracks_shear: Option<u64>,
    /// Of the cracks made while cycling, those at the subordinate and at the primary
    /// asperities (the rest are in the bulk): where Figs. 11-15 place them.
    #[serde(default)]
    pub cycling_cracks_subordinate: Option<u64>,
    #[serde(default)]
    pub cycling_cracks_primary: Option<u64>,
    /// The direct peak the cyclic bounds came from (cyclic runs).
    pub direct_peak_mpa: Option<f64>,
    pub state_hash: String,
    /// `complete` or `failed: <why>`.
    pub status: String,
}

pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Option<T> {
    std::fs::read(path)
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok())
}

pub fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> anyhow::Result<()> {
    write_atomic(path, serde_json::to_string_pretty(v)?.as_bytes())
}

/// Checks (or claims) a sweep directory for `info`.
pub fn open_dir(out: &Path, info: &SweepInfo, plan_text: &str, force: bool) -> anyhow::Result<()> {
    let marker = out.join("sweep.json");
    if out.exists() {
        match read_json::<SweepInfo>(&marker) {
            Some(existing) if existing == *info && !force => return Ok(()), // resume
            Some(existing) if !force => {
                return Err(InputError(format!(
                    "--out {}: holds a sweep of {} (plan {}, shard {:?}), not of this plan \
                     ({}, shard {:?}); use a new directory, or --force to start over",
                    out.display(),
                    existing.conditions,
                    existing.plan_hash,
                    existing.shard,
                    info.plan_hash,
                    info.shard
                ))
                .into())
            }
            _ => {
                OutputDir::check(out, force)?;
            }
        }
        if force {
            for sub in ["results", "directs"] {
                let d = out.join(sub);
                if d.exists() {
                    std::fs::remove_dir_all(&d)?;
                }
            }
        }
    }
    std::fs::create_dir_all(out.join("results"))?;
    std::fs::create_dir_all(out.join("directs"))?;
    write_atomic(&out.join("plan.toml"), plan_text.as_bytes())?;
    write_json(&marker, info)?;
    Ok(())
}

/// `table.csv`: the measurement format, completed runs only, in plan order.
pub fn table_csv(records: &[RunRecord]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // The measurement format's columns, then what a run adds.
    let extra = [
        "residual_mpa",
        "cracks_tensile",
        "cracks_shear",
        "cycling_cracks_tensile",
        "cycling_cracks_shear",
        "cycling_cracks_subordinate",
        "cycling_cracks_primary",
        "specimen",
        "effects",
    ];
    w.write_record(rockjoint_run::measurements::REQUIRED.iter().chain(&extra))?;
    let mut sorted: Vec<&RunRecord> = records.iter().filter(|r| r.status == "complete").collect();
    sorted.sort_by(|a, b| a.condition.test_id.cmp(&b.condition.test_id));
    for r in sorted {
        let c = &r.condition;
        w.write_record([
            c.test_id.clone(),
            format!("{}", c.angle_deg),
            format!("{}", c.normal_stress_mpa),
            format!("{}", c.amplitude),
            c.cycles.to_string(),
            format!("{:.6}", r.peak_mpa),
            format!("{:.6}", residual_strength_mpa(r.residual_mpa)),
            r.cracks_tensile.to_string(),
            r.cracks_shear.to_string(),
            r.cycling_cracks_tensile
                .map_or(String::new(), |n| n.to_string()),
            r.cycling_cracks_shear
                .map_or(String::new(), |n| n.to_string()),
            r.cycling_cracks_subordinate
                .map_or(String::new(), |n| n.to_string()),
            r.cycling_cracks_primary
                .map_or(String::new(), |n| n.to_string()),
            match c.band.as_deref() {
                Some(b) if b != "none" => format!("{} band {b} seed {}", c.resolution, c.seed),
                _ => format!("{} seed {}", c.resolution, c.seed),
            },
            c.effects.join("+"),
        ])?;
    }
    Ok(w.into_inner()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::plan::Plan;

    #[test]
    fn the_table_reads_back_with_a_residual_just_below_zero_as_zero() {
        // A sheared-through 45 deg / 2 MPa joint's loose discs left a mean stress of
        // -0.013 MPa at the end of one run of the surrogate sweep.
        let plan = Plan::parse(
            Path::new("plan.toml"),
            "[defaults]\nresolution = \"coarse\"\n[grid]\nangle_deg = [45.0]\n\
             normal_stress_mpa = [2.0]\n",
        )
        .unwrap();
        let record = |residual_mpa: f64| RunRecord {
            condition: plan.conditions[0].clone(),
            peak_mpa: 3.726,
            residual_mpa,
            cracks_tensile: 300,
            cracks_shear: 4,
            cycling_cracks_tensile: Some(0),
            cycling_cracks_shear: Some(0),
            cycling_cracks_subordinate: Some(0),
            cycling_cracks_primary: Some(0),
            direct_peak_mpa: None,
            state_hash: "0".into(),
            status: "complete".into(),
        };
        for (mean, strength) in [(-0.013, 0.0), (0.228, 0.228)] {
            let csv = table_csv(&[record(mean)]).unwrap();
            let table =
                rockjoint_run::measurements::Table::parse(Path::new("table.csv"), &csv).unwrap();
            assert_eq!(table.rows[0].observation.residual_mpa, Some(strength));
        }
    }
}
