//! Candidate selection: refit with each missing effect, rank by AICc and cross-validation.
//!
//! For a fit with residual sum of squares `S` over `n` points and `p` free parameters
//! (plus the noise variance, `k = p + 1`), the corrected Akaike criterion (Hurvich & Tsai
//! 1989) is
//!
//! ```text
//! AICc = n ln(S / n) + 2 k + 2 k (k + 1) / (n - k - 1)
//! ```
//!
//! A candidate's `delta_ic` is its AICc minus the current model's (negative: better).
//! Cross-validation is k-fold with `K = min(rows, 10)` folds, row `i` in fold `i mod K`
//! (deterministic), each fold refitted from the full fit's parameters.
//!
//! Every fit is also scored per quantity (peak, residual strength: [`Score`]), the same
//! AICc formula over that quantity's points ([`Evaluated::quantity_aicc`]), so that a
//! diagnosis can tell which strength a candidate improves.

use crate::rom::fit::{fit_scoped, FitOptions, FitReport, Scope, SCORING_TOLERANCE};
use crate::rom::model::MAX_PARAMS;
use crate::rom::{ModelSpec, Observation, Params, Quantity, RomError};

/// Folds of the cross-validation (at most).
pub const CV_FOLDS: usize = 10;

/// How a fit does on one quantity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Score {
    /// Data points of this quantity in the fit.
    pub points: usize,
    /// Residual sum of squares (MPa^2).
    pub rss: f64,
    pub rmse_mpa: f64,
    /// Cross-validated RMSE over this quantity's held-out points.
    pub cv_rmse_mpa: f64,
}

/// A model fitted and scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluated {
    pub spec: ModelSpec,
    pub fit: FitReport,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    pub aicc: f64,
    /// The same per quantity (`[peak, residual]`; no points where not fitted).
    pub scores: [Score; 2],
}

impl Evaluated {
    /// The score of one quantity.
    pub fn score(&self, q: Quantity) -> &Score {
        &self.scores[q.index()]
    }

    /// AICc over quantity `q`'s points alone, charged with every free parameter.
    pub fn quantity_aicc(&self, q: Quantity) -> f64 {
        let s = self.score(q);
        aicc_of(s.points, self.fit.free_params, s.rss)
    }
}

/// One candidate effect added to the current model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Catalogue index of the added effect.
    pub effect: usize,
    pub evaluated: Evaluated,
    /// AICc of the candidate minus the current model's.
    pub delta_ic: f64,
    /// Supported by both criteria (see [`mod@super::verdict`]).
    pub significant: bool,
}

/// The current model and every admissible candidate, best first.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    pub model: Evaluated,
    pub candidates: heapless::Vec<Candidate, 32>,
}

/// The corrected Akaike information criterion of a fit.
pub fn aicc(fit: &FitReport) -> f64 {
    aicc_of(fit.points, fit.free_params, fit.rss)
}

/// AICc of any model fitted to `points` data points with `free_params` parameters and
/// residual sum of squares `rss` (also used for the DEM's micro-effects).
pub fn aicc_of(points: usize, free_params: usize, rss: f64) -> f64 {
    let n = points as f64;
    let k = free_params as f64 + 1.0;
    let rss = rss.max(f64::MIN_POSITIVE * n);
    let correction = if n - k - 1.0 > 0.0 {
        2.0 * k * (k + 1.0) / (n - k - 1.0)
    } else {
        f64::INFINITY
    };
    n * libm::log(rss / n) + 2.0 * k + correction
}

/// The number of points at which a candidate would pass the AICc margin if more points
/// behaved like these: its residual sum of squares per point (`rss_candidate` against the
/// model's `rss_model` over `points`) kept, the penalties of `model_params` and
/// `candidate_params` charged at the new count ([`aicc_of`]). `None` when
/// the candidate does not lower the error, or not before `max_points`.
pub fn points_for_margin(
    points: usize,
    rss_model: f64,
    model_params: usize,
    rss_candidate: f64,
    candidate_params: usize,
    max_points: usize,
) -> Option<usize> {
    if rss_candidate.partial_cmp(&rss_model) != Some(core::cmp::Ordering::Less) || points == 0 {
        return None;
    }
    let per_point = |rss: f64, n: usize| rss / points as f64 * n as f64;
    (points..=max_points).find(|&n| {
        aicc_of(n, candidate_params, per_point(rss_candidate, n))
            - aicc_of(n, model_params, per_point(rss_model, n))
            < -super::criteria::SIGNIFICANT_DELTA_IC
    })
}

/// K-fold cross-validated RMSE of `spec`, each fold refitted from `params`.
pub fn cross_validate(
    spec: &ModelSpec,
    data: &[Observation],
    params: &Params,
) -> Result<f64, RomError> {
    cross_validate_scoped(spec, data, &Scope::all(), params).map(|(all, _)| all)
}

/// K-fold cross-validated RMSE of `spec` over what `scope` sees: over every point, and
/// per quantity (`[peak, residual]`; infinite where the folds cannot be fitted, 0 where
/// the quantity has no points).
pub fn cross_validate_scoped(
    spec: &ModelSpec,
    data: &[Observation],
    scope: &Scope,
    params: &Params,
) -> Result<(f64, [f64; 2]), RomError> {
    let rows = data
        .iter()
        .enumerate()
        .filter(|(i, _)| (scope.include)(*i))
        .count();
    let folds = rows.min(CV_FOLDS);
    let options = FitOptions {
        max_iterations: 100,
        explore: spec.baseline(),
        tolerance: SCORING_TOLERANCE,
    };
    let mut sq = [0.0; 2];
    let mut points = [0usize; 2];
    for fold in 0..folds {
        let in_fold = |i: usize| (scope.include)(i) && i % folds == fold;
        let train = |i: usize| (scope.include)(i) && !in_fold(i);
        let fold_scope = Scope {
            include: &train,
            ..*scope
        };
        let fitted = match fit_scoped(spec, data, &fold_scope, params, &options) {
            Ok(f) => f.params,
            // Too few rows left to determine the model: it cannot be validated.
            Err(RomError::TooFewData { .. }) => return Ok((f64::INFINITY, [f64::INFINITY; 2])),
            Err(e) => return Err(e),
        };
        for (i, o) in data.iter().enumerate().filter(|(i, _)| in_fold(*i)) {
            let pred = scope.predict(spec, &fitted, i, o);
            let counts = scope.counts(o);
            if counts[0] {
                sq[0] += (pred.peak_mpa - o.peak_mpa) * (pred.peak_mpa - o.peak_mpa);
                points[0] += 1;
            }
            if let (true, Some(r)) = (counts[1], o.residual_mpa) {
                sq[1] += (pred.residual_mpa - r) * (pred.residual_mpa - r);
                points[1] += 1;
            }
        }
    }
    let rmse = |s: f64, n: usize| libm::sqrt(s / n.max(1) as f64);
    Ok((
        rmse(sq[0] + sq[1], points[0] + points[1]),
        [rmse(sq[0], points[0]), rmse(sq[1], points[1])],
    ))
}

/// Fits and scores `spec`, from `start` and the listed starts of every effect in `explore`.
pub fn evaluate(
    spec: &ModelSpec,
    data: &[Observation],
    start: &Params,
    explore: ModelSpec,
) -> Result<Evaluated, RomError> {
    evaluate_scoped(spec, data, &Scope::all(), start, explore)
}

/// [`evaluate`] over what `scope` sees (`start` holds [`Scope::param_count`] values).
pub fn evaluate_scoped(
    spec: &ModelSpec,
    data: &[Observation],
    scope: &Scope,
    start: &Params,
    explore: ModelSpec,
) -> Result<Evaluated, RomError> {
    let screened = screen_scoped(spec, data, scope, start, explore)?;
    with_cross_validation(screened, data, scope)
}

/// [`evaluate_scoped`] without its cross-validation (the cross-validated RMSEs are NaN):
/// the fit and its scores, to screen a candidate before paying for the folds.
pub fn screen_scoped(
    spec: &ModelSpec,
    data: &[Observation],
    scope: &Scope,
    start: &Params,
    explore: ModelSpec,
) -> Result<Evaluated, RomError> {
    let options = FitOptions {
        explore,
        tolerance: SCORING_TOLERANCE,
        ..FitOptions::default()
    };
    let fitted = fit_scoped(spec, data, scope, start, &options)?;
    let mut scores = [Score::default(); 2];
    for (i, o) in data.iter().enumerate().filter(|(i, _)| (scope.include)(*i)) {
        let pred = scope.predict(spec, &fitted.params, i, o);
        let counts = scope.counts(o);
        let measured = [Some(o.peak_mpa), o.residual_mpa];
        let predicted = [pred.peak_mpa, pred.residual_mpa];
        for q in 0..2 {
            if let (true, Some(m)) = (counts[q], measured[q]) {
                scores[q].points += 1;
                scores[q].rss += (predicted[q] - m) * (predicted[q] - m);
            }
        }
    }
    for s in scores.iter_mut() {
        s.rmse_mpa = libm::sqrt(s.rss / s.points.max(1) as f64);
        s.cv_rmse_mpa = f64::NAN;
    }
    Ok(Evaluated {
        spec: *spec,
        fit: fitted,
        rmse_mpa: fitted.rmse(),
        cv_rmse_mpa: f64::NAN,
        aicc: aicc(&fitted),
        scores,
    })
}

/// A screened fit ([`screen_scoped`]) with its cross-validated RMSEs, folds refitted from
/// its parameters.
pub fn with_cross_validation(
    mut e: Evaluated,
    data: &[Observation],
    scope: &Scope,
) -> Result<Evaluated, RomError> {
    let (cv, cv_q) = cross_validate_scoped(&e.spec, data, scope, &e.fit.params)?;
    e.cv_rmse_mpa = cv;
    for (s, cv) in e.scores.iter_mut().zip(cv_q) {
        s.cv_rmse_mpa = if s.points > 0 { cv } else { 0.0 };
    }
    Ok(e)
}

/// Parameters of `wider` (a superset of `spec`) that keep `params`' fitted values and take
/// the defaults for the effects `spec` lacks.
pub fn extend(spec: &ModelSpec, params: &Params, wider: &ModelSpec) -> Params {
    let mut out = Params::defaults(wider);
    let mut from = 0;
    for (to, (owner, _)) in wider.layout().enumerate() {
        let shared = owner.is_none_or(|i| spec.contains(i));
        if shared && from < params.len && to < MAX_PARAMS {
            out.values[to] = params.values[from];
            from += 1;
        }
    }
    out
}

/// Fits `spec` (from `start`, or its defaults and listed starts), then each admissible
/// effect not in it, refitting everything; candidates sorted best first (lowest
/// `delta_ic`, then lowest cross-validated RMSE, then catalogue order).
pub fn diagnose(
    spec: &ModelSpec,
    data: &[Observation],
    start: Option<&Params>,
) -> Result<Diagnosis, RomError> {
    diagnose_scoped(spec, data, &Scope::all(), start)
}

/// [`diagnose`] over what `scope` sees (its factor, if any, is ignored): an effect that
/// acts on no strength the scope fits, or on none the table measures, is no candidate.
pub fn diagnose_scoped(
    spec: &ModelSpec,
    data: &[Observation],
    scope: &Scope,
    start: Option<&Params>,
) -> Result<Diagnosis, RomError> {
    let scope = Scope {
        factor: None,
        ..*scope
    };
    let model = match start {
        Some(p) => evaluate_scoped(spec, data, &scope, p, spec.baseline())?,
        None => evaluate_scoped(spec, data, &scope, &Params::defaults(spec), *spec)?,
    };
    let mut candidates: heapless::Vec<Candidate, 32> = heapless::Vec::new();
    for effect in 0..spec.catalogue().len() {
        if spec.contains(effect) || !spec.admits(effect) {
            continue;
        }
        let reaches_data = spec.catalogue()[effect]
            .acts_on()
            .iter()
            .any(|q| model.score(*q).points > 0);
        if !reaches_data {
            continue;
        }
        let wider = match spec.with(effect) {
            Ok(w) => w,
            Err(RomError::TooManyParams { .. }) => continue,
            Err(e) => return Err(e),
        };
        let explore = spec.baseline().with(effect)?;
        let start = extend(spec, &model.fit.params, &wider);
        let evaluated = match evaluate_scoped(&wider, data, &scope, &start, explore) {
            Ok(e) => e,
            // Not enough data for this many parameters: not a candidate here.
            Err(RomError::TooFewData { .. }) => continue,
            Err(e) => return Err(e),
        };
        let delta_ic = evaluated.aicc - model.aicc;
        let significant =
            super::criteria::significant(delta_ic, evaluated.cv_rmse_mpa, model.cv_rmse_mpa);
        // Capacity: the catalogue has at most 32 effects (ModelSpec is a u32 set).
        let _ = candidates.push(Candidate {
            effect,
            evaluated,
            delta_ic,
            significant,
        });
    }
    candidates.sort_unstable_by(|a, b| {
        a.delta_ic
            .total_cmp(&b.delta_ic)
            .then(a.evaluated.cv_rmse_mpa.total_cmp(&b.evaluated.cv_rmse_mpa))
            .then(a.effect.cmp(&b.effect))
    });
    Ok(Diagnosis { model, candidates })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_points_for_the_margin_grow_as_the_gain_shrinks() {
        // A 20 % lower RSS with one more parameter: n ln(0.8) + 2 + ... < -10 near n = 55.
        let n = points_for_margin(20, 1.0, 2, 0.8, 3, 1000).unwrap();
        assert!((50..=60).contains(&n), "{n}");
        // Already passing: the count itself.
        assert_eq!(points_for_margin(60, 1.0, 2, 0.5, 3, 1000), Some(60));
        // Half the gain: more than twice the points.
        assert!(points_for_margin(20, 1.0, 2, 0.9, 3, 1000).unwrap() > 2 * n);
        // No gain, or not within reach.
        assert_eq!(points_for_margin(20, 1.0, 2, 1.0, 3, 1000), None);
        assert_eq!(points_for_margin(20, 1.0, 2, 0.999, 3, 100), None);
    }
}
