//! `diagnose --model dem`: which micro-effect is the DEM missing?
//!
//! The current model is the DEM as configured (`--config`, `--effects`): nothing of it is
//! fitted. Every micro-effect not switched on is a candidate, with one parameter fitted
//! by a small deterministic search ([`KNOBS`]): a log-spaced grid over the parameter's
//! range, then the two geometric midpoints beside the best grid value; for
//! `strength_scatter`, each distribution other than the current one. All simulations of a
//! stage run side by side.
//!
//! The ranking (`candidates`): the residual sum of squares over the peak strengths and
//! the residual strengths where the table has them; AICc with `k = fitted parameters + 1`
//! (the current DEM: 0); cross-validated RMSE over `K = min(rows, 10)` folds (row `i` in
//! fold `i mod K`), where each fold takes the searched value that fits the other folds
//! best. The verdict is the ROM's ([`super::judge`]): each strength judged apart, against
//! the noise floor, with column terms and weak evidence.
//!
//! The search's phases (grid, refinement, each candidate's best, ranking, verdict) are
//! one function each, in one file because they share `Setting` and `Searched`.

use super::{judge, predict, tests_of, DemModel, Outcome, Progress};
use crate::diagnosis::{
    replicate_scatter, trend_outs, CandidateOut, ColumnTermOut, FittedOut, ModelOut, Report, Tried,
    VerdictOut,
};
use crate::error::{InputError, RunError};
use crate::measurements::Table;
use crate::rom_model::{trends_of, CovariateTrend};
use rockjoint_core::diagnose::criteria::{significant, SIGNIFICANT_DELTA_IC};
use rockjoint_core::diagnose::select::{aicc_of, CV_FOLDS};
use rockjoint_core::diagnose::verdict::strongest_trend;
use rockjoint_core::micro_effects::{MicroEffect, Search, SearchValues, CATALOGUE};
use rockjoint_core::params::RunParams;
use rockjoint_core::rom::Quantity;
use std::sync::LazyLock;

/// A candidate micro-effect ([`CATALOGUE`]) and the parameter its search fits.
#[derive(Clone, Copy)]
pub struct Knob {
    pub effect: &'static dyn MicroEffect,
    pub search: Search,
}

/// The DEM micro-effects `diagnose --model dem` tries, with their search ranges (each
/// effect's file in `rockjoint_core::micro_effects` says why its range): every catalogue
/// entry with a searched parameter.
pub static KNOBS: LazyLock<Vec<Knob>> = LazyLock::new(|| {
    CATALOGUE
        .iter()
        .filter_map(|&effect| effect.search().map(|search| Knob { effect, search }))
        .collect()
});

/// A parameter set of the search and what it is.
#[derive(Clone, Debug)]
struct Setting {
    knob: usize,
    value: f64,
    label: String,
    params: RunParams,
}

fn set(knob: &Knob, base: &RunParams, value: f64) -> RunParams {
    let mut p = *base;
    knob.effect.set(&mut p.effects, value);
    p
}

fn setting(k: usize, base: &RunParams, value: f64, label: String) -> Setting {
    Setting {
        knob: k,
        value,
        label,
        params: set(&KNOBS[k], base, value),
    }
}

/// The grid of every candidate (stage 1).
fn first_settings(base: &RunParams, candidates: &[usize]) -> Vec<Setting> {
    let mut out = Vec::new();
    for &k in candidates {
        match KNOBS[k].search.values {
            SearchValues::Log { lo, hi, points } => {
                for i in 0..points {
                    let v = lo * (hi / lo).powf(i as f64 / (points - 1).max(1) as f64);
                    let v = round3(v);
                    out.push(setting(k, base, v, format!("{v}")));
                }
            }
            SearchValues::Choices(names) => {
                let current = KNOBS[k].effect.choice(&base.effects);
                for (i, name) in names.iter().enumerate() {
                    if current != Some(i) {
                        out.push(setting(k, base, i as f64, (*name).to_string()));
                    }
                }
            }
        }
    }
    out
}

/// Three significant digits (values a person can type into a config).
fn round3(v: f64) -> f64 {
    if v <= 0.0 || !v.is_finite() {
        return v;
    }
    let e = 10f64.powi(v.log10().floor() as i32 - 2);
    (v / e).round() * e
}

/// Squared errors and point counts per row (peak, and residual strength where measured).
fn row_errors(table: &Table, outcomes: &[Outcome]) -> Option<Vec<(f64, usize)>> {
    table
        .rows
        .iter()
        .zip(outcomes)
        .map(|(r, o)| {
            let p = o.as_ref().ok()?;
            let e = r.observation.peak_mpa - p.peak_mpa;
            let mut sq = (e * e, 1);
            if let Some(m) = r.observation.residual_mpa {
                let e = m - p.residual_mpa;
                sq = (sq.0 + e * e, 2);
            }
            Some(sq)
        })
        .collect()
}

fn rss(errors: &[(f64, usize)]) -> (f64, usize) {
    errors
        .iter()
        .fold((0.0, 0), |(s, n), &(e, k)| (s + e, n + k))
}

/// Cross-validated RMSE of a search: each fold takes the setting fitting the others best.
fn cross_validated(settings: &[Vec<(f64, usize)>]) -> f64 {
    let rows = settings.first().map_or(0, Vec::len);
    let folds = rows.clamp(1, CV_FOLDS);
    let (mut sq, mut n) = (0.0, 0usize);
    for fold in 0..folds {
        let train = |errs: &Vec<(f64, usize)>| -> f64 {
            errs.iter()
                .enumerate()
                .filter(|(i, _)| i % folds != fold)
                .map(|(_, e)| e.0)
                .sum()
        };
        let Some(best) = settings.iter().min_by(|a, b| train(a).total_cmp(&train(b))) else {
            return f64::INFINITY;
        };
        for (_, e) in best.iter().enumerate().filter(|(i, _)| i % folds == fold) {
            sq += e.0;
            n += e.1;
        }
    }
    (sq / n.max(1) as f64).sqrt()
}

/// What a candidate's search found.
struct Searched {
    knob: usize,
    /// Every value tried, in order of value.
    tried: Vec<Tried>,
    /// Index into `tried` of the best value (none when every run failed).
    best: Option<usize>,
    /// Per value tried: the squared errors per row, or none when a run failed.
    errors: Vec<RowErrors>,
}

/// Squared errors per row of every setting, or why the current DEM could not be scored.
type RowErrors = Option<Vec<(f64, usize)>>;

/// Diagnoses `table` with `model` (`--model dem`): the current DEM against every
/// micro-effect it does not switch on, each searched.
pub fn report(
    model: &DemModel,
    table: &Table,
    noise_pct: Option<f64>,
    progress: &dyn Progress,
) -> Result<Report, RunError> {
    let tests = tests_of(table)?;
    let candidates: Vec<usize> = (0..KNOBS.len())
        .filter(|&k| !model.effects.iter().any(|e| e == KNOBS[k].effect.name()))
        .collect();
    let run = |variants: &[RunParams]| {
        predict(
            variants,
            &tests,
            model.threads,
            model.cache.as_ref(),
            progress,
        )
    };

    // Stage 1: the current DEM and every candidate's grid, side by side.
    let mut settings = first_settings(&model.base, &candidates);
    let mut variants = vec![model.base];
    variants.extend(settings.iter().map(|s| s.params));
    let mut outcomes = run(&variants)?;
    let current = outcomes.remove(0);
    let current_errors = current_errors(table, &current)?;

    // Stage 2: the midpoints beside the best grid value of each log-spaced search.
    let refine = refinements(&model.base, &candidates, &settings, &outcomes, table);
    if !refine.is_empty() {
        outcomes.extend(run(&refine.iter().map(|s| s.params).collect::<Vec<_>>())?);
        settings.extend(refine);
    }

    let searched: Vec<Searched> = candidates
        .iter()
        .map(|&k| searched(k, &settings, &outcomes, table))
        .collect();
    let (rss0, n) = rss(&current_errors);
    let rmse0 = (rss0 / n.max(1) as f64).sqrt();
    let aicc0 = aicc_of(n, 0, rss0);
    let cands = ranked(&searched, aicc0, rmse0);

    let residuals: Vec<f64> = table
        .rows
        .iter()
        .zip(&current)
        .map(|(r, o)| r.observation.peak_mpa - o.as_ref().map_or(f64::NAN, |p| p.peak_mpa))
        .collect();
    // The DEM reads all four condition columns.
    let trends = trends_of(&residuals, |_| true, table);

    // Each strength judged by the ROM's rules.
    let per_knob: Vec<judge::Searched> = candidates
        .iter()
        .map(|&k| judge::Searched {
            name: KNOBS[k].effect.name(),
            mechanism: KNOBS[k].effect.mechanism(),
            values: (0..settings.len())
                .filter(|&i| settings[i].knob == k)
                .map(|i| (settings[i].label.clone(), outcomes[i].as_slice()))
                .collect(),
        })
        .collect();
    let (cols, columns_skipped) = crate::diagnosis::columns::candidates(table, |c| {
        rockjoint_core::rom::CONDITION_COLUMNS.contains(&c)
    });
    let residual_points = table
        .rows
        .iter()
        .filter(|r| r.observation.residual_mpa.is_some())
        .count();
    let mut quantities = Vec::new();
    let mut decision = Vec::new();
    let mut column_terms = Vec::new();
    for q in [Quantity::Peak, Quantity::Residual] {
        if q == Quantity::Residual && residual_points < 3 {
            continue;
        }
        let Some(j) = judge::judge(q, table, &current, &per_knob, noise_pct) else {
            continue;
        };
        let mechanism = |name: &str| {
            per_knob
                .iter()
                .find(|s| s.name == name)
                .map_or(String::new(), |s| s.mechanism.to_string())
        };
        let (v, lines) = judge::words(&j, &cols, mechanism);
        decision.extend(lines);
        for c in &j.columns {
            column_terms.push(ColumnTermOut {
                column: cols[c.column].name.clone(),
                quantity: q.as_str().into(),
                rmse_mpa: c.rmse_mpa,
                cv_rmse_mpa: Some(c.cv_rmse_mpa),
                delta_ic: c.delta_ic,
                form: c.form.as_str().into(),
                size: judge::column_size(c, &cols[c.column], q),
                significant: c.significant,
            });
        }
        quantities.push(judge::out(&j, v));
    }
    // The verdict: the first strength with a finding (peak first), else the peak's.
    let pick = quantities
        .iter()
        .position(|q| q.verdict.kind != "no_missing_effect")
        .unwrap_or(0);
    let mut verdict = match quantities.get(pick) {
        Some(q) => q.verdict.clone(),
        None => verdict(cands.first(), &trends, rmse0),
    };
    for (_, other) in quantities.iter().enumerate().filter(|(k, _)| *k != pick) {
        verdict
            .explanation
            .push_str(&format!(" Meanwhile, {}", other.verdict.explanation));
    }
    Ok(Report {
        data_file: table.path.display().to_string(),
        rows: table.rows.len(),
        replicate_scatter_mpa: replicate_scatter(table),
        model: ModelOut {
            effects: model.effects.clone(),
            rmse_mpa: rmse0,
            cv_rmse_mpa: rmse0,
            aicc: aicc0,
            description: format!(
                "{}, as configured (nothing fitted), on {} ({} rows)",
                model.describe(),
                table.path.display(),
                table.rows.len()
            ),
        },
        verdict,
        candidates: cands,
        trends: trend_outs(&trends),
        quantities,
        column_terms,
        columns_skipped,
        decision,
    })
}

/// The current DEM's squared errors per row; a failed run of it leaves nothing to
/// diagnose, and the error names the test.
fn current_errors(table: &Table, current: &[Outcome]) -> Result<Vec<(f64, usize)>, InputError> {
    row_errors(table, current).ok_or_else(|| {
        let (row, why) = table
            .rows
            .iter()
            .zip(current)
            .find_map(|(r, o)| o.as_ref().err().map(|e| (r, e.clone())))
            .map_or((None, String::new()), |(r, e)| (Some(r), e));
        InputError(format!(
            "{}:{}: the current DEM's run of test {} failed ({why}): nothing to diagnose",
            table.path.display(),
            row.map_or(0, |r| r.line),
            row.map_or("?", |r| r.test_id.as_str())
        ))
    })
}

/// Stage 2 of the search: for every log-spaced candidate, the geometric midpoints on
/// either side of its best grid value (where the grid goes on).
fn refinements(
    base: &RunParams,
    candidates: &[usize],
    settings: &[Setting],
    outcomes: &[Vec<Outcome>],
    table: &Table,
) -> Vec<Setting> {
    let mut refine = Vec::new();
    for &k in candidates {
        let SearchValues::Log { lo, hi, points } = KNOBS[k].search.values else {
            continue;
        };
        let mine: Vec<usize> = (0..settings.len())
            .filter(|&i| settings[i].knob == k)
            .collect();
        let scored: Vec<f64> = mine
            .iter()
            .map(|&i| row_errors(table, &outcomes[i]).map_or(f64::INFINITY, |e| rss(&e).0))
            .collect();
        let Some(best) = (0..mine.len())
            .filter(|&j| scored[j].is_finite())
            .min_by(|&a, &b| scored[a].total_cmp(&scored[b]))
        else {
            continue;
        };
        let step = (hi / lo).powf(0.5 / (points - 1).max(1) as f64);
        let v = settings[mine[best]].value;
        for (side, exists) in [(1.0 / step, best > 0), (step, best + 1 < mine.len())] {
            if exists {
                let m = round3(v * side);
                refine.push(setting(k, base, m, format!("{m}")));
            }
        }
    }
    refine
}

/// Every value candidate `k` tried, in order of value, and the best.
fn searched(k: usize, settings: &[Setting], outcomes: &[Vec<Outcome>], table: &Table) -> Searched {
    let mut idx: Vec<usize> = (0..settings.len())
        .filter(|&i| settings[i].knob == k)
        .collect();
    idx.sort_by(|&a, &b| settings[a].value.total_cmp(&settings[b].value));
    let errors: Vec<RowErrors> = idx
        .iter()
        .map(|&i| row_errors(table, &outcomes[i]))
        .collect();
    let tried: Vec<Tried> = idx
        .iter()
        .zip(&errors)
        .map(|(&i, e)| Tried {
            value: settings[i].value,
            label: settings[i].label.clone(),
            rmse_mpa: e.as_ref().map(|e| {
                let (s, n) = rss(e);
                (s / n.max(1) as f64).sqrt()
            }),
        })
        .collect();
    let best = (0..tried.len())
        .filter(|&j| errors[j].is_some())
        .min_by(|&a, &b| {
            let r = |j: usize| errors[j].as_ref().map_or(f64::INFINITY, |e| rss(e).0);
            r(a).total_cmp(&r(b)).then(a.cmp(&b))
        });
    Searched {
        knob: k,
        tried,
        best,
        errors,
    }
}

/// The candidates scored against the current DEM (AICc `aicc0`, RMSE `rmse0`), best
/// first by AICc, with their ranks by cross-validated error.
fn ranked(searched: &[Searched], aicc0: f64, rmse0: f64) -> Vec<CandidateOut> {
    let mut cands: Vec<CandidateOut> = searched
        .iter()
        .filter_map(|s| {
            let best = s.best?;
            let knob = &KNOBS[s.knob];
            let valid: Vec<Vec<(f64, usize)>> = s.errors.iter().flatten().cloned().collect();
            let (r, n) = rss(s.errors[best].as_ref()?);
            let aicc = aicc_of(n, 1, r);
            let cv = cross_validated(&valid);
            let delta = aicc - aicc0;
            Some(CandidateOut {
                effect: knob.effect.name().into(),
                rmse_mpa: (r / n.max(1) as f64).sqrt(),
                cv_rmse_mpa: cv,
                delta_ic: delta,
                significant: significant(delta, cv, rmse0),
                cv_rank: 0,
                mechanism: knob.effect.mechanism().into(),
                acts_on: vec![],
                fitted: Some(FittedOut {
                    param: knob.search.param.into(),
                    unit: knob.search.unit.into(),
                    value: s.tried[best].value,
                    label: s.tried[best].label.clone(),
                    tried: s.tried.clone(),
                }),
            })
        })
        .collect();
    cands.sort_by(|a, b| {
        a.delta_ic
            .total_cmp(&b.delta_ic)
            .then(a.cv_rmse_mpa.total_cmp(&b.cv_rmse_mpa))
    });
    let mut by_cv: Vec<usize> = (0..cands.len()).collect();
    by_cv.sort_by(|&a, &b| cands[a].cv_rmse_mpa.total_cmp(&cands[b].cv_rmse_mpa));
    for (rank, &i) in by_cv.iter().enumerate() {
        cands[i].cv_rank = rank + 1;
    }
    cands
}

/// The verdict: the best candidate when significant, else the column the residuals
/// follow, else none missing.
fn verdict(best: Option<&CandidateOut>, trends: &[CovariateTrend], rmse0: f64) -> VerdictOut {
    let out =
        |kind: &str, effect: Option<String>, covariate: Option<String>, explanation| VerdictOut {
            kind: kind.into(),
            effects: effect.iter().cloned().collect(),
            effect,
            covariate,
            explanation,
            quantity: None,
            rule: None,
            rival: None,
            rows_to_settle: None,
        };
    if let Some(best) = best.filter(|c| c.significant) {
        let f = best.fitted.as_ref();
        return out(
            "missing_effect",
            Some(best.effect.clone()),
            None,
            format!(
                "missing DEM micro-effect `{}` ({} = {}): {}. Switching it on takes the RMSE from {rmse0:.3} to {:.3} MPa ({:+.0} %), cross-validated {rmse0:.3} -> {:.3} MPa, AICc {:+.1}.",
                best.effect,
                f.map_or("", |f| f.param.as_str()),
                f.map_or("", |f| f.label.as_str()),
                best.mechanism,
                best.rmse_mpa,
                100.0 * (best.rmse_mpa - rmse0) / rmse0,
                best.cv_rmse_mpa,
                best.delta_ic
            ),
        );
    }
    let core_trends: Vec<_> = trends.iter().map(|t| t.trend).collect();
    match strongest_trend(&core_trends) {
        Some(i) => {
            let t = &trends[i];
            out(
                "unexplained_structure",
                None,
                Some(t.name.clone()),
                format!(
                    "unexplained structure: the DEM's residuals follow `{}` (slope {:+.4} MPa per unit, p = {:.1e}), and no micro-effect in the search explains it.",
                    t.name, t.trend.slope, t.trend.p_value
                ),
            )
        }
        None => out(
            "no_missing_effect",
            None,
            None,
            format!(
                "no missing micro-effect: none lowers AICc by more than {SIGNIFICANT_DELTA_IC} with a lower cross-validated error, and the residuals follow no column; RMSE {rmse0:.3} MPa."
            ),
        ),
    }
}
