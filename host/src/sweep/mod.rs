//! `rockjoint sweep`: many runs from a plan into one strength table.
//!
//! A plan ([`crate::io::plan`]) lists conditions. A condition with `cycles = 0` is a direct
//! shear test; one with `cycles > 0` is a cyclic test whose bounds come from the direct
//! peak of the same specimen (same angle, stress, seed, resolution, displacement), which the
//! sweep runs once per specimen. Runs execute side by side on `--threads` workers, each on
//! one thread with the serial executor, so every result is independent of the schedule.
//!
//! The output directory holds `plan.toml` (a copy), `sweep.json` (the plan's hash and the
//! shard), `results/<test_id>.json` per finished run, `directs/<key>.json` per direct peak,
//! and `table.csv` in the measurement format (`fit` and `compare` read it directly).
//! Running again on the same directory resumes: finished runs are not redone. A directory
//! of a different plan or shard is refused. `--shard K/N` runs the conditions whose index
//! is `K - 1` modulo `N`; `rockjoint sweep merge --out DIR SHARD...` joins the shards into
//! the table the unsharded sweep writes (byte for byte).

mod directory;
mod merge;

use crate::args::parse_resolution;
use crate::io::output::write_atomic;
use crate::io::plan::{Condition, Plan};
use crate::specimen::{build_specimen, warm_packings};
use crate::InputError;
use clap::{Args, Subcommand};
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_run::exec::Rayon;
use rockjoint_run::packing_cache::PackingCache;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

use directory::{open_dir, read_json, write_json};
pub use directory::{table_csv, RunRecord, SweepInfo};

#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The plan (TOML): a `[grid]` table and/or `[[run]]` entries.
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Sweep directory (new, or one of the same plan to resume).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run one slice K/N of the plan (1 <= K <= N), e.g. for a Slurm job array.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Start over in an existing --out directory (its results are deleted).
    #[arg(long)]
    pub force: bool,
    /// Where generated packings are cached (default: ~/.cache/rockjoint).
    #[arg(long = "cache-dir")]
    pub cache_dir: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
pub enum SweepCommand {
    /// Join shard directories of one plan into one table.
    Merge {
        /// Directory for the merged sweep.
        #[arg(long)]
        out: PathBuf,
        /// Replace the results in an existing non-empty --out directory.
        #[arg(long)]
        force: bool,
        /// The shard directories.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
}

/// What identifies a specimen's direct test.
fn direct_key(c: &Condition) -> String {
    let mut key = format!(
        "{}deg-{}mpa-seed{}-{}-{}mm",
        c.angle_deg,
        c.normal_stress_mpa,
        c.seed,
        c.resolution.replace(' ', "_"),
        c.max_disp_mm
    );
    for e in &c.effects {
        key.push('-');
        key.push_str(e);
    }
    key
}

fn parse_shard(s: &str) -> Result<[usize; 2], InputError> {
    let err = || InputError(format!("--shard: expected K/N with 1 <= K <= N, got `{s}`"));
    let (k, n) = s.split_once('/').ok_or_else(err)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| err())?,
        n.trim().parse().map_err(|_| err())?,
    );
    if k == 0 || k > n {
        return Err(err());
    }
    Ok([k, n])
}

fn params(base: &RunParams, c: &Condition) -> Result<RunParams, InputError> {
    let mut p = *base;
    p.specimen.angle_deg = c.angle_deg;
    p.loading.normal_stress_pa = c.normal_stress_mpa * 1e6;
    p.specimen.seed = c.seed;
    p.specimen.radius_factor = parse_resolution(&c.resolution)?.0;
    p.loading.max_disp_m = c.max_disp_mm * 1e-3;
    crate::args::apply_effects(&mut p, &c.effects)?;
    if let Some(r) = c
        .reversal
        .as_deref()
        .and_then(rockjoint_core::params::Reversal::from_name)
    {
        p.loading.reversal = r;
    }
    p.validate()
        .map_err(|e| InputError(format!("condition {}: {e}", c.test_id)))?;
    Ok(p)
}

/// The `sweep` subcommand.
pub fn run(args: &SweepArgs) -> anyhow::Result<()> {
    if let Some(SweepCommand::Merge { out, force, shards }) = &args.command {
        return merge::merge(out, *force, shards);
    }
    let plan_path = args
        .plan
        .as_ref()
        .ok_or_else(|| InputError("--plan: required".into()))?;
    let out = args
        .out
        .as_ref()
        .ok_or_else(|| InputError("--out: required".into()))?;
    let plan_text = std::fs::read_to_string(plan_path)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", plan_path.display())))?;
    let plan = Plan::parse(plan_path, &plan_text)?;
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let base = match &plan.config {
        Some(c) => rockjoint_run::config::load(c)?,
        None => RunParams::default(),
    };
    // Check every condition before any work.
    for c in &plan.conditions {
        params(&base, c)?;
    }
    if args.threads == Some(0) {
        return Err(InputError("--threads: must be at least 1".into()).into());
    }
    let info = SweepInfo {
        plan_hash: format!("{:016x}", plan.hash),
        conditions: plan.conditions.len(),
        shard,
    };
    open_dir(out, &info, &plan_text, args.force)?;
    let mine: Vec<&Condition> = plan
        .conditions
        .iter()
        .enumerate()
        .filter(|(i, _)| shard.is_none_or(|[k, n]| i % n == k - 1))
        .map(|(_, c)| c)
        .collect();
    let cache = PackingCache::new(
        args.cache_dir
            .clone()
            .unwrap_or_else(PackingCache::default_dir),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| anyhow::anyhow!("thread pool: {e}"))?;

    // Which runs are still to do.
    let result_path = |c: &Condition| out.join("results").join(format!("{}.json", c.test_id));
    let todo: Vec<&Condition> = mine
        .iter()
        .copied()
        .filter(|c| read_json::<RunRecord>(&result_path(c)).is_none_or(|r| r.condition != **c))
        .collect();
    let mut keys: BTreeMap<String, &Condition> = BTreeMap::new();
    for c in &todo {
        keys.entry(direct_key(c)).or_insert(c);
    }
    let direct_path = |key: &str| out.join("directs").join(format!("{key}.json"));
    let directs_todo: Vec<(&String, &&Condition)> = keys
        .iter()
        .filter(|(k, c)| {
            read_json::<RunRecord>(&direct_path(k))
                .is_none_or(|r| direct_key(&r.condition) != direct_key(c))
        })
        .collect();
    eprintln!(
        "sweep: {} conditions in this {}, {} done, {} to run ({} direct peaks)",
        mine.len(),
        if shard.is_some() { "shard" } else { "plan" },
        mine.len() - todo.len(),
        todo.len(),
        directs_todo.len()
    );
    let bar = crate::progress::progress_bar((directs_todo.len() + todo.len()) as u64, "runs");
    bar.set_message("sweep");

    let warm: Vec<RunParams> = directs_todo
        .iter()
        .map(|(_, c)| params(&base, c))
        .collect::<Result<_, _>>()?;
    warm_packings(&warm, &Rayon::new(args.threads.unwrap_or(0))?, &cache)?;

    let errors = Mutex::new(Vec::<String>::new());
    // Phase 1: the direct test of every specimen.
    pool.scope(|s| {
        for (key, c) in &directs_todo {
            let (base, cache, bar, errors) = (&base, &cache, &bar, &errors);
            let path = direct_path(key);
            s.spawn(move |_| {
                let r = direct_run(base, c, cache).and_then(|rec| write_json(&path, &rec));
                if let Err(e) = r {
                    if let Ok(mut v) = errors.lock() {
                        v.push(format!("{}: {e:#}", c.test_id));
                    }
                }
                bar.inc(1);
            });
        }
    });
    // Phase 2: every condition (a direct one copies its specimen's direct test).
    pool.scope(|s| {
        for c in &todo {
            let (base, cache, bar, errors) = (&base, &cache, &bar, &errors);
            let direct = read_json::<RunRecord>(&direct_path(&direct_key(c)));
            let path = result_path(c);
            s.spawn(move |_| {
                let r = match direct {
                    None => Err(anyhow::anyhow!("its direct test did not complete")),
                    Some(d) => condition_run(base, c, &d, cache),
                }
                .and_then(|rec| write_json(&path, &rec));
                if let Err(e) = r {
                    if let Ok(mut v) = errors.lock() {
                        v.push(format!("{}: {e:#}", c.test_id));
                    }
                }
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    let errors = errors.into_inner().unwrap_or_default();
    for e in &errors {
        eprintln!("error: {e}");
    }
    let records: Vec<RunRecord> = mine
        .iter()
        .filter_map(|c| read_json(&result_path(c)))
        .collect();
    write_atomic(&out.join("table.csv"), &table_csv(&records)?)?;
    println!(
        "{} of {} runs in {}",
        records.len(),
        mine.len(),
        out.join("table.csv").display()
    );
    if !errors.is_empty() {
        anyhow::bail!("{} runs failed (run again to retry them)", errors.len());
    }
    Ok(())
}

/// The direct test of a condition's specimen.
fn direct_run(base: &RunParams, c: &Condition, cache: &PackingCache) -> anyhow::Result<RunRecord> {
    let p = params(base, c)?;
    let pool1 = Rayon::new(1)?;
    let mut spec = build_specimen(&p, &pool1, Some(cache))?;
    let r = rockjoint_run::shear_test::direct::run_direct(&mut spec, &p, &Serial, |_| {})?;
    let tally = spec.world.state.cracks;
    Ok(RunRecord {
        condition: Condition {
            amplitude: 0.0,
            cycles: 0,
            ..c.clone()
        },
        peak_mpa: r.peak_mpa,
        residual_mpa: r.residual_mpa,
        cracks_tensile: tally.tensile,
        cracks_shear: tally.shear,
        direct_peak_mpa: None,
        state_hash: format!("{:016x}", r.state_hash),
        status: match r.error {
            None => "complete".into(),
            Some(e) => format!("failed: {e}"),
        },
    })
}

/// A condition's run, given its specimen's direct test.
fn condition_run(
    base: &RunParams,
    c: &Condition,
    direct: &RunRecord,
    cache: &PackingCache,
) -> anyhow::Result<RunRecord> {
    if c.cycles == 0 {
        return Ok(RunRecord {
            condition: c.clone(),
            ..direct.clone()
        });
    }
    if direct.status != "complete" {
        anyhow::bail!("its direct test {}", direct.status);
    }
    let p = params(base, c)?;
    let spec_c = CyclicSpec {
        amplitude: c.amplitude,
        direct_peak_pa: direct.peak_mpa * 1e6,
        cycles: c.cycles,
        lower_bound: LowerBound::Zero,
    };
    let pool1 = Rayon::new(1)?;
    let mut spec = build_specimen(&p, &pool1, Some(cache))?;
    let r =
        rockjoint_run::shear_test::cyclic::run_cyclic(&mut spec, &p, &spec_c, &Serial, |_, _| {})?;
    let tally = spec.world.state.cracks;
    Ok(RunRecord {
        condition: c.clone(),
        peak_mpa: r.run.peak_mpa,
        residual_mpa: r.run.residual_mpa,
        cracks_tensile: tally.tensile,
        cracks_shear: tally.shear,
        direct_peak_mpa: Some(direct.peak_mpa),
        state_hash: format!("{:016x}", r.run.state_hash),
        status: match r.run.error {
            None => "complete".into(),
            Some(e) => format!("failed: {e}"),
        },
    })
}
