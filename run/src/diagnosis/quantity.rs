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
//! floor is tested on its own relative residuals ([`super::reference`]). Candidates are
//! single effects, sets of effects added together ([`super::combinations`]) and column
//! terms; the contenders the rules weigh are the best of each kind, the greedy path (the
//! best single effect with its best companion), and the best candidate with some support
//! that does not pass.

use super::combinations::{self, CombinationTried};
use super::reference::{self, Reference};
pub use super::tried::{relative_residuals, ColumnTried, EffectTried, Noise};
use crate::error::InputError;
use crate::measurements::Table;
use crate::rom_model::{trends_of, CovariateTrend};
use rockjoint_core::diagnose::column_term::ColumnTerm;
use rockjoint_core::diagnose::criteria::{passes, supported};
use rockjoint_core::diagnose::noise::FloorTest;
use rockjoint_core::diagnose::select::{
    self, diagnose_scoped, screen_scoped, with_cross_validation, Diagnosis, Evaluated,
};
use rockjoint_core::diagnose::verdict::{decide, Contender, Pick, QuantityVerdict, Weighed};
use rockjoint_core::rom::fit::Scope;
use rockjoint_core::rom::{ModelSpec, Observation, Params, Quantity, RomError};

/// The judgement of one quantity.
#[derive(Clone, Debug)]
pub struct Judged {
    pub quantity: Quantity,
    /// How the model was fitted for this judgement.
    pub fitted_on: &'static str,
    /// The model judged (with the peak's effect added, for the residual, when there is one).
    pub model: Evaluated,
    /// The effects added before judging (residual strength only: the peak's finding).
    pub added: Vec<usize>,
    pub effects: Vec<EffectTried>,
    /// Sets of effects tried together, best first.
    pub combinations: Vec<CombinationTried>,
    pub columns: Vec<ColumnTried>,
    pub floor: FloorTest,
    /// The reference fit behind the floor (when neither given nor from replicates).
    pub reference: Option<Reference>,
    pub trends: Vec<CovariateTrend>,
    pub verdict: QuantityVerdict,
}

fn err(table: &Table) -> impl Fn(RomError) -> InputError + '_ {
    move |e| InputError(format!("{}: {e}", table.path.display()))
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
    added: Vec<usize>,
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

    let combinations =
        combinations::tried(q, spec, data, &scope, &model, &effects).map_err(err(table))?;
    let (floor, reference) = reference::floor(
        q,
        spec,
        &scope,
        data,
        noise,
        &model,
        &effects,
        &combinations,
        &columns,
    )?;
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
    let cv = |e: &Evaluated| e.score(q).cv_rmse_mpa;
    let effect = Contender::best(
        effects
            .iter()
            .enumerate()
            .filter(|(_, e)| e.significant)
            .map(|(i, e)| (i, e.delta_ic, cv(&e.evaluated))),
    );
    let single = effect.map(|c| effects[c.index].effect);
    let passing_sets = || {
        combinations
            .iter()
            .enumerate()
            .filter(|(_, c)| c.significant)
    };
    let greedy = single.and_then(|e| {
        Contender::best(
            passing_sets()
                .filter(|(_, c)| c.holds(e) && c.effects.len() == 2)
                .map(|(i, c)| (i, c.delta_ic, cv(&c.evaluated))),
        )
    });
    let combination = Contender::best(
        passing_sets()
            .filter(|(_, c)| single.is_none_or(|e| !c.holds(e)))
            .map(|(i, c)| (i, c.delta_ic, cv(&c.evaluated))),
    );
    let column = Contender::best(
        columns
            .iter()
            .enumerate()
            .filter(|(_, c)| c.significant)
            .map(|(i, c)| (i, c.delta_ic, c.evaluated.score(q).cv_rmse_mpa)),
    );
    let m = model.score(q);
    let support = |e: &Evaluated, delta_ic: f64| {
        let s = e.score(q);
        supported(
            delta_ic,
            s.cv_rmse_mpa,
            m.cv_rmse_mpa,
            s.rmse_mpa,
            m.rmse_mpa,
        )
    };
    let weak = weakest_link(&effects, &combinations, |e, d| support(e, d));
    let verdict = decide(&Weighed {
        at_floor: floor.at_floor,
        effect,
        greedy,
        combination,
        column,
        weak,
        trends: &core_trends,
    });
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
        combinations,
        columns,
        floor,
        reference,
        trends,
        verdict,
    })
}

impl Judged {
    /// The effects the verdict names as missing (catalogue indices, catalogue order): one,
    /// a set, or none (weak evidence names none to add).
    pub fn named_effects(&self) -> Vec<usize> {
        if self.verdict.kind != rockjoint_core::diagnose::VerdictKind::MissingEffect {
            return vec![];
        }
        self.pointed_effects()
    }

    /// The effects the verdict points to, whatever its strength of evidence.
    pub fn pointed_effects(&self) -> Vec<usize> {
        match (self.verdict.effect, self.verdict.combination) {
            (Some(k), _) => vec![self.effects[k].effect],
            (_, Some(k)) => self.combinations[k].effects.clone(),
            _ => vec![],
        }
    }
}

/// The best explanation (single effect or set, lowest AICc) with some support that does
/// not pass; effects acting on the other strength only are never pointed to.
fn weakest_link(
    effects: &[EffectTried],
    combinations: &[CombinationTried],
    support: impl Fn(&Evaluated, f64) -> bool,
) -> Option<Pick> {
    let singles = effects
        .iter()
        .enumerate()
        .filter(|(_, e)| e.acts && !e.significant && support(&e.evaluated, e.delta_ic))
        .map(|(i, e)| (Pick::Effect(i), e.delta_ic));
    let sets = combinations
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.significant && support(&c.evaluated, c.delta_ic))
        .map(|(i, c)| (Pick::Combination(i), c.delta_ic));
    singles
        .chain(sets)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, _)| p)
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
    let peak = judge(
        Quantity::Peak,
        spec,
        start,
        data,
        noise,
        vec![],
        Some(joint),
    )?;
    let mut out = vec![];
    let residual_points = data.iter().filter(|o| o.residual_mpa.is_some()).count();
    let peak_effects = peak.named_effects();
    if residual_points >= 3 {
        let wider = peak_effects
            .iter()
            .try_fold(*spec, |s, &e| s.with(e).ok())
            .filter(|w| w.is_complete());
        let (spec_r, start_r) = match wider {
            Some(wider) => (wider, start.map(|p| select::extend(spec, p, &wider))),
            None => (*spec, start.copied()),
        };
        let added = if spec_r != *spec {
            peak_effects
        } else {
            vec![]
        };
        let residual = judge(
            Quantity::Residual,
            &spec_r,
            start_r.as_ref(),
            data,
            noise,
            added,
            Some(joint),
        )?;
        out.push(peak);
        out.push(residual);
    } else {
        out.push(peak);
    }
    Ok(out)
}
