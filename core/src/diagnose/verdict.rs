//! The verdict of a diagnosis, and the thresholds behind it.
//!
//! 1. `missing_effect`: the best candidate lowers AICc by more than
//!    [`SIGNIFICANT_DELTA_IC`] **and** lowers the cross-validated RMSE. A difference of 10
//!    means "essentially no support" for the worse model (Burnham & Anderson 2002,
//!    section 2.6); asking for both criteria keeps a diagnosis from crying wolf on noise.
//! 2. Otherwise `unexplained_structure` when the current model's residuals still follow
//!    a covariate (a column of the table, used by the model or not): the slope's p-value
//!    is below [`TREND_ALPHA`] divided by the number of covariates tested (Bonferroni).
//!    The covariate with the smallest p-value is named.
//! 3. Otherwise `no_missing_effect`.

use super::residuals::Trend;
use super::select::{Diagnosis, Evaluated};

/// AICc drop a candidate needs (Burnham & Anderson 2002: > 10, no support for the other).
pub const SIGNIFICANT_DELTA_IC: f64 = 10.0;

/// Family-wise significance level of the residual trend tests.
pub const TREND_ALPHA: f64 = 0.01;

/// What the diagnosis concludes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VerdictKind {
    MissingEffect,
    NoMissingEffect,
    UnexplainedStructure,
}

impl VerdictKind {
    /// The name used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            VerdictKind::MissingEffect => "missing_effect",
            VerdictKind::NoMissingEffect => "no_missing_effect",
            VerdictKind::UnexplainedStructure => "unexplained_structure",
        }
    }
}

/// The verdict: its kind, the effect (catalogue index) or the covariate (index into the
/// trends given to [`verdict`]) it names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Verdict {
    pub kind: VerdictKind,
    pub effect: Option<usize>,
    pub covariate: Option<usize>,
}

/// True when a candidate is supported by both criteria.
pub fn supports(model: &Evaluated, candidate: &Evaluated, delta_ic: f64) -> bool {
    significant(delta_ic, candidate.cv_rmse_mpa, model.cv_rmse_mpa)
}

/// Rule 1 on plain numbers: AICc lower by more than [`SIGNIFICANT_DELTA_IC`] and a lower
/// cross-validated error.
pub fn significant(delta_ic: f64, candidate_cv_rmse: f64, model_cv_rmse: f64) -> bool {
    delta_ic < -SIGNIFICANT_DELTA_IC && candidate_cv_rmse < model_cv_rmse
}

/// Rule 2: the covariate whose trend is significant after the Bonferroni correction, the
/// smallest p-value first (index into `trends`).
pub fn strongest_trend(trends: &[Trend]) -> Option<usize> {
    let alpha = TREND_ALPHA / trends.len().max(1) as f64;
    trends
        .iter()
        .enumerate()
        .filter(|(_, t)| t.p_value < alpha)
        .min_by(|a, b| a.1.p_value.total_cmp(&b.1.p_value).then(a.0.cmp(&b.0)))
        .map(|(i, _)| i)
}

/// The verdict from a diagnosis and the trends of the current model's residuals against
/// each covariate.
pub fn verdict(d: &Diagnosis, trends: &[Trend]) -> Verdict {
    if let Some(best) = d.candidates.first().filter(|c| c.significant) {
        return Verdict {
            kind: VerdictKind::MissingEffect,
            effect: Some(best.effect),
            covariate: None,
        };
    }
    match strongest_trend(trends) {
        Some(i) => Verdict {
            kind: VerdictKind::UnexplainedStructure,
            effect: None,
            covariate: Some(i),
        },
        None => Verdict {
            kind: VerdictKind::NoMissingEffect,
            effect: None,
            covariate: None,
        },
    }
}
