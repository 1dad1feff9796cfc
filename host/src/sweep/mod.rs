//! `rockjoint sweep`: many runs from a plan into one strength table.
//!
//! A plan ([`crate::io::plan`]) lists conditions. A condition with `cycles = 0` is a direct
//! shear test; one with `cycles > 0` is a cyclic test whose bounds come from the direct
//! peak of the same specimen (same angle, stress, seed, resolution, displacement), which the
//! sweep runs once per specimen. The cyclic conditions of one specimen, amplitude and
//! reversal are one chain ([`rockjoint_run::series`]): cycled once to the largest count,
//! each smaller count shearing on from a copy (the same bits as its own run). Runs execute
//! side by side on `--threads` workers, each on one thread with the serial executor, so
//! every result is independent of the schedule.
//!
//! The output directory holds `plan.toml` (a copy), `sweep.json` (the plan's hash and the
//! shard), `results/<test_id>.json` per finished run, `directs/<key>.json` per direct peak,
//! and `table.csv` in the measurement format (`fit` and `compare` read it directly).
//! Running again on the same directory resumes: finished runs are not redone. A directory
//! of a different plan or shard is refused. `--shard K/N` runs the chains and direct
//! tests (shard units, numbered in plan order) whose index is `K - 1` modulo `N`, so that
//! no two shards cycle one specimen; `rockjoint sweep merge --out DIR SHARD...` joins the
//! shards into the table the unsharded sweep writes (byte for byte).

mod directory;
mod merge;

use crate::args::{parse_resolution, resolution_base};
use crate::io::output::write_atomic;
use crate::io::plan::{Condition, Plan};
use crate::specimen::{build_specimen, warm_packings};
use crate::InputError;
use clap::{Args, Subcommand};
use rockjoint_core::cracks::Region;
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_run::exec::Rayon;
use rockjoint_run::packing_cache::PackingCache;
use rockjoint_run::series::{grow_chain, Cost};
use rockjoint_run::shear_test::CyclicResult;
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
    if let Some(b) = &c.band {
        key.push_str(&format!("-band-{}", b.replace(' ', "_")));
    }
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

/// What every condition starts from: the plan's configuration, read once.
#[derive(Clone, Debug, Default)]
struct Base {
    /// The file and its text.
    config: Option<(PathBuf, String)>,
}

impl Base {
    fn of(plan: &Plan) -> Result<Base, InputError> {
        let config = match &plan.config {
            Some(path) => Some((
                path.clone(),
                std::fs::read_to_string(path)
                    .map_err(|e| InputError(format!("{}: cannot read: {e}", path.display())))?,
            )),
            None => None,
        };
        Ok(Base { config })
    }
}

/// A condition's parameters: its resolution's set, the plan's configuration over it, then
/// the condition's own values (its resolution's discs over the configuration's).
fn params(base: &Base, c: &Condition) -> Result<RunParams, InputError> {
    let (set, _) = resolution_base(&c.resolution)?;
    let mut p = match &base.config {
        Some((path, text)) => rockjoint_run::config::parse_over(text, &set)
            .map_err(|e| InputError(format!("{}: {e}", path.display())))?,
        None => set,
    };
    p.specimen.angle_deg = c.angle_deg;
    p.loading.normal_stress_pa = c.normal_stress_mpa * 1e6;
    p.specimen.seed = c.seed;
    p.specimen.radius_factor = set.specimen.radius_factor;
    match c.band.as_deref() {
        Some("none") => p.specimen.band_radius_factor = 0.0,
        Some(b) => p.specimen.band_radius_factor = parse_resolution(b)?.0,
        None => {}
    }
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
    let base = Base::of(&plan)?;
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
    let units = unit_indices(&plan.conditions);
    let mine: Vec<&Condition> = plan
        .conditions
        .iter()
        .zip(&units)
        .filter(|(_, &u)| shard.is_none_or(|[k, n]| u % n == k - 1))
        .map(|(c, _)| c)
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
    let chains = chains_of(todo.iter().copied().filter(|c| c.cycles > 0));
    eprintln!(
        "sweep: {} conditions in this {}, {} done, {} to run ({} direct peaks, {} chains of cycles)",
        mine.len(),
        if shard.is_some() { "shard" } else { "plan" },
        mine.len() - todo.len(),
        todo.len(),
        directs_todo.len(),
        chains.len()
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
                    record_error(errors, c, &e);
                }
                bar.inc(1);
            });
        }
    });
    // Phase 2: a direct condition copies its specimen's direct test; the cyclic conditions
    // of one chain (specimen, amplitude, reversal) grow one chain of cycles.
    for c in todo.iter().filter(|c| c.cycles == 0) {
        let r = match read_json::<RunRecord>(&direct_path(&direct_key(c))) {
            None => Err(anyhow::anyhow!("its direct test did not complete")),
            Some(d) => Ok(RunRecord {
                condition: (*c).clone(),
                ..d
            }),
        }
        .and_then(|rec| write_json(&result_path(c), &rec));
        if let Err(e) = r {
            record_error(&errors, c, &e);
        }
        bar.inc(1);
    }
    pool.scope_fifo(|s| {
        for members in &chains {
            let (base, cache, bar, errors) = (&base, &cache, &bar, &errors);
            let direct = read_json::<RunRecord>(&direct_path(&direct_key(members[0])));
            let result_path = &result_path;
            s.spawn_fifo(move |s| {
                let r = match direct {
                    None => Err(anyhow::anyhow!("its direct test did not complete")),
                    Some(d) => chain_run(base, members, &d, cache, s, move |c, rec| {
                        let r = rec.and_then(|rec| write_json(&result_path(c), &rec));
                        if let Err(e) = r {
                            record_error(errors, c, &e);
                        }
                        bar.inc(1);
                    }),
                };
                if let Err(e) = r {
                    // The members the chain reached before it failed have their records.
                    let unfinished = |c: &&Condition| {
                        read_json::<RunRecord>(&result_path(c)).is_none_or(|r| r.condition != **c)
                    };
                    for c in members.iter().copied().filter(unfinished) {
                        record_error(errors, c, &e);
                        bar.inc(1);
                    }
                }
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
fn direct_run(base: &Base, c: &Condition, cache: &PackingCache) -> anyhow::Result<RunRecord> {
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
        cycling_cracks_tensile: Some(0),
        cycling_cracks_shear: Some(0),
        cycling_cracks_subordinate: Some(0),
        cycling_cracks_primary: Some(0),
        direct_peak_mpa: None,
        state_hash: format!("{:016x}", r.state_hash),
        status: match r.error {
            None => "complete".into(),
            Some(e) => format!("failed: {e}"),
        },
    })
}

/// Notes a failed condition for the report at the end.
fn record_error(errors: &Mutex<Vec<String>>, c: &Condition, e: &anyhow::Error) {
    if let Ok(mut v) = errors.lock() {
        v.push(format!("{}: {e:#}", c.test_id));
    }
}

/// What identifies a chain of cycles: one specimen cycled at one amplitude with one
/// reversal. Its conditions differ only in their number of cycles (and test id).
fn chain_key(c: &Condition) -> String {
    format!(
        "{}-A{}-{}",
        direct_key(c),
        c.amplitude,
        c.reversal.as_deref().unwrap_or("config")
    )
}

/// What a shard takes whole: a chain of cycles, or a direct test's conditions, so that no
/// two shards cycle the same specimen.
fn shard_unit(c: &Condition) -> String {
    match c.cycles {
        0 => direct_key(c),
        _ => chain_key(c),
    }
}

/// The plan's index of `c`'s shard unit (units numbered in plan order of first appearance).
fn unit_indices(conditions: &[Condition]) -> Vec<usize> {
    let mut units: BTreeMap<String, usize> = BTreeMap::new();
    conditions
        .iter()
        .map(|c| {
            let next = units.len();
            *units.entry(shard_unit(c)).or_insert(next)
        })
        .collect()
}

/// Cyclic conditions grouped by chain (in plan order of first appearance), each group in
/// ascending order of cycles.
fn chains_of<'a>(conditions: impl Iterator<Item = &'a Condition>) -> Vec<Vec<&'a Condition>> {
    let mut index: BTreeMap<String, usize> = BTreeMap::new();
    let mut chains: Vec<Vec<&Condition>> = Vec::new();
    for c in conditions {
        let next = chains.len();
        let k = *index.entry(chain_key(c)).or_insert(next);
        if k == chains.len() {
            chains.push(Vec::new());
        }
        chains[k].push(c);
    }
    for chain in &mut chains {
        chain.sort_by_key(|c| c.cycles);
    }
    chains
}

/// The cyclic conditions of one chain (`members`, ascending in cycles), given their
/// specimen's direct test: one chain of cycles grown through every count
/// ([`rockjoint_run::series::grow_chain`], each count the same bits as its own run), a
/// monotonic shear branching off at each. `on_record` receives every member's record, from
/// a worker of `scope`.
fn chain_run<'s, F>(
    base: &Base,
    members: &'s [&'s Condition],
    direct: &RunRecord,
    cache: &PackingCache,
    scope: &rayon::ScopeFifo<'s>,
    on_record: F,
) -> anyhow::Result<()>
where
    F: Fn(&Condition, anyhow::Result<RunRecord>) + Send + Sync + 's,
{
    if direct.status != "complete" {
        anyhow::bail!("its direct test {}", direct.status);
    }
    let first = members[0];
    let p = params(base, first)?;
    let spec_c = CyclicSpec {
        amplitude: first.amplitude,
        direct_peak_pa: direct.peak_mpa * 1e6,
        cycles: first.cycles,
        lower_bound: LowerBound::Zero,
    };
    let mut counts: Vec<u32> = members.iter().map(|c| c.cycles).collect();
    counts.dedup();
    let pool1 = Rayon::new(1)?;
    let specimen = build_specimen(&p, &pool1, Some(cache))?;
    let direct_peak_mpa = direct.peak_mpa;
    let on_result = move |_: usize, n: u32, r: &CyclicResult, _: Cost| {
        // As `cyclic`'s summary.json counts them: at the end of the last cycle.
        let cycling = r.cycles.last();
        let by_region = r.cycling_cracks_by_region();
        for c in members.iter().filter(|c| c.cycles == n) {
            let tally = r.run.crack_tally;
            on_record(
                c,
                Ok(RunRecord {
                    condition: (*c).clone(),
                    peak_mpa: r.run.peak_mpa,
                    residual_mpa: r.run.residual_mpa,
                    cracks_tensile: tally.tensile,
                    cracks_shear: tally.shear,
                    cycling_cracks_tensile: cycling.map(|c| c.cracks_tensile),
                    cycling_cracks_shear: cycling.map(|c| c.cracks_shear),
                    cycling_cracks_subordinate: by_region.map(|r| r[Region::Subordinate as usize]),
                    cycling_cracks_primary: by_region.map(|r| r[Region::Primary as usize]),
                    direct_peak_mpa: Some(direct_peak_mpa),
                    state_hash: format!("{:016x}", r.run.state_hash),
                    status: match &r.run.error {
                        None => "complete".into(),
                        Some(e) => format!("failed: {e}"),
                    },
                }),
            );
        }
    };
    grow_chain(specimen, &p, &spec_c, &counts, scope, on_result, &|| {})?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn the_bundled_plans_are_whole_chains_of_the_chosen_model() {
        // The surrogate's plan, its short cut (the same specimens and model, fewer cycles),
        // the amplitude study (one case over three packings) and the normal-stress study
        // (30 deg at 1-4 MPa over three packings), all with the cyclic model: the series
        // velocity with the jump.
        for (name, specimens, amplitudes, counts) in [
            ("surrogate.toml", 12, 3, &[20, 50, 100, 200, 500][..]),
            ("surrogate-short.toml", 12, 2, &[20, 100, 500][..]),
            ("amplitude.toml", 3, 3, &[20, 100, 500][..]),
            ("normal-stress.toml", 12, 1, &[20, 100, 500][..]),
        ] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../data/plans")
                .join(name);
            let plan = Plan::read(&path).unwrap();
            let n_chains = amplitudes * specimens;
            assert_eq!(
                plan.conditions.len(),
                specimens + n_chains * counts.len(),
                "{name}"
            );
            let directs = plan.conditions.iter().filter(|c| c.cycles == 0).count();
            assert_eq!(directs, specimens, "{name}");
            let chains = chains_of(plan.conditions.iter().filter(|c| c.cycles > 0));
            assert_eq!(chains.len(), n_chains, "{name}");
            for chain in &chains {
                let got: Vec<u32> = chain.iter().map(|c| c.cycles).collect();
                assert_eq!(got, counts, "{name}");
            }
            // A shard takes a chain whole: the units are the chains and the directs.
            let units = unit_indices(&plan.conditions);
            assert_eq!(units.iter().max(), Some(&(n_chains + specimens - 1)));
            let base = Base::of(&plan).unwrap();
            for c in &plan.conditions {
                assert_eq!(c.effects, ["bond_fatigue"]);
                let p = params(&base, c).unwrap();
                assert_eq!(
                    p.loading.reversal,
                    rockjoint_core::params::Reversal::Instant
                );
                assert!(p.effects.bond_fatigue.enabled);
                assert_eq!(p.effects.bond_fatigue.threshold, 0.736);
                assert_eq!(p.loading.shear_velocity_m_s, 0.1);
                assert_eq!(
                    p.loading.cycle_jump,
                    rockjoint_core::params::CycleJump::Auto
                );
            }
        }
    }

    #[test]
    fn a_condition_starts_from_its_resolutions_set_under_the_plans_configuration() {
        use rockjoint_core::params::Resolution;
        let dir = std::env::temp_dir().join(format!("rj-sweep-base-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("friction.toml"),
            "[material]\njoint_friction = 0.41\n[specimen]\nradius_factor = 3.0\n",
        )
        .unwrap();
        let text = "[defaults]\nconfig = \"friction.toml\"\n\n[[run]]\nangle_deg = 30.0\n\
                    normal_stress_mpa = 2.0\nresolution = \"coarse\"\n\n[[run]]\n\
                    angle_deg = 30.0\nnormal_stress_mpa = 2.0\nresolution = \"medium\"\n";
        let plan = Plan::parse(&dir.join("plan.toml"), text).unwrap();
        let base = Base::of(&plan).unwrap();
        let at = |i: usize| params(&base, &plan.conditions[i]).unwrap();
        let mut coarse = RunParams::calibrated_coarse();
        coarse.material.joint_friction = 0.41;
        let p = at(0);
        assert_eq!(p.material, coarse.material);
        assert_eq!(p.specimen.radius_factor, Resolution::Coarse.radius_factor());
        assert_eq!(p.specimen.band_radius_factor, 0.0);
        let mut medium = RunParams::at(Resolution::Medium);
        medium.material.joint_friction = 0.41;
        assert_eq!(at(1).material, medium.material);
        assert_eq!(
            at(1).specimen.radius_factor,
            Resolution::Medium.radius_factor()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_grading_plan_runs_each_case_and_packing_uniform_coarse_graded_and_uniform_medium() {
        use rockjoint_core::params::Resolution;
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/plans/grading-direct.toml");
        let plan = Plan::read(&path).unwrap();
        assert_eq!(plan.conditions.len(), 3 * 5 * 3);
        let base = Base::of(&plan).unwrap();
        let mut keys: Vec<String> = plan.conditions.iter().map(direct_key).collect();
        for (c, kind) in plan.conditions.iter().zip((0..3).cycle()) {
            let p = params(&base, c).unwrap();
            let (factor, band) = [
                (Resolution::Coarse, 0.0),
                (Resolution::Coarse, Resolution::Medium.radius_factor()),
                (Resolution::Medium, 0.0),
            ][kind];
            assert_eq!(p.specimen.radius_factor, factor.radius_factor(), "{c:?}");
            assert_eq!(p.specimen.band_radius_factor, band, "{c:?}");
            assert_eq!(c.cycles, 0);
        }
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), 45, "each run its own direct test");
    }

    #[test]
    fn the_density_scaling_plan_runs_the_graded_cases_with_the_band_weighed_as_coarse() {
        use rockjoint_core::params::Resolution;
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/plans/graded-scaling.toml");
        let plan = Plan::read(&path).unwrap();
        assert_eq!(plan.conditions.len(), 3 * 5);
        assert!(
            !RunParams::default().loading.graded_density_scaling,
            "off by default"
        );
        let base = Base::of(&plan).unwrap();
        let mut cases: Vec<(u64, u64, u64)> = Vec::new();
        for c in &plan.conditions {
            let p = params(&base, c).unwrap();
            assert!(p.loading.graded_density_scaling, "{c:?}");
            assert_eq!(p.specimen.radius_factor, Resolution::Coarse.radius_factor());
            assert_eq!(
                p.specimen.band_radius_factor,
                Resolution::Medium.radius_factor()
            );
            assert_eq!(c.cycles, 0);
            cases.push((c.angle_deg as u64, c.normal_stress_mpa as u64, c.seed));
        }
        cases.sort();
        cases.dedup();
        assert_eq!(cases.len(), 15, "three cases on five packings each");
    }
}
