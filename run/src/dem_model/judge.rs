//! `diagnose --model dem` judged by the rules of the ROM's diagnosis
//! ([`rockjoint_core::diagnose::verdict::decide`]), per quantity: the peak strength, and
//! the residual strength when the table has at least 3.
//!
//! - **Candidates**: each micro-effect's searched values ([`super::search`]); on each
//!   quantity the value that fits that quantity's points best. AICc with one parameter
//!   against the DEM's none, cross-validated RMSE (each fold takes the value fitting the
//!   other folds best), the error cut: [`passes`].
//! - **Column terms**: every extra column of the table as a factor on the DEM's
//!   prediction (a factor per level, or `1 + b u` in the value or its logarithm), fitted
//!   in closed form (`b = sum e p u / sum (p u)^2`, a level's factor `sum y p / sum p^2`)
//!   and cross-validated by refitting on the other folds: no simulation needed.
//! - **Noise floor**: `--noise-pct`, else replicate tests, else an over-flexible reference
//!   for a model with nothing fitted: the DEM's predictions times a factor linear in every
//!   condition column that varies (the angle, the logarithms of the normal stress and of
//!   `1 + cycles`, the amplitude) and in every column term, with a scale of its own,
//!   fitted by linear least squares; the lack-of-fit F test against it
//!   ([`reference_test`]).
//! - **Weak evidence**: as for the ROM; on a table too small for a one-parameter AICc
//!   (`n <= 3`) a candidate that lowers the cross-validated error and cuts the RMSE by the
//!   margin is pointed to, with the rows that would settle it.
//!
//! Pairs of micro-effects are not searched: each pair is a grid of grids, the simulations
//! of one candidate squared.

use super::Outcome;
use crate::diagnosis::columns::{candidates as column_candidates, TableColumn};
use crate::diagnosis::report::{NoiseOut, QuantityCandidateOut, QuantityOut, VerdictOut};
use crate::measurements::Table;
use crate::rom_model::{trends_of, CovariateTrend};
use rockjoint_core::diagnose::column_term::{
    ColumnForm, ColumnTerm, LEVEL_FACTOR_BOUNDS, SLOPE_BOUNDS,
};
use rockjoint_core::diagnose::criteria::{passes, supported, MIN_ERROR_CUT, SIGNIFICANT_DELTA_IC};
use rockjoint_core::diagnose::noise::{
    floor_test, reference_test, replicate_scatter, FloorKind, FloorTest, Scatter, Source,
    FLOOR_ALPHA,
};
use rockjoint_core::diagnose::select::{aicc_of, points_for_margin, CV_FOLDS};
use rockjoint_core::diagnose::verdict::{decide, Contender, Pick, QuantityVerdict, Rule, Weighed};
use rockjoint_core::rom::{Observation, Quantity, CONDITION_COLUMNS};

/// Most rows a projection looks at, as a multiple of the table's.
const MAX_ROWS_FACTOR: usize = 20;

/// One micro-effect's search as the judgement sees it: its name, and per value tried the
/// label and the outcomes of every row.
pub struct Searched<'a> {
    pub name: &'a str,
    pub mechanism: &'a str,
    pub values: Vec<(String, &'a [Outcome])>,
}

/// A candidate judged on one quantity.
#[derive(Clone, Debug)]
pub struct Tried {
    pub name: String,
    pub label: String,
    pub rss: f64,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    pub delta_ic: f64,
    pub significant: bool,
}

/// A column term on one quantity.
#[derive(Clone, Debug)]
pub struct ColumnTried {
    pub column: usize,
    pub form: ColumnForm,
    pub params: Vec<f64>,
    pub rss: f64,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    pub delta_ic: f64,
    pub significant: bool,
}

/// One quantity judged.
pub struct Judged {
    pub quantity: Quantity,
    pub points: usize,
    pub rss: f64,
    pub rmse_mpa: f64,
    pub effects: Vec<Tried>,
    pub columns: Vec<ColumnTried>,
    pub floor: FloorTest,
    pub trends: Vec<CovariateTrend>,
    pub verdict: QuantityVerdict,
}

fn measured(o: &Observation, q: Quantity) -> Option<f64> {
    match q {
        Quantity::Peak => Some(o.peak_mpa),
        Quantity::Residual => o.residual_mpa,
    }
}

fn predicted(o: &Outcome, q: Quantity) -> Option<f64> {
    o.as_ref().ok().map(|p| match q {
        Quantity::Peak => p.peak_mpa,
        Quantity::Residual => p.residual_mpa,
    })
}

/// Squared errors of `q` per row (`None` where the row does not measure it); `None` when
/// a run failed.
fn errors(table: &Table, outcomes: &[Outcome], q: Quantity) -> Option<Vec<Option<f64>>> {
    table
        .rows
        .iter()
        .zip(outcomes)
        .map(|(r, o)| match measured(&r.observation, q) {
            None => Some(None),
            Some(y) => predicted(o, q).map(|p| Some((y - p) * (y - p))),
        })
        .collect()
}

fn total(e: &[Option<f64>], rows: impl Fn(usize) -> bool) -> (f64, usize) {
    e.iter()
        .enumerate()
        .filter(|(i, _)| rows(*i))
        .filter_map(|(_, v)| *v)
        .fold((0.0, 0), |(s, n), v| (s + v, n + 1))
}

fn rmse(rss: f64, n: usize) -> f64 {
    (rss / n.max(1) as f64).sqrt()
}

/// Cross-validated RMSE of a one-parameter search: each fold takes the value fitting the
/// other folds best.
fn cross_validated(settings: &[Vec<Option<f64>>], rows: usize) -> f64 {
    let folds = rows.clamp(1, CV_FOLDS);
    let (mut sq, mut n) = (0.0, 0usize);
    for fold in 0..folds {
        let train = |e: &Vec<Option<f64>>| total(e, |i| i % folds != fold).0;
        let Some(best) = settings.iter().min_by(|a, b| train(a).total_cmp(&train(b))) else {
            return f64::INFINITY;
        };
        let (s, k) = total(best, |i| i % folds == fold);
        sq += s;
        n += k;
    }
    rmse(sq, n)
}

/// A column term fitted in closed form on the rows `rows` (measured `y`, DEM `p`).
fn fit_column(
    col: &TableColumn,
    form: ColumnForm,
    q: Quantity,
    yp: &[Option<(f64, f64)>],
    rows: impl Fn(usize) -> bool,
) -> Vec<f64> {
    let term = ColumnTerm {
        values: &col.values,
        form,
        quantity: q,
    };
    let clamp = |v: f64, (lo, hi): (f64, f64)| if v.is_finite() { v.clamp(lo, hi) } else { 1.0 };
    match form {
        ColumnForm::Levels { count } => (1..count)
            .map(|level| {
                let (mut num, mut den) = (0.0, 0.0);
                for (i, v) in yp.iter().enumerate().filter(|(i, _)| rows(*i)) {
                    if let Some((y, p)) = v {
                        if col.values[i] as usize == level && col.values[i].is_finite() {
                            num += y * p;
                            den += p * p;
                        }
                    }
                }
                if den > 0.0 {
                    clamp(num / den, LEVEL_FACTOR_BOUNDS)
                } else {
                    1.0
                }
            })
            .collect(),
        _ => {
            let (mut num, mut den) = (0.0, 0.0);
            for (i, v) in yp.iter().enumerate().filter(|(i, _)| rows(*i)) {
                if let Some((y, p)) = v {
                    // The factor minus one at slope 1: u itself.
                    let u = term.factor_at(&[1.0], col.values[i]) - 1.0;
                    num += (y - p) * p * u;
                    den += (p * u) * (p * u);
                }
            }
            let b = if den > 0.0 { num / den } else { 0.0 };
            vec![if b.is_finite() {
                b.clamp(SLOPE_BOUNDS.0, SLOPE_BOUNDS.1)
            } else {
                0.0
            }]
        }
    }
}

fn column_sq(
    col: &TableColumn,
    form: ColumnForm,
    q: Quantity,
    params: &[f64],
    yp: &[Option<(f64, f64)>],
    rows: impl Fn(usize) -> bool,
) -> (f64, usize) {
    let term = ColumnTerm {
        values: &col.values,
        form,
        quantity: q,
    };
    yp.iter()
        .enumerate()
        .filter(|(i, _)| rows(*i))
        .filter_map(|(i, v)| v.map(|(y, p)| (i, y, p)))
        .fold((0.0, 0), |(s, n), (i, y, p)| {
            let f = p * term.factor_at(params, col.values[i]);
            (s + (y - f) * (y - f), n + 1)
        })
}

/// The reference fit's relative residuals and parameter count: the DEM's predictions times
/// `1 + sum b_j g_j` by linear least squares (`g_0 = 1`, a scale; `g_j` the centred
/// condition and column regressors that vary).
fn reference(
    data: &[Observation],
    cols: &[TableColumn],
    yp: &[Option<(f64, f64)>],
) -> (Vec<f64>, usize) {
    let centred = |v: Vec<f64>| -> Option<Vec<f64>> {
        let (lo, hi) = v
            .iter()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        (hi > lo).then(|| {
            v.iter()
                .map(|x| {
                    if x.is_finite() {
                        (x - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
                    } else {
                        0.0
                    }
                })
                .collect()
        })
    };
    let mut regressors: Vec<Vec<f64>> = vec![vec![1.0; data.len()]];
    let conditions: [fn(&Observation) -> f64; 4] = [
        |o| o.condition.angle_deg,
        |o| o.condition.normal_stress_mpa.ln(),
        |o| (1.0 + o.condition.cycles).ln(),
        |o| o.condition.amplitude,
    ];
    for f in conditions {
        if let Some(g) = centred(data.iter().map(f).collect()) {
            regressors.push(g);
        }
    }
    for col in cols {
        match col.forms.first() {
            Some(ColumnForm::Levels { count }) => {
                for level in 1..*count {
                    regressors.push(
                        col.values
                            .iter()
                            .map(|&v| (v.is_finite() && v as usize == level) as u8 as f64)
                            .collect(),
                    );
                }
            }
            Some(_) => {
                if let Some(g) = centred(col.values.clone()) {
                    regressors.push(g);
                }
            }
            None => {}
        }
    }
    // y - p = sum b_j (p g_j), by least squares (SVD: a regressor that duplicates another
    // gets no weight instead of failing).
    let rows: Vec<(usize, f64, f64)> = yp
        .iter()
        .enumerate()
        .filter_map(|(i, v)| v.map(|(y, p)| (i, y, p)))
        .collect();
    let k = regressors.len().min(rows.len().saturating_sub(1));
    regressors.truncate(k);
    let x = nalgebra::DMatrix::from_fn(rows.len(), k, |r, j| {
        let (i, _, p) = rows[r];
        p * regressors[j][i]
    });
    let e = nalgebra::DVector::from_iterator(rows.len(), rows.iter().map(|&(_, y, p)| y - p));
    let b = x
        .svd(true, true)
        .solve(&e, 1e-12)
        .map(|b| b.iter().copied().collect::<Vec<f64>>())
        .unwrap_or_else(|_| vec![0.0; k]);
    let r: Vec<f64> = rows
        .iter()
        .map(|&(i, y, p)| {
            let f = p * (1.0 + (0..k).map(|j| b[j] * regressors[j][i]).sum::<f64>());
            (y - f) / y
        })
        .collect();
    (r, k)
}

/// Judges quantity `q`: the DEM's `current` outcomes, the candidates' searches.
pub fn judge(
    q: Quantity,
    table: &Table,
    current: &[Outcome],
    searched: &[Searched],
    noise_pct: Option<f64>,
) -> Option<Judged> {
    let e0 = errors(table, current, q)?;
    let (rss0, n) = total(&e0, |_| true);
    if n == 0 {
        return None;
    }
    let rmse0 = rmse(rss0, n);
    let ic0 = aicc_of(n, 0, rss0);
    let undetermined = n <= 3;
    let data: Vec<Observation> = table.observations();

    let mut effects = Vec::new();
    for s in searched {
        let per_value: Vec<(usize, Vec<Option<f64>>)> = s
            .values
            .iter()
            .enumerate()
            .filter_map(|(k, (_, o))| errors(table, o, q).map(|e| (k, e)))
            .collect();
        let Some((best, e)) = per_value
            .iter()
            .min_by(|a, b| total(&a.1, |_| true).0.total_cmp(&total(&b.1, |_| true).0))
        else {
            continue;
        };
        let (rss, _) = total(e, |_| true);
        let cv = cross_validated(
            &per_value.iter().map(|(_, e)| e.clone()).collect::<Vec<_>>(),
            table.rows.len(),
        );
        let delta_ic = aicc_of(n, 1, rss) - ic0;
        let r = rmse(rss, n);
        effects.push(Tried {
            name: s.name.into(),
            label: s.values[*best].0.clone(),
            rss,
            rmse_mpa: r,
            cv_rmse_mpa: cv,
            delta_ic,
            significant: passes(delta_ic, cv, rmse0, r, rmse0),
        });
    }

    let yp: Vec<Option<(f64, f64)>> = table
        .rows
        .iter()
        .zip(current)
        .map(|(r, o)| Some((measured(&r.observation, q)?, predicted(o, q)?)))
        .collect();
    let (cols, _) = column_candidates(table, |c| CONDITION_COLUMNS.contains(&c));
    let mut columns = Vec::new();
    for (k, col) in cols.iter().enumerate() {
        let mut best: Option<ColumnTried> = None;
        for &form in &col.forms {
            let params = fit_column(col, form, q, &yp, |_| true);
            let (rss, _) = column_sq(col, form, q, &params, &yp, |_| true);
            let folds = table.rows.len().clamp(1, CV_FOLDS);
            let (mut sq, mut m) = (0.0, 0usize);
            for fold in 0..folds {
                let p = fit_column(col, form, q, &yp, |i| i % folds != fold);
                let (s, c) = column_sq(col, form, q, &p, &yp, |i| i % folds == fold);
                sq += s;
                m += c;
            }
            let cv = rmse(sq, m);
            let delta_ic = aicc_of(n, params.len(), rss) - ic0;
            let r = rmse(rss, n);
            let tried = ColumnTried {
                column: k,
                form,
                significant: passes(delta_ic, cv, rmse0, r, rmse0),
                params,
                rss,
                rmse_mpa: r,
                cv_rmse_mpa: cv,
                delta_ic,
            };
            if best.as_ref().is_none_or(|b| tried.rss < b.rss) {
                best = Some(tried);
            }
        }
        columns.extend(best);
    }

    let r0: Vec<f64> = yp.iter().flatten().map(|(y, p)| (y - p) / y).collect();
    let floor = match (
        noise_pct,
        replicate_scatter(&data, q, |i, j| table.replicates(i, j)),
    ) {
        (Some(pct), _) => floor_test(
            r0.into_iter(),
            0,
            Scatter {
                relative_sd: pct / 100.0,
                dof: 0,
                source: Source::Given,
            },
        ),
        (None, Some(s)) => floor_test(r0.into_iter(), 0, s),
        (None, None) => {
            let (r, k) = reference(&data, &cols, &yp);
            reference_test(r0.into_iter(), 0, r.into_iter(), k)
        }
    };

    let residuals: Vec<f64> = yp
        .iter()
        .map(|v| v.map_or(f64::NAN, |(y, p)| y - p))
        .collect();
    let trends = trends_of(&residuals, |_| true, table);
    let core_trends: Vec<_> = trends.iter().map(|t| t.trend).collect();
    let effect = Contender::best(
        effects
            .iter()
            .enumerate()
            .filter(|(_, e)| e.significant)
            .map(|(i, e)| (i, e.delta_ic, e.cv_rmse_mpa)),
    );
    let column = Contender::best(
        columns
            .iter()
            .enumerate()
            .filter(|(_, c)| c.significant)
            .map(|(i, c)| (i, c.delta_ic, c.cv_rmse_mpa)),
    );
    let weak = effects
        .iter()
        .enumerate()
        .filter(|(_, e)| !e.significant)
        .filter(|(_, e)| {
            supported(e.delta_ic, e.cv_rmse_mpa, rmse0, e.rmse_mpa, rmse0)
                || (undetermined
                    && e.cv_rmse_mpa < rmse0
                    && e.rmse_mpa <= (1.0 - MIN_ERROR_CUT) * rmse0)
        })
        .min_by(|a, b| a.1.rmse_mpa.total_cmp(&b.1.rmse_mpa))
        .map(|(i, _)| Pick::Effect(i));
    let verdict = decide(&Weighed {
        at_floor: floor.at_floor,
        effect,
        greedy: None,
        combination: None,
        column,
        weak,
        trends: &core_trends,
    });
    Some(Judged {
        quantity: q,
        points: n,
        rss: rss0,
        rmse_mpa: rmse0,
        effects,
        columns,
        floor,
        trends,
        verdict,
    })
}

/// A column term's fitted factor in words: "x 0.85 where `saturated` = 1", or its values
/// at the ends of the column's range.
pub fn column_size(c: &ColumnTried, col: &TableColumn, q: Quantity) -> String {
    let what = format!("the DEM's {} strength", q.as_str());
    match c.form {
        ColumnForm::Levels { .. } => {
            let parts: Vec<String> = col
                .labels
                .iter()
                .skip(1)
                .zip(&c.params)
                .map(|(l, f)| format!("x {f:.2} where `{}` = {l}", col.name))
                .collect();
            format!("{what} {}", parts.join(", "))
        }
        form => {
            let term = ColumnTerm {
                values: &col.values,
                form,
                quantity: q,
            };
            let (lo, hi) = col.range();
            format!(
                "{what} x {:.2} at `{}` = {lo} to x {:.2} at {hi} ({})",
                term.factor_at(&c.params, lo),
                col.name,
                term.factor_at(&c.params, hi),
                form.as_str()
            )
        }
    }
}

/// The rows at which the named candidate would settle, if new rows behave like these.
fn rows_to_settle(j: &Judged, e: &Tried) -> Option<usize> {
    let max = MAX_ROWS_FACTOR * j.points.max(1);
    let by_margin = points_for_margin(j.points, j.rss, 0, e.rss, 1, max)?;
    let by_floor = if j.floor.p_value.is_nan() {
        by_margin
    } else {
        (j.points..=max).find(|&k| j.floor.p_value_with(k) < FLOOR_ALPHA)?
    };
    Some(by_margin.max(by_floor))
}

fn floor_words(f: &FloorTest) -> String {
    let scatter = match f.scatter.source {
        Source::Given => "as given by --noise-pct",
        Source::Replicates => "from replicate tests",
        Source::Reference => "from the over-flexible reference fit",
        Source::Unavailable => "",
    };
    match f.kind {
        _ if f.p_value.is_nan() => format!(
            "misfit ({:.1} %) cannot be judged against the scatter: too few rows for a reference fit",
            100.0 * f.relative_rmse
        ),
        FloorKind::ChiSquare => format!(
            "misfit {:.1} % against a scatter of {:.1} % ({scatter}; chi-square {:.1} on {} dof, p = {:.2e})",
            100.0 * f.relative_rmse,
            100.0 * f.scatter.relative_sd,
            f.statistic,
            f.dof,
            f.p_value
        ),
        FloorKind::LackOfFit {
            dof_numerator,
            dof_denominator,
        } => format!(
            "misfit {:.1} % against a scatter of {:.1} % ({scatter}; lack-of-fit F {:.2} on ({dof_numerator}, {dof_denominator}) dof, p = {:.2e})",
            100.0 * f.relative_rmse,
            100.0 * f.scatter.relative_sd,
            f.statistic,
            f.p_value
        ),
    }
}

/// The verdict on one quantity, in words, and its decision lines.
pub fn words(
    j: &Judged,
    cols: &[TableColumn],
    mechanism: impl Fn(&str) -> String,
) -> (VerdictOut, Vec<String>) {
    let q = j.quantity.as_str();
    let v = j.verdict;
    let e = v.effect.map(|k| &j.effects[k]);
    let gain = |e: &Tried| {
        format!(
            "switching it on ({}) takes the {q} RMSE from {:.3} to {:.3} MPa ({:+.0} %), cross-validated {:.3} -> {:.3} MPa, AICc {:+.1}",
            e.label,
            j.rmse_mpa,
            e.rmse_mpa,
            100.0 * (e.rmse_mpa - j.rmse_mpa) / j.rmse_mpa,
            j.rmse_mpa,
            e.cv_rmse_mpa,
            e.delta_ic
        )
    };
    let floor = floor_words(&j.floor);
    let settle = |e: &Tried| {
        match rows_to_settle(j, e) {
        Some(n) if n > j.points => format!(
            " About {} more tests like these ({n} in all) would settle it.",
            n - j.points
        ),
        Some(_) => String::new(),
        None => " No number of tests like these would settle it: tests where the candidates differ would.".into(),
    }
    };
    let explanation = match (v.rule, e) {
        (Rule::Effect, Some(e)) => format!(
            "missing DEM micro-effect `{}` in the {q} strength: {}. {}. The DEM's {floor}.",
            e.name,
            mechanism(&e.name),
            gain(e)
        ),
        (Rule::NoiseFloor | Rule::SmallGain, Some(e)) => format!(
            "weak evidence for the DEM micro-effect `{}` in the {q} strength: {}, but {}.{}",
            e.name,
            gain(e),
            if v.rule == Rule::NoiseFloor {
                format!("the {floor} is within the scatter")
            } else if j.points <= 3 {
                format!(
                    "{} tests are too few to judge a fitted parameter by AICc",
                    j.points
                )
            } else {
                format!("the gain falls short of the margin (AICc lower by more than {SIGNIFICANT_DELTA_IC})")
            },
            settle(e)
        ),
        (Rule::Column, _) | (Rule::NoiseFloor, None) if v.column.is_some() => {
            let c = &j.columns[v.column.unwrap_or(0)];
            format!(
                "{}unexplained structure in the {q} strength: {} takes the DEM's {q} RMSE from {:.3} to {:.3} MPa (cross-validated {:.3}, AICc {:+.1}); no micro-effect in the search explains it. The DEM's {floor}.",
                if v.rule == Rule::NoiseFloor { "weak evidence of " } else { "" },
                column_size(c, &cols[c.column], j.quantity),
                j.rmse_mpa,
                c.rmse_mpa,
                c.cv_rmse_mpa,
                c.delta_ic
            )
        }
        (Rule::Trend, _) => {
            let t = &j.trends[v.covariate.unwrap_or(0)];
            format!(
                "unexplained structure in the {q} strength: the DEM's residuals follow `{}` (slope {:+.4} MPa per unit, p = {:.1e}), and no micro-effect in the search explains it. The DEM's {floor}.",
                t.name, t.trend.slope, t.trend.p_value
            )
        }
        (Rule::NoiseFloor, _) => format!(
            "the DEM's {q} strength needs nothing: its {floor} is within the scatter; RMSE {:.3} MPa.",
            j.rmse_mpa
        ),
        _ => format!(
            "no missing micro-effect in the {q} strength: none lowers its AICc by more than {SIGNIFICANT_DELTA_IC} with a lower cross-validated error and cuts its RMSE by {:.0} % or more, and its residuals follow no column; RMSE {:.3} MPa; the DEM's {floor}.",
            100.0 * MIN_ERROR_CUT,
            j.rmse_mpa
        ),
    };
    let covariate = match v.rule {
        Rule::Column | Rule::NoiseFloor => v.column.map(|k| cols[j.columns[k].column].name.clone()),
        Rule::Trend => v.covariate.map(|k| j.trends[k].name.clone()),
        _ => None,
    };
    let named: Vec<String> = e.map(|e| e.name.clone()).into_iter().collect();
    let passing: Vec<String> = j
        .effects
        .iter()
        .filter(|e| e.significant)
        .map(|e| format!("`{}` {:+.1}", e.name, e.delta_ic))
        .chain(
            j.columns
                .iter()
                .filter(|c| c.significant)
                .map(|c| format!("a `{}` factor {:+.1}", cols[c.column].name, c.delta_ic)),
        )
        .collect();
    let lines = vec![
        format!(
            "{q} strength ({} tests, the DEM as configured, nothing fitted): {floor}, so {}.",
            j.points,
            if j.floor.at_floor {
                "at the noise floor"
            } else if j.floor.p_value.is_nan() {
                "no floor"
            } else {
                "above the noise floor"
            }
        ),
        format!(
            "  passing on the {q} points (AICc lower by more than {SIGNIFICANT_DELTA_IC}, lower cross-validated error, RMSE cut by at least {:.0} %): {}.",
            100.0 * MIN_ERROR_CUT,
            if passing.is_empty() { "none".to_string() } else { passing.join(", ") }
        ),
        format!("  rule: {}", v.rule.as_str()),
    ];
    let verdict = VerdictOut {
        kind: v.kind.as_str().into(),
        effect: named.first().cloned(),
        effects: named,
        covariate,
        explanation,
        quantity: Some(q.into()),
        rule: Some(v.rule.as_str().into()),
        rival: None,
        rows_to_settle: match (v.kind, e) {
            (rockjoint_core::diagnose::VerdictKind::WeakEvidence, Some(e)) => rows_to_settle(j, e),
            _ => None,
        },
    };
    (verdict, lines)
}

/// The quantity as the report gives it.
pub fn out(j: &Judged, verdict: VerdictOut) -> QuantityOut {
    let f = &j.floor;
    QuantityOut {
        quantity: j.quantity.as_str().into(),
        fitted_on: "nothing: the DEM as configured".into(),
        added_effects: vec![],
        points: j.points,
        rmse_mpa: j.rmse_mpa,
        cv_rmse_mpa: j.rmse_mpa,
        noise: NoiseOut::of(f, None),
        candidates: j
            .effects
            .iter()
            .map(|e| QuantityCandidateOut {
                effect: e.name.clone(),
                acts_on_quantity: true,
                rmse_mpa: e.rmse_mpa,
                cv_rmse_mpa: e.cv_rmse_mpa,
                delta_ic: e.delta_ic,
                significant: e.significant,
            })
            .collect(),
        combinations: vec![],
        verdict,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem_model::Prediction;

    fn table(csv: &str) -> Table {
        let text = format!("test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa{csv}");
        Table::parse(std::path::Path::new("dem-lab.csv"), text.as_bytes()).unwrap()
    }

    fn outcomes(peaks: &[f64]) -> Vec<Outcome> {
        peaks
            .iter()
            .map(|&p| {
                Ok(Prediction {
                    peak_mpa: p,
                    residual_mpa: 0.5 * p,
                    cracks_tensile: 0,
                    cracks_shear: 0,
                    state_hash: String::new(),
                })
            })
            .collect()
    }

    /// A lab that weakens with the cycles by 3 % per ten cycles, and a DEM that does not;
    /// the candidate's values span too little, right and too much.
    fn lab(rows: usize) -> (Table, Vec<Outcome>, Vec<Vec<Outcome>>) {
        let mut csv = String::from("\n");
        let (mut dem, mut near, mut right, mut far) = (vec![], vec![], vec![], vec![]);
        for k in 0..rows {
            let n = (k % 6) as f64 * 10.0;
            let sigma = 1.0 + (k / 6) as f64 * 0.5;
            let base = 2.0 * sigma;
            let wobble = 1.0 + 0.01 * (((k * 7) % 5) as f64 - 2.0);
            let truth = base * (1.0 - 0.03 * n / 10.0);
            csv.push_str(&format!(
                "T{k},30,{sigma},{},{n},{:.5}\n",
                if n > 0.0 { 0.5 } else { 0.0 },
                truth * wobble
            ));
            dem.push(base);
            near.push(base * (1.0 - 0.01 * n / 10.0));
            right.push(truth);
            far.push(base * (1.0 - 0.06 * n / 10.0));
        }
        (
            table(&csv),
            outcomes(&dem),
            vec![outcomes(&near), outcomes(&right), outcomes(&far)],
        )
    }

    fn searched(values: &[Vec<Outcome>]) -> Vec<Searched<'_>> {
        vec![Searched {
            name: "bond_fatigue",
            mechanism: "fatigue",
            values: values
                .iter()
                .enumerate()
                .map(|(i, o)| (format!("{i}"), o.as_slice()))
                .collect(),
        }]
    }

    #[test]
    fn a_strong_gain_on_enough_tests_is_a_missing_micro_effect() {
        let (t, dem, values) = lab(24);
        let j = judge(Quantity::Peak, &t, &dem, &searched(&values), None).unwrap();
        assert_eq!(j.verdict.kind.as_str(), "missing_effect", "{:?}", j.effects);
        assert_eq!(j.effects[0].label, "1", "the right value is fitted");
        assert!(!j.floor.at_floor && j.floor.scatter.source == Source::Reference);
        let (v, lines) = words(&j, &[], |_| "fatigue".into());
        assert_eq!(v.effects, vec!["bond_fatigue".to_string()]);
        assert!(v
            .explanation
            .contains("missing DEM micro-effect `bond_fatigue`"));
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn three_tests_are_weak_evidence_with_the_tests_that_would_settle_it() {
        let (t, dem, values) = lab(3);
        let j = judge(Quantity::Peak, &t, &dem, &searched(&values), None).unwrap();
        // A fitted parameter on three points has no finite AICc, and no reference fits.
        assert!(j.effects[0].delta_ic.is_infinite());
        assert_eq!(j.floor.scatter.source, Source::Unavailable);
        assert_eq!(
            (j.verdict.kind.as_str(), j.verdict.rule),
            ("weak_evidence", Rule::SmallGain),
            "{:?} {} {:?}",
            j.effects,
            j.rmse_mpa,
            j.floor
        );
        let (v, _) = words(&j, &[], |_| "fatigue".into());
        assert_eq!(v.effect.as_deref(), Some("bond_fatigue"));
        let n = v.rows_to_settle.expect("a count of tests");
        assert!(n > 3, "{n}");
        assert!(v.explanation.contains("too few"), "{}", v.explanation);
        // A given scatter larger than the misfit: within it, and nothing passed.
        let j = judge(Quantity::Peak, &t, &dem, &searched(&values), Some(50.0)).unwrap();
        assert!(j.floor.at_floor);
        assert_eq!(
            (j.verdict.kind.as_str(), j.verdict.rule),
            ("no_missing_effect", Rule::NoiseFloor)
        );
    }

    #[test]
    fn a_column_no_micro_effect_explains_is_named() {
        // The lab is weaker by 15 % where `saturated` = 1; the candidate changes nothing.
        let mut csv = String::from(",saturated\n");
        let mut dem = vec![];
        for k in 0..24 {
            let sigma = 1.0 + (k % 4) as f64;
            let wet = ((k / 4) % 2) as f64;
            let wobble = 1.0 + 0.01 * (((k * 7) % 5) as f64 - 2.0);
            let y = 2.0 * sigma * if wet == 1.0 { 0.85 } else { 1.0 } * wobble;
            csv.push_str(&format!("T{k},30,{sigma},0,0,{y:.5},{wet}\n"));
            dem.push(2.0 * sigma);
        }
        let t = table(&csv);
        let dem = outcomes(&dem);
        let same = vec![dem.clone()];
        let j = judge(Quantity::Peak, &t, &dem, &searched(&same), None).unwrap();
        assert_eq!(j.verdict.rule, Rule::Column, "{:?}", j.columns);
        let c = &j.columns[j.verdict.column.unwrap()];
        assert!((c.params[0] - 0.85).abs() < 0.02, "{:?}", c.params);
        let (cols, _) = column_candidates(&t, |c| CONDITION_COLUMNS.contains(&c));
        let (v, _) = words(&j, &cols, |_| String::new());
        assert_eq!(v.covariate.as_deref(), Some("saturated"));
        assert!(
            v.explanation.contains("x 0.85 where `saturated` = 1"),
            "{}",
            v.explanation
        );
    }
}
