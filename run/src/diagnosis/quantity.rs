//! Peak and residual strength judged apart ([`rockjoint_core::diagnose::verdict::decide`]).
//!
//! - **Peak**: the current model fitted to the peak strengths alone, so that a residual
//!   law that is wrong cannot pull the shared parameters (the basic friction angle, the
//!   degradation) and make the peak look wrong. Candidates: the effects that act on the
//!   peak, and a column term on the peak per column.
//! - **Residual**: the joint fit (the residual law borrows the peak's parameters, which
//!   is what it is judged on), with the effect named for the peak added first when there
//!   is one, so that the peak's own misfit is not blamed on the residual law. Candidates:
//!   the effects that act on the residual strength, and a column term on it per column.
//!
//! Each quantity's gains are its own points' AICc and cross-validated RMSE; the noise
//! floor is tested on its own relative residuals.

use super::columns::TableColumn;
use crate::error::InputError;
use crate::measurements::Table;
use crate::rom_model::{trends_of, CovariateTrend};
use rockjoint_core::diagnose::column_term::ColumnTerm;
use rockjoint_core::diagnose::noise::{self, FloorTest, Scatter, Source};
use rockjoint_core::diagnose::select::{
    self, diagnose_scoped, screen_scoped, with_cross_validation, Diagnosis, Evaluated,
};
use rockjoint_core::diagnose::verdict::{decide, Contender, QuantityVerdict};
use rockjoint_core::rom::fit::Scope;
use rockjoint_core::rom::{ModelSpec, Observation, Params, Quantity, RomError};

/// An effect tried on one quantity.
#[derive(Clone, Debug)]
pub struct EffectTried {
    /// Catalogue index.
    pub effect: usize,
    pub evaluated: Evaluated,
    /// AICc on this quantity's points minus the model's.
    pub delta_ic: f64,
    /// The effect acts on this quantity (else it is never credited here).
    pub acts: bool,
    /// Acts, and passes rule 1 on this quantity.
    pub significant: bool,
}

/// A column term tried on one quantity.
#[derive(Clone, Debug)]
pub struct ColumnTried {
    /// Index into the column candidates.
    pub column: usize,
    /// The better of the column's forms.
    pub form: rockjoint_core::diagnose::column_term::ColumnForm,
    pub evaluated: Evaluated,
    pub delta_ic: f64,
    pub significant: bool,
}

/// The judgement of one quantity.
#[derive(Clone, Debug)]
pub struct Judged {
    pub quantity: Quantity,
    /// How the model was fitted for this judgement.
    pub fitted_on: &'static str,
    /// The model judged (with the peak's effect added, for the residual, when there is one).
    pub model: Evaluated,
    /// The effect added before judging (residual strength only).
    pub added: Option<usize>,
    pub effects: Vec<EffectTried>,
    pub columns: Vec<ColumnTried>,
    pub floor: FloorTest,
    pub trends: Vec<CovariateTrend>,
    pub verdict: QuantityVerdict,
}

/// Where the scatter comes from when the user gives none.
pub struct Noise<'a> {
    /// `--noise-pct`, as a fraction.
    pub given: Option<f64>,
    pub columns: &'a [TableColumn],
    pub table: &'a Table,
}

fn err(table: &Table) -> impl Fn(RomError) -> InputError + '_ {
    move |e| InputError(format!("{}: {e}", table.path.display()))
}

/// Relative residuals `(y - f) / y` of quantity `q` (rows with `y > 0`).
fn relative_residuals(
    spec: &ModelSpec,
    scope: &Scope,
    params: &Params,
    data: &[Observation],
    q: Quantity,
) -> Vec<f64> {
    data.iter()
        .enumerate()
        .filter_map(|(i, o)| {
            let y = noise::measured(o, q).filter(|y| *y > 0.0)?;
            let p = scope.predict(spec, params, i, o);
            let f = match q {
                Quantity::Peak => p.peak_mpa,
                Quantity::Residual => p.residual_mpa,
            };
            Some((y - f) / y)
        })
        .collect()
}

/// The scope of quantity `q`'s judgement.
fn scope_of(q: Quantity, has_residual: bool) -> Scope<'static> {
    match q {
        Quantity::Peak if has_residual => Scope {
            quantities: [true, false],
            ..Scope::all()
        },
        _ => Scope::all(),
    }
}

/// Judges quantity `q` with the model `spec` (from `start`, or its defaults); `joint`: the
/// joint diagnosis of this same `spec` and `start`, when already made.
pub fn judge(
    q: Quantity,
    spec: &ModelSpec,
    start: Option<&Params>,
    data: &[Observation],
    noise: &Noise,
    added: Option<usize>,
    joint: Option<&Diagnosis>,
) -> Result<Judged, InputError> {
    let table = noise.table;
    let has_residual = data.iter().any(|o| o.residual_mpa.is_some());
    let scope = scope_of(q, has_residual);
    let made;
    let d = match joint {
        Some(d) if scope.quantities == [true, true] && d.model.spec == *spec => d,
        _ => {
            made = diagnose_scoped(spec, data, &scope, start).map_err(err(table))?;
            &made
        }
    };
    let model = d.model;
    let ic0 = model.quantity_aicc(q);
    let passes = rockjoint_core::diagnose::criteria::passes;
    let effects: Vec<EffectTried> = d
        .candidates
        .iter()
        .map(|c| {
            let acts = spec.catalogue()[c.effect].acts_on().contains(&q);
            let delta_ic = c.evaluated.quantity_aicc(q) - ic0;
            EffectTried {
                effect: c.effect,
                evaluated: c.evaluated,
                delta_ic,
                acts,
                significant: acts && {
                    let (e, m) = (c.evaluated.score(q), model.score(q));
                    passes(
                        delta_ic,
                        e.cv_rmse_mpa,
                        m.cv_rmse_mpa,
                        e.rmse_mpa,
                        m.rmse_mpa,
                    )
                },
            }
        })
        .collect();

    let mut columns: Vec<ColumnTried> = Vec::new();
    for (k, col) in noise.columns.iter().enumerate() {
        // Each form fitted; the one with the lower error on `q` is kept and, when it
        // could pass, cross-validated (the folds are most of the cost).
        let mut best: Option<(ColumnTerm, Evaluated)> = None;
        for &form in &col.forms {
            let term = ColumnTerm {
                values: &col.values,
                form,
                quantity: q,
            };
            let s = Scope {
                factor: Some(&term),
                ..scope
            };
            let start = s.extend(spec, &model.fit.params);
            match screen_scoped(spec, data, &s, &start, spec.baseline()) {
                Ok(e)
                    if best
                        .as_ref()
                        .is_none_or(|(_, b)| e.score(q).rss < b.score(q).rss) =>
                {
                    best = Some((term, e))
                }
                Ok(_) | Err(RomError::TooFewData { .. } | RomError::TooManyParams { .. }) => {}
                Err(e) => return Err(err(table)(e)),
            }
        }
        let Some((term, screened)) = best else {
            continue;
        };
        let delta_ic = screened.quantity_aicc(q) - ic0;
        let (c, m) = (screened.score(q), model.score(q));
        let could_pass = passes(delta_ic, f64::NEG_INFINITY, 0.0, c.rmse_mpa, m.rmse_mpa);
        let evaluated = if could_pass {
            let s = Scope {
                factor: Some(&term),
                ..scope
            };
            with_cross_validation(screened, data, &s).map_err(err(table))?
        } else {
            screened
        };
        columns.push(ColumnTried {
            column: k,
            form: term.form,
            evaluated,
            delta_ic,
            significant: could_pass
                && passes(
                    delta_ic,
                    evaluated.score(q).cv_rmse_mpa,
                    m.cv_rmse_mpa,
                    c.rmse_mpa,
                    m.rmse_mpa,
                ),
        });
    }

    let scatter = scatter_of(q, spec, &scope, data, noise, &model, &effects, &columns)?;
    let floor = noise::floor_test(
        relative_residuals(spec, &scope, &model.fit.params, data, q).into_iter(),
        model.fit.free_params,
        scatter,
    );
    let residuals: Vec<f64> = data
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let p = scope.predict(spec, &model.fit.params, i, o);
            match q {
                Quantity::Peak => o.peak_mpa - p.peak_mpa,
                Quantity::Residual => o.residual_mpa.map_or(f64::NAN, |r| r - p.residual_mpa),
            }
        })
        .collect();
    let reads = |c: &str| crate::rom_model::reads(spec, c);
    let trends = trends_of(&residuals, reads, table);
    let core_trends: Vec<_> = trends.iter().map(|t| t.trend).collect();
    let best = |it: &mut dyn Iterator<Item = (usize, f64, f64)>| {
        it.min_by(|a, b| {
            a.1.total_cmp(&b.1)
                .then(a.2.total_cmp(&b.2))
                .then(a.0.cmp(&b.0))
        })
        .map(|(index, delta_ic, cv_rmse_mpa)| Contender {
            index,
            delta_ic,
            cv_rmse_mpa,
        })
    };
    let effect = best(
        &mut effects
            .iter()
            .enumerate()
            .filter(|(_, e)| e.significant)
            .map(|(i, e)| (i, e.delta_ic, e.evaluated.score(q).cv_rmse_mpa)),
    );
    let column = best(
        &mut columns
            .iter()
            .enumerate()
            .filter(|(_, c)| c.significant)
            .map(|(i, c)| (i, c.delta_ic, c.evaluated.score(q).cv_rmse_mpa)),
    );
    let verdict = decide(floor.at_floor, effect, column, &core_trends);
    Ok(Judged {
        quantity: q,
        fitted_on: if scope.quantities[1] && has_residual {
            "peak and residual strengths jointly"
        } else {
            "the peak strengths"
        },
        model,
        added,
        effects,
        columns,
        floor,
        trends,
        verdict,
    })
}

/// The scatter of quantity `q`: given, from replicates, or the robust scale of the best
/// explanation's relative residuals.
#[allow(clippy::too_many_arguments)]
fn scatter_of(
    q: Quantity,
    spec: &ModelSpec,
    scope: &Scope,
    data: &[Observation],
    noise: &Noise,
    model: &Evaluated,
    effects: &[EffectTried],
    columns: &[ColumnTried],
) -> Result<Scatter, InputError> {
    if let Some(s) = noise.given {
        return Ok(Scatter {
            relative_sd: s,
            dof: 0,
            source: Source::Given,
        });
    }
    let table = noise.table;
    let same = |i: usize, j: usize| {
        data[i].condition == data[j].condition
            && table
                .covariates
                .iter()
                .all(|c| c.values[i].to_bits() == c.values[j].to_bits())
            && table.text_values.iter().all(|c| c[i] == c[j])
    };
    if let Some(s) = noise::replicate_scatter(data, q, same) {
        return Ok(s);
    }
    // The best explanation found: the lowest residual sum of squares on this quantity.
    let mut best = (model.score(q).rss, None, None);
    for (i, e) in effects.iter().enumerate() {
        if e.evaluated.score(q).rss < best.0 {
            best = (e.evaluated.score(q).rss, Some(i), None);
        }
    }
    for (i, c) in columns.iter().enumerate() {
        if c.evaluated.score(q).rss < best.0 {
            best = (c.evaluated.score(q).rss, None, Some(i));
        }
    }
    let (mut r, free) = match best {
        (_, Some(i), _) => {
            let e = &effects[i].evaluated;
            (
                relative_residuals(&e.spec, scope, &e.fit.params, data, q),
                e.fit.free_params,
            )
        }
        (_, _, Some(i)) => {
            let c = &columns[i];
            let col = &noise.columns[c.column];
            let term = ColumnTerm {
                values: &col.values,
                form: c.form,
                quantity: q,
            };
            let s = Scope {
                factor: Some(&term),
                ..*scope
            };
            (
                relative_residuals(spec, &s, &c.evaluated.fit.params, data, q),
                c.evaluated.fit.free_params,
            )
        }
        _ => (
            relative_residuals(spec, scope, &model.fit.params, data, q),
            model.fit.free_params,
        ),
    };
    noise::robust_scatter(&mut r, free).ok_or_else(|| {
        InputError(format!(
            "{}: too few {} strengths to estimate their scatter",
            table.path.display(),
            q.as_str()
        ))
    })
}

/// Both quantities (the residual only when the table measures it): the peak first, then
/// the residual with the peak's missing effect added. `joint`: [`diagnose_scoped`] of
/// `spec` from `start` over every row and both strengths, reused where it applies.
pub fn judge_all(
    spec: &ModelSpec,
    start: Option<&Params>,
    data: &[Observation],
    noise: &Noise,
    joint: &Diagnosis,
) -> Result<Vec<Judged>, InputError> {
    let peak = judge(Quantity::Peak, spec, start, data, noise, None, Some(joint))?;
    let mut out = vec![];
    let residual_points = data.iter().filter(|o| o.residual_mpa.is_some()).count();
    let peak_effect = peak.verdict.effect.map(|k| peak.effects[k].effect);
    if residual_points >= 3 {
        let (spec_r, start_r) = match peak_effect.and_then(|e| spec.with(e).ok()) {
            Some(wider) => {
                let start_r = start.map(|p| select::extend(spec, p, &wider));
                (wider, start_r)
            }
            None => (*spec, start.copied()),
        };
        let residual = judge(
            Quantity::Residual,
            &spec_r,
            start_r.as_ref(),
            data,
            noise,
            peak_effect.filter(|_| spec_r != *spec),
            Some(joint),
        )?;
        out.push(peak);
        out.push(residual);
    } else {
        out.push(peak);
    }
    Ok(out)
}
