//! Calibration of the micro-parameters to laboratory values over many packings
//! (`rockjoint calibrate`; docs/calibration.md).
//!
//! A bonded-particle model's micro-parameters are not measured: they are chosen so that the
//! simulated specimen behaves like the rock (Potyondy & Cundall 2004). In PFC that is done
//! by hand, often on one packing, which fits that packing's quirks. Here the mean over
//! `K` packings is fitted ([`objective`](mod@objective)) and the result is validated on
//! packings never used while fitting.
//!
//! The pipeline, top to bottom:
//! 1. **Stages** ([`stages`]): the intact targets (uniaxial strength and modulus, intact
//!    shear peaks) depend on the bonded material only, so the parameters of the intact
//!    stage are fitted to them first, on cheap runs; then the joint stage fits the joint's
//!    parameters to the joint targets with the material fixed. `search.staged = false`
//!    makes one stage of everything.
//! 2. **The search**: Nelder-Mead (argmin) over the stage's free parameters, each folded
//!    onto its bounds ([`parameters`]), started from the base configuration's values with
//!    a simplex of `initial_step` of each range. Chosen because it is deterministic (the
//!    same targets give the same path, which is what makes a resumed calibration give the
//!    same result), needs no derivatives (the DEM has none), and takes few evaluations in
//!    the 1-4 dimensions of a stage; CMA-ES needs a population of 6-8 evaluations per
//!    generation in these dimensions and is stochastic, and no well-kept Rust crate offers
//!    Bayesian optimisation. The objective over fixed packings (common random numbers) is
//!    a deterministic function of the parameters, so the simplex compares like with like.
//! 3. **Evaluations**: each point's simulations ([`simulation`]) run side by side on the
//!    pool's threads, each on one thread; every finished simulation is cached, so an
//!    interrupted calibration started again replays the search from the cache and carries
//!    on from where it stopped, to the same result.
//! 4. **Validation**: the calibrated set runs every target on `validation_packings` other
//!    packings (joints to full length, for their modes); the report ([`report`]) sets fit
//!    and validation side by side, target by target, with the failure-mode thresholds
//!    the validation packings place ([`mode_thresholds`]).

pub mod mode_thresholds;
pub mod objective;
pub mod parameters;
pub mod report;
pub mod search;
pub mod simulation;
pub mod targets;

use crate::error::RunError;
use crate::packing_cache::PackingCache;
use objective::{objective, simulations, stats, Stats};
use parameters::{apply, values_at};
use parameters::{FreeParameter, Stage};
use rayon::prelude::*;
use report::{ParameterOut, Report, StageOut, TargetOut, TraceRow};
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::failure_mode::ModeThresholds;
use simulation::{Outcome, Simulation};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use targets::{Target, Targets};

/// What a calibration reports while it runs.
pub trait Progress: Sync {
    /// An evaluation finished (its trace row, with the best objective so far).
    fn evaluation(&self, row: &TraceRow);
    /// `n` simulations are about to run (not cached).
    fn planned(&self, n: u64);
    /// One simulation finished.
    fn simulated(&self);
    /// The validation runs begin.
    fn validating(&self);
}

/// Where and how a calibration runs.
pub struct Setup<'a> {
    pub targets: &'a Targets,
    /// The base parameters (resolution, `--config`): what the free parameters start from.
    pub base: RunParams,
    /// Directory of the simulation cache (created if absent).
    pub cache_dir: PathBuf,
    pub packings: Option<&'a PackingCache>,
    /// Worker threads for simulations side by side (0 = all cores).
    pub threads: usize,
}

/// One stage of the search: its name, free parameters and targets.
pub struct StagePlan<'a> {
    pub name: &'static str,
    pub free: Vec<usize>,
    pub targets: Vec<&'a Target>,
}

/// The stages of a calibration (module docs): intact, then joint; either is left out
/// when it has no target of positive weight (those of weight 0 are only reported).
pub fn stages(t: &Targets) -> Vec<StagePlan<'_>> {
    let all = |f: &dyn Fn(&FreeParameter) -> bool| -> Vec<usize> {
        (0..t.parameters.len())
            .filter(|&i| f(&t.parameters[i]))
            .collect()
    };
    if !t.search.staged {
        return vec![StagePlan {
            name: "all",
            free: all(&|_| true),
            targets: t.targets.iter().filter(|x| x.weight > 0.0).collect(),
        }];
    }
    [(Stage::Intact, "intact"), (Stage::Joint, "joint")]
        .into_iter()
        .map(|(stage, name)| StagePlan {
            name,
            free: all(&|p| p.stage == stage),
            targets: t
                .targets
                .iter()
                .filter(|x| x.weight > 0.0 && x.test.is_intact() == (stage == Stage::Intact))
                .collect(),
        })
        .filter(|s| !s.targets.is_empty())
        .collect()
}

/// The fitting packings' seeds and the validation ones.
pub fn seeds(t: &Targets) -> (Vec<u64>, Vec<u64>) {
    let s = &t.search;
    let fit: Vec<u64> = (0..s.packings as u64).map(|i| s.first_seed + i).collect();
    let val: Vec<u64> = (0..s.validation_packings as u64)
        .map(|i| s.first_seed + s.packings as u64 + i)
        .collect();
    (fit, val)
}

/// Runs a calibration to its report.
pub fn calibrate(setup: &Setup, progress: &dyn Progress) -> Result<Report, RunError> {
    std::fs::create_dir_all(&setup.cache_dir).map_err(|error| RunError::Io {
        path: setup.cache_dir.clone(),
        error,
    })?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(setup.threads)
        .build()?;
    let t = setup.targets;
    let (fit_seeds, val_seeds) = seeds(t);
    let runner = Runner {
        dir: &setup.cache_dir,
        packings: setup.packings,
        pool: &pool,
        progress,
    };
    let mut values: Vec<f64> = t.parameters.iter().map(|p| p.start).collect();
    let mut trace: Vec<TraceRow> = Vec::new();
    let mut stage_outs = Vec::new();
    for plan in stages(t) {
        let problem = StageProblem {
            setup,
            plan: &plan,
            seeds: &fit_seeds,
            values: values.clone(),
            runner: &runner,
            trace: Mutex::new(std::mem::take(&mut trace)),
        };
        let (best, termination) = if plan.free.is_empty() {
            // Nothing to fit: one evaluation, for the trace.
            problem.evaluate(&[])?;
            (vec![], "no free parameter".to_string())
        } else {
            problem.search()?
        };
        trace = problem
            .trace
            .into_inner()
            .unwrap_or_else(|p| p.into_inner());
        for (k, &i) in plan.free.iter().enumerate() {
            values[i] = best[k];
        }
        let rows: Vec<&TraceRow> = trace.iter().filter(|r| r.stage == plan.name).collect();
        stage_outs.push(StageOut {
            name: plan.name.to_string(),
            parameters: plan
                .free
                .iter()
                .map(|&i| t.parameters[i].name.clone())
                .collect(),
            targets: plan.targets.iter().map(|x| x.label()).collect(),
            evaluations: rows.len(),
            best_objective: rows
                .iter()
                .map(|r| r.objective)
                .fold(f64::INFINITY, f64::min),
            termination,
        });
    }

    // The calibrated set on the fitting packings (as fitted) and on new ones (joints to full length).
    let calibrated = apply(&setup.base, &t.parameters, &values).map_err(crate::InputError)?;
    let all: Vec<&Target> = t.targets.iter().collect();
    let fit = runner.stats(&calibrated, &all, &fit_seeds, &t.search, false)?;
    progress.validating();
    let val = if val_seeds.is_empty() {
        None
    } else {
        Some(runner.stats(&calibrated, &all, &val_seeds, &t.search, true)?)
    };
    let targets_out = all
        .iter()
        .enumerate()
        .map(|(i, x)| TargetOut {
            label: x.label(),
            target: (*x).clone(),
            fit: fit[i].clone(),
            validation: val.as_ref().map(|v| v[i].clone()),
        })
        .collect();
    let parameters = t
        .parameters
        .iter()
        .zip(&values)
        .map(|(p, &v)| ParameterOut {
            name: p.name.clone(),
            min: p.min,
            max: p.max,
            start: p.start,
            value: v,
            stage: p.stage.name().to_string(),
        })
        .collect();
    Ok(Report {
        fit_seeds: fit_seeds.clone(),
        validation_seeds: val_seeds.clone(),
        fit_objective: objective(&all, &fit),
        validation_objective: val.as_ref().map(|v| objective(&all, v)),
        parameters,
        stages: stage_outs,
        targets: targets_out,
        mode_thresholds: val
            .as_ref()
            .and_then(|v| mode_thresholds::check(&all, v, &val_seeds, ModeThresholds::DEFAULT)),
        trace,
        calibrated,
    })
}

/// Runs (or reads from the cache) simulations side by side.
struct Runner<'a> {
    dir: &'a Path,
    packings: Option<&'a PackingCache>,
    pool: &'a rayon::ThreadPool,
    progress: &'a dyn Progress,
}

impl Runner<'_> {
    /// The outcomes of `sims`, in their order; the second value counts those read from
    /// the cache.
    fn outcomes(&self, sims: &[Simulation]) -> Result<(Vec<Outcome>, usize), RunError> {
        let cached: Vec<Option<Outcome>> = sims
            .iter()
            .map(|s| s.cached(self.dir))
            .collect::<Result<_, _>>()?;
        let hits = cached.iter().filter(|c| c.is_some()).count();
        self.progress.planned((sims.len() - hits) as u64);
        let out: Vec<Result<Outcome, RunError>> = self.pool.install(|| {
            sims.par_iter()
                .zip(cached)
                .map(|(s, c)| match c {
                    Some(o) => Ok(o),
                    None => {
                        let o = s.run(self.dir, self.packings);
                        self.progress.simulated();
                        o
                    }
                })
                .collect()
        });
        Ok((out.into_iter().collect::<Result<_, _>>()?, hits))
    }

    /// Every target's statistics under `p` on `seeds`.
    fn stats(
        &self,
        p: &RunParams,
        targets: &[&Target],
        seeds: &[u64],
        s: &targets::SearchSettings,
        full_length: bool,
    ) -> Result<Vec<Stats>, RunError> {
        let sims = simulations(p, targets, seeds, s, full_length);
        let (outcomes, _) = self.outcomes(&sims)?;
        Ok(stats_of(
            p,
            targets,
            seeds,
            s,
            full_length,
            &sims,
            &outcomes,
        ))
    }
}

/// Each target's statistics from the outcomes of `sims` (as [`simulations`] made them).
fn stats_of(
    p: &RunParams,
    targets: &[&Target],
    seeds: &[u64],
    s: &targets::SearchSettings,
    full_length: bool,
    sims: &[Simulation],
    outcomes: &[Outcome],
) -> Vec<Stats> {
    targets
        .iter()
        .map(|t| {
            let mine = simulations(p, &[t], seeds, s, full_length);
            let os: Vec<&Outcome> = mine
                .iter()
                .filter_map(|m| {
                    // Its run may be the longer one another target at its condition needs.
                    sims.iter()
                        .position(|x| x.test == m.test && x.params == m.params)
                        .map(|i| &outcomes[i])
                })
                .collect();
            stats(t, &os, p)
        })
        .collect()
}

/// A stage's objective: its simulations at a point, traced.
struct StageProblem<'a> {
    setup: &'a Setup<'a>,
    plan: &'a StagePlan<'a>,
    seeds: &'a [u64],
    /// Every free parameter's value; the stage's own are replaced at each point.
    values: Vec<f64>,
    runner: &'a Runner<'a>,
    trace: Mutex<Vec<TraceRow>>,
}

impl StageProblem<'_> {
    fn free(&self) -> Vec<FreeParameter> {
        self.plan
            .free
            .iter()
            .map(|&i| self.setup.targets.parameters[i].clone())
            .collect()
    }

    /// The objective at the stage's unbounded point `u`, traced.
    fn evaluate(&self, u: &[f64]) -> Result<f64, RunError> {
        let t = self.setup.targets;
        let mut values = self.values.clone();
        for (k, v) in values_at(&self.free(), u).into_iter().enumerate() {
            values[self.plan.free[k]] = v;
        }
        let p = apply(&self.setup.base, &t.parameters, &values).map_err(crate::InputError)?;
        let mut means = vec![None; t.targets.len()];
        let (j, note, hits, total) = match p.validate() {
            // A point inside the bounds the model still refuses (a combination): far away.
            Err(e) => (objective::FAILED_OBJECTIVE, format!("refused: {e}"), 0, 0),
            Ok(()) => {
                let sims = simulations(&p, &self.plan.targets, self.seeds, &t.search, false);
                let (outcomes, hits) = self.runner.outcomes(&sims)?;
                let st = stats_of(
                    &p,
                    &self.plan.targets,
                    self.seeds,
                    &t.search,
                    false,
                    &sims,
                    &outcomes,
                );
                for (target, stat) in self.plan.targets.iter().zip(&st) {
                    let k = t.targets.iter().position(|x| core::ptr::eq(x, *target));
                    if let (Some(k), true) = (k, stat.missing == 0 && stat.mean.is_finite()) {
                        means[k] = Some(stat.mean);
                    }
                }
                let failed = outcomes.iter().filter(|o| o.failed()).count();
                let note = if failed > 0 {
                    format!("{failed} simulations failed")
                } else {
                    String::new()
                };
                (objective(&self.plan.targets, &st), note, hits, sims.len())
            }
        };
        let mut trace = self.trace.lock().unwrap_or_else(|p| p.into_inner());
        let best = trace
            .iter()
            .filter(|r| r.stage == self.plan.name)
            .map(|r| r.objective)
            .fold(j, f64::min);
        let row = TraceRow {
            evaluation: trace.len() + 1,
            stage: self.plan.name.to_string(),
            values,
            objective: j,
            best_objective: best,
            simulations: total,
            means,
            cached: hits,
            note,
        };
        self.runner.progress.evaluation(&row);
        trace.push(row);
        Ok(j)
    }

    /// Nelder-Mead ([`search::minimise`]) from the start values; the best point's
    /// parameter values and why the search ended.
    fn search(&self) -> Result<(Vec<f64>, String), RunError> {
        let s = &self.setup.targets.search;
        let free = self.free();
        // The fold is the identity on [0, 1]: a value's unit coordinate is its point.
        let x0: Vec<f64> = free
            .iter()
            .zip(&self.plan.free)
            .map(|(p, &i)| p.unit_of(self.values[i]))
            .collect();
        let limits = s.for_stage(self.plan.name);
        let settings = search::SearchSettings {
            initial_step: limits.initial_step,
            tolerance: limits.tolerance,
            max_iterations: limits.max_iterations,
        };
        let found =
            search::minimise(&x0, settings, &|u| self.evaluate(u))?.map_err(RunError::Model)?;
        Ok((values_at(&free, &found.point), found.reason))
    }
}
