//! `rockjoint sweep merge`: the shards of one plan joined into the table the unsharded
//! sweep writes, byte for byte.

use super::directory::{open_dir, read_json, table_csv, write_json, RunRecord, SweepInfo};
use crate::io::output::write_atomic;
use crate::InputError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `sweep merge`: joins shard directories of one plan.
pub fn merge(out: &Path, force: bool, shards: &[PathBuf]) -> anyhow::Result<()> {
    let mut plan: Option<(SweepInfo, String)> = None;
    let mut seen = Vec::new();
    let mut records: BTreeMap<String, RunRecord> = BTreeMap::new();
    for dir in shards {
        let info: SweepInfo = read_json(&dir.join("sweep.json")).ok_or_else(|| {
            InputError(format!(
                "{}: not a sweep directory (no sweep.json)",
                dir.display()
            ))
        })?;
        let text = std::fs::read_to_string(dir.join("plan.toml"))
            .map_err(|e| InputError(format!("{}: plan.toml: {e}", dir.display())))?;
        match &plan {
            None => plan = Some((info.clone(), text)),
            Some((first, _)) if first.plan_hash != info.plan_hash => {
                return Err(InputError(format!(
                    "{}: a shard of plan {}, the others are of plan {}",
                    dir.display(),
                    info.plan_hash,
                    first.plan_hash
                ))
                .into())
            }
            _ => {}
        }
        seen.push(info.shard);
        let entries = std::fs::read_dir(dir.join("results"))
            .map_err(|e| InputError(format!("{}: results: {e}", dir.display())))?;
        for e in entries.flatten() {
            if let Some(r) = read_json::<RunRecord>(&e.path()) {
                records.insert(r.condition.test_id.clone(), r);
            }
        }
    }
    let (info, text) = plan.ok_or_else(|| InputError("no shard directories given".into()))?;
    // The shards must be 1..N of one N, each once (or one unsharded sweep).
    let n = info.shard.map_or(1, |s| s[1]);
    let mut ks: Vec<usize> = seen.iter().map(|s| s.map_or(1, |s| s[0])).collect();
    ks.sort_unstable();
    if seen.iter().any(|s| s.map_or(1, |s| s[1]) != n) || ks != (1..=n).collect::<Vec<_>>() {
        return Err(InputError(format!(
            "shards {seen:?} are not the slices 1/{n} .. {n}/{n} of one plan, each once"
        ))
        .into());
    }
    if records.len() != info.conditions {
        return Err(InputError(format!(
            "the shards hold {} of the plan's {} runs: finish them first",
            records.len(),
            info.conditions
        ))
        .into());
    }
    let merged = SweepInfo {
        shard: None,
        ..info
    };
    open_dir(out, &merged, &text, force)?;
    for r in records.values() {
        write_json(
            &out.join("results")
                .join(format!("{}.json", r.condition.test_id)),
            r,
        )?;
    }
    let all: Vec<RunRecord> = records.into_values().collect();
    write_atomic(&out.join("table.csv"), &table_csv(&all)?)?;
    println!("{} runs in {}", all.len(), out.join("table.csv").display());
    Ok(())
}
