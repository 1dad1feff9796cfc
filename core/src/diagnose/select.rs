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

use crate::rom::fit::{fit, fit_rows, FitOptions, FitReport};
use crate::rom::model::{predict, MAX_PARAMS};
use crate::rom::{ModelSpec, Observation, Params, RomError};

/// Folds of the cross-validation (at most).
pub const CV_FOLDS: usize = 10;

/// A model fitted and scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluated {
    pub spec: ModelSpec,
    pub fit: FitReport,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    pub aicc: f64,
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

/// K-fold cross-validated RMSE of `spec`, each fold refitted from `params`.
pub fn cross_validate(
    spec: &ModelSpec,
    data: &[Observation],
    params: &Params,
) -> Result<f64, RomError> {
    let folds = data.len().min(CV_FOLDS);
    let options = FitOptions {
        max_iterations: 100,
        explore: spec.baseline(),
    };
    let (mut sq, mut points) = (0.0, 0usize);
    for fold in 0..folds {
        let train = |i: usize| i % folds != fold;
        let fitted = match fit_rows(spec, data, &train, params, &options) {
            Ok(f) => f.params,
            // Too few rows left to determine the model: it cannot be validated.
            Err(RomError::TooFewData { .. }) => return Ok(f64::INFINITY),
            Err(e) => return Err(e),
        };
        for o in data
            .iter()
            .enumerate()
            .filter(|(i, _)| !train(*i))
            .map(|(_, o)| o)
        {
            let pred = predict(spec, &fitted, &o.condition);
            let e = pred.peak_mpa - o.peak_mpa;
            sq += e * e;
            points += 1;
            if let Some(r) = o.residual_mpa {
                let e = pred.residual_mpa - r;
                sq += e * e;
                points += 1;
            }
        }
    }
    Ok(libm::sqrt(sq / points.max(1) as f64))
}

/// Fits and scores `spec`, from `start` and the listed starts of every effect in `explore`.
pub fn evaluate(
    spec: &ModelSpec,
    data: &[Observation],
    start: &Params,
    explore: ModelSpec,
) -> Result<Evaluated, RomError> {
    let options = FitOptions {
        explore,
        ..FitOptions::default()
    };
    let fitted = fit(spec, data, start, &options)?;
    Ok(Evaluated {
        spec: *spec,
        fit: fitted,
        rmse_mpa: fitted.rmse(),
        cv_rmse_mpa: cross_validate(spec, data, &fitted.params)?,
        aicc: aicc(&fitted),
    })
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
    let model = match start {
        Some(p) => evaluate(spec, data, p, spec.baseline())?,
        None => evaluate(spec, data, &Params::defaults(spec), *spec)?,
    };
    let mut candidates: heapless::Vec<Candidate, 32> = heapless::Vec::new();
    for effect in 0..spec.catalogue().len() {
        if spec.contains(effect) || !spec.admits(effect) {
            continue;
        }
        let wider = match spec.with(effect) {
            Ok(w) => w,
            Err(RomError::TooManyParams { .. }) => continue,
            Err(e) => return Err(e),
        };
        let explore = spec.baseline().with(effect)?;
        let start = extend(spec, &model.fit.params, &wider);
        let evaluated = match evaluate(&wider, data, &start, explore) {
            Ok(e) => e,
            // Not enough data for this many parameters: not a candidate here.
            Err(RomError::TooFewData { .. }) => continue,
            Err(e) => return Err(e),
        };
        let delta_ic = evaluated.aicc - model.aicc;
        let significant = super::verdict::supports(&model, &evaluated, delta_ic);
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
