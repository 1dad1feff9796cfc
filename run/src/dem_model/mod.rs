//! The DEM as the model of a strength table (`compare` / `diagnose --model dem`).
//!
//! Every row of a table is a test the DEM runs: `cycles = 0` a direct shear test,
//! `cycles > 0` the pre-peak cyclic protocol at the row's amplitude (lower bound zero),
//! bounded by the direct peak of the same simulated specimen, as in the lab. The rows of
//! one specimen (angle, normal stress) share its direct test, the rows of one specimen and
//! amplitude share one chain of cycles ([`crate::series`]); replicates of a condition get
//! the same prediction (the DEM is deterministic for a seed). Every simulation runs on one
//! thread with the serial executor, side by side on the model's worker threads, so
//! predictions do not depend on the thread count.
//!
//! The model's micro-effects are the core's ([`rockjoint_core::micro_effects`]), with
//! their parameters from the configuration; [`search`] is what `diagnose --model dem`
//! does with the ones not switched on.

pub mod judge;
pub mod search;

use crate::config::apply_effects;
use crate::error::{InputError, RunError};
use crate::exec::Rayon;
use crate::measurements::Table;
use crate::packing_cache::PackingCache;
use crate::results::ShearResult;
use crate::shear_test::{direct::run_direct, CyclicResult};
use crate::specimen::{build_specimen, warm_packings};
use rockjoint_core::exec::Serial;
use rockjoint_core::micro_effects::by_name;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

/// The name of the DEM as a model (`--model dem`, ledger keys).
pub const DEM: &str = "dem";

/// What a caller sees of the model's simulations while they run: how many there are, each
/// one finished, and warnings (an unusable packing cache). Called from worker threads.
pub trait Progress: Sync {
    /// `n` more simulations are planned.
    fn planned(&self, _n: u64) {}
    /// One simulation finished.
    fn finished(&self) {}
    /// Something the user should know that does not stop the runs.
    fn warning(&self, _message: &str) {}
}

/// No progress shown, warnings dropped.
pub struct Quiet;
impl Progress for Quiet {}

/// The DEM, configured.
#[derive(Clone, Debug)]
pub struct DemModel {
    /// Parameters of every test (angle and normal stress set per row).
    pub base: RunParams,
    /// The resolution's name, for people (`coarse`, `factor 3.5`).
    pub resolution: String,
    /// DEM micro-effects switched on (sorted, each once).
    pub effects: Vec<String>,
    /// The configuration file `base` was read from, if any (for the reports).
    pub config: Option<PathBuf>,
    /// Worker threads (0: all cores).
    pub threads: usize,
    pub cache: Option<PackingCache>,
}

impl DemModel {
    /// The DEM of `base` with the micro-effects `effects` switched on, checked.
    pub fn new(
        mut base: RunParams,
        resolution: String,
        effects: &[&str],
        config: Option<PathBuf>,
        threads: usize,
        cache: Option<PackingCache>,
    ) -> Result<DemModel, InputError> {
        let mut names: Vec<String> = effects.iter().map(|s| s.to_string()).collect();
        names.sort();
        names.dedup();
        apply_effects(&mut base, &names).map_err(|e| InputError(format!("--effects: {e}")))?;
        base.validate().map_err(|e| InputError(e.to_string()))?;
        Ok(DemModel {
            base,
            resolution,
            effects: names,
            config,
            threads,
            cache,
        })
    }

    /// `DEM (coarse, seed 1, 10 mm) + bond_fatigue (rate 0.02, threshold 0.5)`.
    pub fn describe(&self) -> String {
        let p = &self.base;
        let mut s = format!(
            "DEM ({} resolution, seed {}, {} mm)",
            self.resolution,
            p.specimen.seed,
            p.loading.max_disp_m * 1e3
        );
        for e in &self.effects {
            s.push_str(&format!(" + {e} ({})", effect_params(p, e)));
        }
        s
    }

    /// `dem`, `dem+bond_fatigue`, ...
    pub fn key(&self) -> String {
        std::iter::once(DEM.to_string())
            .chain(self.effects.iter().cloned())
            .collect::<Vec<_>>()
            .join("+")
    }

    /// Predictions for every row of `table`; a failed simulation is an error that names
    /// the test.
    pub fn predict_table(
        &self,
        table: &Table,
        progress: &dyn Progress,
    ) -> Result<Vec<Prediction>, RunError> {
        let tests = tests_of(table)?;
        let mut out = predict(
            std::slice::from_ref(&self.base),
            &tests,
            self.threads,
            self.cache.as_ref(),
            progress,
        )?;
        let outcomes = out.pop().unwrap_or_default();
        table
            .rows
            .iter()
            .zip(outcomes)
            .map(|(row, o)| {
                o.map_err(|e| {
                    RunError::Model(format!(
                        "{}:{}: the DEM run of test {} failed: {e}",
                        table.path.display(),
                        row.line,
                        row.test_id
                    ))
                })
            })
            .collect()
    }
}

/// The parameters of a switched-on micro-effect, for people and the ledger (empty for a
/// name the catalogue does not know).
pub fn effect_params(p: &RunParams, effect: &str) -> String {
    let mut out = String::new();
    if let Some(e) = by_name(effect) {
        // Writing into a String cannot fail.
        let _ = e.describe(&p.effects, &mut out);
    }
    out
}

/// The test a row asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Test {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    /// Ignored for direct tests.
    pub amplitude: f64,
    pub cycles: u32,
}

/// The tests of a table's rows, checked (file and line in every error).
pub fn tests_of(table: &Table) -> Result<Vec<Test>, InputError> {
    let file = table.path.display();
    table
        .rows
        .iter()
        .map(|r| {
            let c = r.observation.condition;
            let at = |field: &str, why: String| {
                InputError(format!(
                    "{file}:{}: {field}: {why} (test {}, for the DEM)",
                    r.line, r.test_id
                ))
            };
            if !(c.cycles >= 0.0 && c.cycles.fract() == 0.0 && c.cycles <= u32::MAX as f64) {
                return Err(at(
                    "cycles",
                    format!("a whole number >= 0, got {}", c.cycles),
                ));
            }
            let cycles = c.cycles as u32;
            if cycles > 0 && !(c.amplitude > 0.0 && c.amplitude < 1.0) {
                return Err(at(
                    "amplitude",
                    format!(
                        "a cyclic test needs a fraction in (0, 1), got {}",
                        c.amplitude
                    ),
                ));
            }
            if !(0.0..75.0).contains(&c.angle_deg) {
                return Err(at(
                    "angle_deg",
                    format!("must be in [0, 75), got {}", c.angle_deg),
                ));
            }
            Ok(Test {
                angle_deg: c.angle_deg,
                normal_stress_mpa: c.normal_stress_mpa,
                amplitude: if cycles > 0 { c.amplitude } else { 0.0 },
                cycles,
            })
        })
        .collect()
}

/// What the DEM says about one test.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Prediction {
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    pub state_hash: String,
}

/// One test's outcome: a prediction, or why the simulation failed.
pub type Outcome = Result<Prediction, String>;

/// A specimen of a parameter set: (variant, angle bits, normal stress bits).
type SpecimenKey = (usize, u64, u64);
/// A test of a variant: the specimen, amplitude bits, cycles.
type TestKey = (usize, u64, u64, u64, u32);
/// Per specimen: amplitude bits -> its cycle counts (ascending, each > 0).
type Plan = BTreeMap<SpecimenKey, BTreeMap<u64, Vec<u32>>>;

fn test_key(variant: usize, t: &Test) -> TestKey {
    (
        variant,
        t.angle_deg.to_bits(),
        t.normal_stress_mpa.to_bits(),
        t.amplitude.to_bits(),
        t.cycles,
    )
}

/// The parameters of a specimen's tests.
fn specimen_params(variants: &[RunParams], &(v, angle, sigma): &SpecimenKey) -> RunParams {
    let mut p = variants[v];
    p.specimen.angle_deg = f64::from_bits(angle);
    p.loading.normal_stress_pa = f64::from_bits(sigma) * 1e6;
    p
}

fn outcome_of(r: &ShearResult, cracks: (u64, u64)) -> Outcome {
    match &r.error {
        Some(e) => Err(e.to_string()),
        None if !r.peak_mpa.is_finite() => Err("no shear stress recorded".into()),
        None => Ok(Prediction {
            peak_mpa: r.peak_mpa,
            residual_mpa: r.residual_mpa,
            cracks_tensile: cracks.0,
            cracks_shear: cracks.1,
            state_hash: format!("{:016x}", r.state_hash),
        }),
    }
}

fn cyclic_outcome(r: &CyclicResult) -> Outcome {
    let last = r.run.curve.last();
    outcome_of(
        &r.run,
        (
            last.map_or(0, |l| l.cracks_tensile),
            last.map_or(0, |l| l.cracks_shear),
        ),
    )
}

/// The specimens the tests need under every variant, and their chains of cycles.
fn plan_of(variants: &[RunParams], tests: &[Test]) -> Plan {
    let mut plan = Plan::new();
    for v in 0..variants.len() {
        for t in tests {
            let chains = plan
                .entry((v, t.angle_deg.to_bits(), t.normal_stress_mpa.to_bits()))
                .or_default();
            if t.cycles > 0 {
                let counts = chains.entry(t.amplitude.to_bits()).or_default();
                if let Err(at) = counts.binary_search(&t.cycles) {
                    counts.insert(at, t.cycles);
                }
            }
        }
    }
    plan
}

/// Where the workers leave their outcomes and failures.
#[derive(Default)]
struct Sink {
    results: Mutex<BTreeMap<TestKey, Outcome>>,
    failures: Mutex<Vec<RunError>>,
}

impl Sink {
    fn record(&self, key: TestKey, o: Outcome) {
        if let Ok(mut m) = self.results.lock() {
            m.insert(key, o);
        }
    }
    fn fail(&self, e: RunError) {
        if let Ok(mut f) = self.failures.lock() {
            f.push(e);
        }
    }
}

/// Runs `tests` under each parameter set of `variants` (all side by side on `threads`
/// workers, 0: all cores); one outcome per variant and test, in order. A simulation the
/// core stops is an outcome (`Err` with why); a specimen that cannot be built is an error.
pub fn predict(
    variants: &[RunParams],
    tests: &[Test],
    threads: usize,
    cache: Option<&PackingCache>,
    progress: &dyn Progress,
) -> Result<Vec<Vec<Outcome>>, RunError> {
    let plan = plan_of(variants, tests);
    let specimens: Vec<RunParams> = plan.keys().map(|k| specimen_params(variants, k)).collect();
    for ((_, angle, sigma), p) in plan.keys().zip(&specimens) {
        p.validate().map_err(|e| {
            InputError(format!(
                "the DEM test at {} deg / {} MPa: {e}",
                f64::from_bits(*angle),
                f64::from_bits(*sigma)
            ))
        })?;
    }
    let sims: usize = plan
        .values()
        .map(|c| 1 + c.values().map(Vec::len).sum::<usize>())
        .sum();
    progress.planned(sims as u64);
    if let Some(cache) = cache {
        for w in warm_packings(&specimens, &Rayon::new(threads)?, cache)? {
            progress.warning(&w);
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let sink = Sink::default();
    pool.scope_fifo(|s| {
        for ((key, chains), p) in plan.iter().zip(&specimens) {
            let (sink, p, key) = (&sink, *p, *key);
            s.spawn_fifo(move |s| {
                if let Err(e) = run_specimen(key, chains, &p, cache, progress, sink, s) {
                    sink.fail(e);
                }
            });
        }
    });
    let poisoned = || RunError::Model("a worker of the DEM model panicked".into());
    let failures = sink.failures.into_inner().map_err(|_| poisoned())?;
    if let Some(first) = failures.into_iter().next() {
        return Err(RunError::Model(format!("the DEM could not run: {first}")));
    }
    let results = sink.results.into_inner().map_err(|_| poisoned())?;
    (0..variants.len())
        .map(|v| {
            tests
                .iter()
                .map(|t| {
                    results.get(&test_key(v, t)).cloned().ok_or_else(|| {
                        RunError::Model("no result for a test (a worker failed)".into())
                    })
                })
                .collect()
        })
        .collect()
}

/// One specimen's direct test, then each of its chains of cycles as its own task (the
/// chains of several amplitudes run side by side).
fn run_specimen<'s>(
    (v, angle, sigma): SpecimenKey,
    chains: &'s BTreeMap<u64, Vec<u32>>,
    p: &RunParams,
    cache: Option<&PackingCache>,
    progress: &'s dyn Progress,
    sink: &'s Sink,
    scope: &rayon::ScopeFifo<'s>,
) -> Result<(), RunError> {
    let mut spec = build_specimen(p, &Rayon::new(1)?, cache)?;
    for w in &spec.warnings {
        progress.warning(w);
    }
    let pristine = spec.clone();
    let r = run_direct(&mut spec, p, &Serial, |_| {})?;
    progress.finished();
    let tally = spec.world.state.cracks;
    let direct = outcome_of(&r, (tally.tensile, tally.shear));
    sink.record((v, angle, sigma, 0f64.to_bits(), 0), direct.clone());
    for (&amp, counts) in chains {
        let key = move |n: u32| (v, angle, sigma, amp, n);
        let peak = match &direct {
            Ok(d) => d.peak_mpa,
            Err(e) => {
                for &n in counts {
                    sink.record(key(n), Err(format!("its direct test: {e}")));
                    progress.finished();
                }
                continue;
            }
        };
        let cyclic = CyclicSpec {
            amplitude: f64::from_bits(amp),
            direct_peak_pa: peak * 1e6,
            cycles: counts[0],
            lower_bound: LowerBound::Zero,
        };
        let on_result = move |_: usize, n: u32, r: &CyclicResult, _| {
            sink.record(key(n), cyclic_outcome(r));
            progress.finished();
        };
        let (chain, p) = (pristine.clone(), *p);
        scope.spawn_fifo(move |s| {
            let no_progress = || {};
            let r =
                crate::series::grow_chain(chain, &p, &cyclic, counts, s, on_result, &no_progress);
            if let Err(e) = r {
                sink.fail(e);
            }
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn table(rows: &str) -> Table {
        let text = format!(
            "test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa,residual_mpa\n{rows}"
        );
        Table::parse(Path::new("lab.csv"), text.as_bytes()).unwrap()
    }

    #[test]
    fn rows_of_one_specimen_share_its_direct_test_and_one_chain_per_amplitude() {
        let t = table(
            "a,30,2,0,0,3,\nb,30,2,0.5,20,3,\nc,30,2,0.5,5,3,\nd,30,2,0.5,20,3,\n\
             e,30,2,0.8,5,3,\nf,15,1,0,0,1,\n",
        );
        let tests = tests_of(&t).unwrap();
        let plan = plan_of(&[RunParams::default(), RunParams::default()], &tests);
        // Two specimens under each of two variants.
        assert_eq!(plan.len(), 4);
        let key = (0, 30f64.to_bits(), 2f64.to_bits());
        let chains = &plan[&key];
        assert_eq!(
            chains[&0.5f64.to_bits()],
            vec![5, 20],
            "ascending, each once"
        );
        assert_eq!(chains[&0.8f64.to_bits()], vec![5]);
        assert!(plan[&(1, 15f64.to_bits(), 1f64.to_bits())].is_empty());
        // A direct row's amplitude does not split a specimen's tests.
        assert_eq!(tests[0].amplitude, 0.0);
    }

    #[test]
    fn rows_the_dem_cannot_run_are_refused_with_file_line_and_field() {
        for (row, field) in [
            ("x,30,2,0.5,2.5,3,", "cycles"),
            ("x,30,2,0,3,3,", "amplitude"),
            ("x,80,2,0,0,3,", "angle_deg"),
        ] {
            let err = tests_of(&table(&format!("{row}\n"))).unwrap_err().0;
            assert!(err.starts_with(&format!("lab.csv:2: {field}:")), "{err}");
        }
    }

    #[test]
    fn a_model_names_its_effects_once_and_refuses_unknown_ones() {
        let m = DemModel::new(
            RunParams::default(),
            "coarse".into(),
            &["joint_dilation", "bond_fatigue", "joint_dilation"],
            None,
            1,
            None,
        )
        .unwrap();
        assert_eq!(m.key(), "dem+bond_fatigue+joint_dilation");
        assert!(m
            .describe()
            .starts_with("DEM (coarse resolution, seed 1, 10 mm) + bond_fatigue ("));
        let err = DemModel::new(
            RunParams::default(),
            "coarse".into(),
            &["wet"],
            None,
            1,
            None,
        )
        .unwrap_err()
        .0;
        assert!(
            err.starts_with("--effects: unknown DEM effect `wet`"),
            "{err}"
        );
    }
}
