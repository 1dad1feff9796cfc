//! The DEM as the model of `compare` and `diagnose` (`--model dem`).
//!
//! Every row of a strength table is a test the DEM runs: `cycles = 0` a direct shear test,
//! `cycles > 0` the pre-peak cyclic protocol at the row's amplitude (lower bound zero),
//! bounded by the direct peak of the same simulated specimen, as in the lab. The rows of
//! one specimen (angle, normal stress) share its direct test, the rows of one specimen and
//! amplitude share one chain of cycles ([`crate::series`]); replicates of a condition get
//! the same prediction (the DEM is deterministic for a seed). Every simulation runs on one
//! thread with the serial executor, side by side on `--threads` workers, so predictions do
//! not depend on the thread count.
//!
//! `--effects` names DEM micro-effects here (`bond_fatigue`, `joint_dilation`), with their
//! parameters from `--config`; [`search`] is what `diagnose --model dem` does with them.

pub mod search;

use crate::args::SpecimenArgs;
use crate::specimen::{build_specimen, warm_packings};
use crate::InputError;
use clap::Args;
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_run::exec::Rayon;
use rockjoint_run::measurements::Table;
use rockjoint_run::packing_cache::PackingCache;
use rockjoint_run::shear_test::CyclicResult;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

/// The value of `--model` that selects the DEM.
pub const DEM: &str = "dem";

/// Resolution of the DEM model unless `--resolution` says otherwise: a table has many
/// rows, and `paper` runs at coarse too (see docs/performance.md).
pub const DEFAULT_RESOLUTION: &str = "coarse";

/// Options of the DEM model (only with `--model dem`).
#[derive(Args, Debug, Clone, Default)]
pub struct DemArgs {
    /// With --model dem: coarse (default), medium, paper or a radius factor.
    #[arg(long)]
    pub resolution: Option<String>,
    /// With --model dem: seed of the packing and the bond-strength scatter.
    #[arg(long)]
    pub seed: Option<u64>,
    /// With --model dem: run configuration (TOML), incl. the effects' parameters.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// With --model dem: shear displacement of every test, in mm (default 10).
    #[arg(long = "max-disp-mm", allow_negative_numbers = true)]
    pub max_disp_mm: Option<f64>,
    /// With --model dem: worker threads (default all cores; results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// With --model dem: where generated packings are cached.
    #[arg(long = "cache-dir")]
    pub cache_dir: Option<PathBuf>,
}

impl DemArgs {
    /// The first DEM option given, to refuse it without `--model dem`.
    pub fn first_given(&self) -> Option<&'static str> {
        [
            (self.resolution.is_some(), "--resolution"),
            (self.seed.is_some(), "--seed"),
            (self.config.is_some(), "--config"),
            (self.max_disp_mm.is_some(), "--max-disp-mm"),
            (self.threads.is_some(), "--threads"),
            (self.cache_dir.is_some(), "--cache-dir"),
        ]
        .iter()
        .find(|(given, _)| *given)
        .map(|(_, name)| *name)
    }

    /// The DEM model with the micro-effects `effects` switched on.
    pub fn model(&self, effects: &[&str]) -> Result<DemModel, InputError> {
        let sa = SpecimenArgs {
            angle: None,
            normal_stress: None,
            resolution: Some(
                self.resolution
                    .clone()
                    .unwrap_or_else(|| DEFAULT_RESOLUTION.into()),
            ),
            seed: self.seed,
            config: self.config.clone(),
            threads: self.threads,
            cache_dir: self.cache_dir.clone(),
            no_cache: false,
            effects: None,
        };
        let (mut base, resolution) = sa.params()?;
        crate::args::set_max_disp(&mut base, self.max_disp_mm)?;
        let mut names: Vec<String> = effects.iter().map(|s| s.to_string()).collect();
        names.sort();
        names.dedup();
        crate::args::apply_effects(&mut base, &names)?;
        base.validate().map_err(|e| InputError(e.to_string()))?;
        Ok(DemModel {
            base,
            resolution,
            effects: names,
            config: self.config.clone(),
            threads: self.threads.unwrap_or(0),
            cache: sa.cache(),
        })
    }
}

/// The DEM, configured.
#[derive(Clone, Debug)]
pub struct DemModel {
    /// Parameters of every test (angle and normal stress set per row).
    pub base: RunParams,
    pub resolution: String,
    /// DEM micro-effects switched on (sorted).
    pub effects: Vec<String>,
    pub config: Option<PathBuf>,
    pub threads: usize,
    pub cache: Option<PackingCache>,
}

impl DemModel {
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
}

/// The parameters of a switched-on micro-effect, for people and the ledger (empty for a
/// name the catalogue does not know).
pub fn effect_params(p: &RunParams, effect: &str) -> String {
    let mut out = String::new();
    if let Some(e) = rockjoint_core::micro_effects::by_name(effect) {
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

fn outcome_of(r: &rockjoint_run::results::ShearResult, cracks: (u64, u64)) -> Outcome {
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

/// Runs `tests` under each parameter set of `variants` (all side by side on `threads`
/// workers); one outcome per variant and test, in order. `bar` counts simulations.
pub fn predict(
    variants: &[RunParams],
    tests: &[Test],
    threads: usize,
    cache: Option<&PackingCache>,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<Vec<Vec<Outcome>>> {
    // specimen -> amplitude -> cycle counts (sorted, > 0)
    let mut plan: BTreeMap<SpecimenKey, BTreeMap<u64, Vec<u32>>> = BTreeMap::new();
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
    let specimens: Vec<(SpecimenKey, RunParams)> = plan
        .keys()
        .map(|key| (*key, specimen_params(variants, key)))
        .collect();
    for ((_, angle, sigma), p) in &specimens {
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
    bar.inc_length(sims as u64);
    if let Some(cache) = cache {
        let all: Vec<RunParams> = specimens.iter().map(|(_, p)| *p).collect();
        warm_packings(&all, &Rayon::new(threads)?, cache)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| anyhow::anyhow!("thread pool: {e}"))?;
    let results: Mutex<BTreeMap<TestKey, Outcome>> = Mutex::new(BTreeMap::new());
    let failures: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let record = |key: TestKey, o: Outcome| {
        if let Ok(mut m) = results.lock() {
            m.insert(key, o);
        }
    };
    let fail = |e: anyhow::Error| {
        if let Ok(mut f) = failures.lock() {
            f.push(format!("{e:#}"));
        }
    };
    pool.scope_fifo(|s| {
        for ((key, chains), (_, p)) in plan.iter().zip(&specimens) {
            let (record, fail, p) = (&record, &fail, *p);
            let (v, angle, sigma) = *key;
            s.spawn_fifo(move |s| {
                let run = move || -> anyhow::Result<()> {
                    let mut spec = build_specimen(&p, &Rayon::new(1)?, cache)?;
                    let pristine = spec.clone();
                    let r = rockjoint_run::shear_test::direct::run_direct(
                        &mut spec,
                        &p,
                        &Serial,
                        |_| {},
                    )?;
                    bar.inc(1);
                    let tally = spec.world.state.cracks;
                    let direct = outcome_of(&r, (tally.tensile, tally.shear));
                    record((v, angle, sigma, 0f64.to_bits(), 0), direct.clone());
                    for (&amp, counts) in chains {
                        let key = move |n: u32| (v, angle, sigma, amp, n);
                        let peak = match &direct {
                            Ok(d) => d.peak_mpa,
                            Err(e) => {
                                for &n in counts {
                                    record(key(n), Err(format!("its direct test: {e}")));
                                    bar.inc(1);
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
                            record(key(n), cyclic_outcome(r));
                            bar.inc(1);
                        };
                        // Each chain its own task: the chains of several amplitudes of
                        // one specimen run side by side.
                        let chain = pristine.clone();
                        s.spawn_fifo(move |s| {
                            let r =
                                crate::series::grow_chain(chain, &p, &cyclic, counts, s, on_result);
                            if let Err(e) = r {
                                fail(e);
                            }
                        });
                    }
                    Ok(())
                };
                if let Err(e) = run() {
                    fail(e);
                }
            });
        }
    });
    let failures = failures
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker panicked"))?;
    if let Some(first) = failures.first() {
        anyhow::bail!("the DEM could not run: {first}");
    }
    let results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker panicked"))?;
    (0..variants.len())
        .map(|v| {
            tests
                .iter()
                .map(|t| {
                    results
                        .get(&test_key(v, t))
                        .cloned()
                        .ok_or_else(|| anyhow::anyhow!("no result for a test (a worker failed)"))
                })
                .collect()
        })
        .collect()
}

/// Predictions of `model` for every row of `table`; a failed simulation is an error that
/// names the test.
pub fn predict_table(
    model: &DemModel,
    table: &Table,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<Vec<Prediction>> {
    let tests = tests_of(table)?;
    let mut out = predict(
        std::slice::from_ref(&model.base),
        &tests,
        model.threads,
        model.cache.as_ref(),
        bar,
    )?;
    let outcomes = out.pop().unwrap_or_default();
    table
        .rows
        .iter()
        .zip(outcomes)
        .map(|(row, o)| {
            o.map_err(|e| {
                anyhow::anyhow!(
                    "{}:{}: the DEM run of test {} failed: {e}",
                    table.path.display(),
                    row.line,
                    row.test_id
                )
            })
        })
        .collect()
}
