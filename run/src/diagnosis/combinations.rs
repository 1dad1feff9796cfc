//! Effects in combination: when two effects are missing at once, one flexible effect can
//! absorb part of both and beat each of them alone, so the diagnosis also scores sets of
//! effects added together, on the same footing as a single effect (the same fit, AICc over
//! the quantity's points, cross-validation, error cut).
//!
//! - **Pairs**: every pair of effects not in the model whose members act on the quantity
//!   and which the model admits together (a pair may hold an effect and the one it needs,
//!   `asperity_degradation` with `amplitude_sensitivity`, which neither alone can be).
//! - **Triples**: each of the [`TRIPLE_BEAM`] best pairs with every third effect, when
//!   the table leaves at least [`TRIPLE_SPARE_POINTS`] points beyond their parameters: a
//!   beam, not all triples, since a triple worth naming holds a pair that already fits well.
//!
//! A set passes as a single effect does, and, in addition, **every member pays**: the set
//! beats the set without that member (a single effect, or a pair) as a candidate must beat
//! the model: AICc lower by more than 10, a lower cross-validated error where the smaller
//! set was cross-validated, and the smaller set's RMSE cut by
//! [`MIN_ERROR_CUT`](rockjoint_core::diagnose::criteria::MIN_ERROR_CUT) (what the member
//! would have to do if it were added after the others), so that no effect rides along on
//! the others' gain. A member the
//! others cannot do without (one an effect requires) is not asked to.
//!
//! A set is fitted from the best two of its parts already fitted (its members alone, the
//! pair a triple grows from), and cross-validated only where the verdict could read it
//! ([`tried`]).

use super::tried::EffectTried;
use rockjoint_core::diagnose::criteria::passes;
use rockjoint_core::diagnose::select::{extend, screen_scoped, with_cross_validation, Evaluated};
use rockjoint_core::rom::fit::Scope;
use rockjoint_core::rom::{ModelSpec, Observation, Quantity, RomError};

/// Pairs extended to triples.
pub const TRIPLE_BEAM: usize = 3;

/// Points a triple's fit must leave beyond its free parameters.
pub const TRIPLE_SPARE_POINTS: usize = 20;

/// A set of effects tried together on one quantity.
#[derive(Clone, Debug)]
pub struct CombinationTried {
    /// Catalogue indices, in catalogue order.
    pub effects: Vec<usize>,
    pub evaluated: Evaluated,
    /// AICc on this quantity's points minus the model's.
    pub delta_ic: f64,
    /// Passes rule 1 on this quantity.
    pub significant: bool,
}

impl CombinationTried {
    pub fn holds(&self, effect: usize) -> bool {
        self.effects.contains(&effect)
    }
}

/// The effects the model may gain for quantity `q`: not in it, acting on `q`.
fn addable(spec: &ModelSpec, q: Quantity) -> Vec<usize> {
    (0..spec.catalogue().len())
        .filter(|&e| !spec.contains(e) && spec.catalogue()[e].acts_on().contains(&q))
        .collect()
}

/// Fits `spec` plus `set` on what `scope` sees: from the best single fit among the set's
/// members (or the model's), exploring the other members' starts.
#[allow(clippy::too_many_arguments)]
fn fit_set(
    q: Quantity,
    spec: &ModelSpec,
    set: &[usize],
    data: &[Observation],
    scope: &Scope,
    model: &Evaluated,
    singles: &[EffectTried],
    also: Option<&CombinationTried>,
) -> Result<Option<Evaluated>, RomError> {
    let mut wider = *spec;
    for &e in set {
        wider = match wider.with(e) {
            Ok(w) => w,
            Err(RomError::TooManyParams { .. }) => return Ok(None),
            Err(e) => return Err(e),
        };
    }
    if !wider.is_complete() {
        return Ok(None);
    }
    // Warm starts: the parts of the set already fitted (its members alone, the pair a
    // triple grows from), best first. Two parts: a descent from each, each part's own
    // starts having been explored when it was fitted. One part (a member that needs the
    // other has no fit alone): from it, exploring the starts of the members it lacks.
    let mut parts: Vec<&Evaluated> = singles
        .iter()
        .filter(|s| set.contains(&s.effect))
        .map(|s| &s.evaluated)
        .chain(also.map(|c| &c.evaluated))
        .collect();
    parts.sort_by(|a, b| a.score(q).rss.total_cmp(&b.score(q).rss));
    let mut runs: Vec<(&Evaluated, ModelSpec)> = Vec::new();
    if parts.len() >= 2 {
        runs.extend(parts.iter().take(2).map(|p| (*p, spec.baseline())));
    } else {
        let from = parts.first().copied().unwrap_or(model);
        let mut explore = spec.baseline();
        for &e in set.iter().filter(|&&e| !from.spec.contains(e)) {
            explore = explore.with(e)?;
        }
        runs.push((from, explore));
    }
    let mut best: Option<Evaluated> = None;
    for (from, explore) in runs {
        let start = extend(&from.spec, &from.fit.params, &wider);
        match screen_scoped(&wider, data, scope, &start, explore) {
            Ok(e) if best.as_ref().is_none_or(|b| e.fit.rss < b.fit.rss) => best = Some(e),
            // Not enough data for this many parameters: not a candidate here.
            Ok(_) | Err(RomError::TooFewData { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(best)
}

/// Scores a fitted set against the model, without its cross-validation (NaN): the folds
/// are paid for only where the verdict could read them ([`tried`]).
fn screened(
    q: Quantity,
    effects: Vec<usize>,
    screened: Evaluated,
    model: &Evaluated,
) -> CombinationTried {
    CombinationTried {
        effects,
        delta_ic: screened.quantity_aicc(q) - model.quantity_aicc(q),
        evaluated: screened,
        significant: false,
    }
}

/// The fit could pass against the model (AICc and error cut; the folds not yet paid).
fn could_pass(q: Quantity, c: &CombinationTried, model: &Evaluated) -> bool {
    let (s, m) = (c.evaluated.score(q), model.score(q));
    passes(c.delta_ic, f64::NEG_INFINITY, 0.0, s.rmse_mpa, m.rmse_mpa)
}

/// Every pair, then the triples of the beam, each fitted and scored on quantity `q`;
/// sorted best first (lowest AICc, then catalogue order).
///
/// Cross-validation, most of the cost, goes down the sets that could pass in order of
/// AICc and stops past the margin above the first set that passes: that set beats every
/// later one in AICc by the margin, whether or not it holds the best single effect, and
/// none of them is its rival. A set not cross-validated is not significant; its
/// `cv_rmse_mpa` is NaN.
pub fn tried(
    q: Quantity,
    spec: &ModelSpec,
    data: &[Observation],
    scope: &Scope,
    model: &Evaluated,
    singles: &[EffectTried],
) -> Result<Vec<CombinationTried>, RomError> {
    let pool = addable(spec, q);
    let mut out = Vec::new();
    for (k, &a) in pool.iter().enumerate() {
        for &b in &pool[k + 1..] {
            if let Some(e) = fit_set(q, spec, &[a, b], data, scope, model, singles, None)? {
                out.push(screened(q, vec![a, b], e, model));
            }
        }
    }
    let order = |x: &CombinationTried, y: &CombinationTried| {
        x.delta_ic
            .total_cmp(&y.delta_ic)
            .then(x.effects.cmp(&y.effects))
    };
    out.sort_by(order);
    let points = model.score(q).points;
    let beam: Vec<CombinationTried> = out.iter().take(TRIPLE_BEAM).cloned().collect();
    for pair in &beam {
        for &c in pool.iter().filter(|c| !pair.holds(**c)) {
            let mut set = pair.effects.clone();
            set.push(c);
            set.sort_unstable();
            if out.iter().any(|t| t.effects == set) {
                continue;
            }
            let params = pair.evaluated.fit.free_params + spec.catalogue()[c].params().len();
            if points < params + TRIPLE_SPARE_POINTS {
                continue;
            }
            if let Some(e) = fit_set(q, spec, &set, data, scope, model, singles, Some(pair))? {
                out.push(screened(q, set, e, model));
            }
        }
    }
    out.sort_by(order);
    let margin = rockjoint_core::diagnose::criteria::SIGNIFICANT_DELTA_IC;
    // The first set that passes. A set more than the margin above it cannot change the
    // verdict (the anchor beats it), nor be its rival; one holding it is the anchor with a
    // passenger.
    let mut anchor: Option<usize> = None;
    for k in 0..out.len() {
        if let Some(a) = anchor {
            if out[k].delta_ic >= out[a].delta_ic + margin {
                break;
            }
            if out[a].effects.iter().all(|&e| out[k].holds(e)) {
                continue;
            }
        }
        if !could_pass(q, &out[k], model) {
            continue;
        }
        out[k].evaluated = with_cross_validation(out[k].evaluated, data, scope)?;
        let s = out[k].evaluated.score(q);
        let m = model.score(q);
        out[k].significant = passes(
            out[k].delta_ic,
            s.cv_rmse_mpa,
            m.cv_rmse_mpa,
            s.rmse_mpa,
            m.rmse_mpa,
        ) && every_member_pays(q, &out[k], singles, &out);
        if out[k].significant {
            anchor = anchor.or(Some(k));
        }
    }
    Ok(out)
}

/// True when the set beats, by the margin, each of its subsets one member smaller that
/// could be fitted.
fn every_member_pays(
    q: Quantity,
    set: &CombinationTried,
    singles: &[EffectTried],
    sets: &[CombinationTried],
) -> bool {
    use rockjoint_core::diagnose::criteria::{MIN_ERROR_CUT, SIGNIFICANT_DELTA_IC};
    let own = set.evaluated.score(q);
    set.effects.iter().all(|&member| {
        let rest: Vec<usize> = set
            .effects
            .iter()
            .copied()
            .filter(|&e| e != member)
            .collect();
        let smaller = if rest.len() == 1 {
            singles
                .iter()
                .find(|s| s.effect == rest[0])
                .map(|s| (s.delta_ic, *s.evaluated.score(q)))
        } else {
            sets.iter()
                .find(|c| c.effects == rest)
                .map(|c| (c.delta_ic, *c.evaluated.score(q)))
        };
        smaller.is_none_or(|(delta_ic, smaller)| {
            set.delta_ic < delta_ic - SIGNIFICANT_DELTA_IC
                && (smaller.cv_rmse_mpa.is_nan() || own.cv_rmse_mpa < smaller.cv_rmse_mpa)
                && own.rmse_mpa <= (1.0 - MIN_ERROR_CUT) * smaller.rmse_mpa
        })
    })
}
