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
//!
//! Judged per quantity ([`decide`]), for peak and residual strength apart, a candidate
//! *passes* ([`passes`](super::criteria::passes)) when, on that quantity's points, it
//! lowers AICc by more than [`SIGNIFICANT_DELTA_IC`], lowers the cross-validated error
//! and removes at least [`MIN_ERROR_CUT`](super::criteria::MIN_ERROR_CUT) of the RMSE. The rules, in order:
//!
//! 0. **Noise floor** ([`super::noise`]): a misfit consistent with the measurements'
//!    scatter is `no_missing_effect`, whatever small gain a flexible candidate finds.
//! 1. **Column vs effect**: the best passing column term ([`super::column_term`]) is
//!    named (`unexplained_structure`) when no effect passes, or when it beats the best
//!    passing effect by the same margin (AICc lower by more than
//!    [`SIGNIFICANT_DELTA_IC`], and a lower cross-validated error).
//! 2. **Effect**: the best passing effect that acts on this quantity (`missing_effect`).
//!    An effect acting only on the other strength is never credited, whatever it does to
//!    the combined fit.
//! 3. **Trend** (rule 2 above) on this quantity's residuals, then nothing.

use super::criteria::SIGNIFICANT_DELTA_IC;
use super::residuals::Trend;
use super::select::Diagnosis;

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

/// What decided a quantity's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// The misfit is within the scatter of the measurements.
    NoiseFloor,
    /// A column term beat every effect (or no effect passed).
    Column,
    /// An effect passed.
    Effect,
    /// The residuals still follow a column (Bonferroni trend test).
    Trend,
    /// Nothing passed.
    Nothing,
}

impl Rule {
    /// The name used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            Rule::NoiseFloor => "noise_floor",
            Rule::Column => "column_term",
            Rule::Effect => "effect",
            Rule::Trend => "trend",
            Rule::Nothing => "nothing_significant",
        }
    }
}

/// A candidate (effect or column term) as the rules see it: its index in the caller's
/// list, its AICc against the current model and its cross-validated RMSE, both on the
/// quantity judged. Only candidates that pass ([`passes`](super::criteria::passes)) are
/// contenders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contender {
    pub index: usize,
    pub delta_ic: f64,
    pub cv_rmse_mpa: f64,
}

/// The verdict on one quantity and the rule that gave it. `effect` and `column` index the
/// caller's lists of effects and column terms, `covariate` its trends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QuantityVerdict {
    pub kind: VerdictKind,
    pub rule: Rule,
    pub effect: Option<usize>,
    pub column: Option<usize>,
    pub covariate: Option<usize>,
}

/// True when `column` beats `effect` by the verdict's margin.
pub fn column_beats(column: &Contender, effect: &Contender) -> bool {
    column.delta_ic < effect.delta_ic - SIGNIFICANT_DELTA_IC
        && column.cv_rmse_mpa < effect.cv_rmse_mpa
}

/// The rules of this module's docs on one quantity: `at_floor` from the noise-floor
/// test, the best passing effect and column term, the trends of the model's residuals.
pub fn decide(
    at_floor: bool,
    effect: Option<Contender>,
    column: Option<Contender>,
    trends: &[Trend],
) -> QuantityVerdict {
    let v = |kind, rule, effect, column, covariate| QuantityVerdict {
        kind,
        rule,
        effect,
        column,
        covariate,
    };
    if at_floor {
        return v(
            VerdictKind::NoMissingEffect,
            Rule::NoiseFloor,
            None,
            None,
            None,
        );
    }
    match (effect, column) {
        (e, Some(c)) if e.is_none_or(|e| column_beats(&c, &e)) => v(
            VerdictKind::UnexplainedStructure,
            Rule::Column,
            None,
            Some(c.index),
            None,
        ),
        (Some(e), _) => v(
            VerdictKind::MissingEffect,
            Rule::Effect,
            Some(e.index),
            None,
            None,
        ),
        (None, _) => match strongest_trend(trends) {
            Some(i) => v(
                VerdictKind::UnexplainedStructure,
                Rule::Trend,
                None,
                None,
                Some(i),
            ),
            None => v(
                VerdictKind::NoMissingEffect,
                Rule::Nothing,
                None,
                None,
                None,
            ),
        },
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn c(index: usize, delta_ic: f64, cv_rmse_mpa: f64) -> Option<Contender> {
        Some(Contender {
            index,
            delta_ic,
            cv_rmse_mpa,
        })
    }

    #[test]
    fn the_rules_in_order() {
        let flat = [Trend {
            slope: 0.0,
            intercept: 0.0,
            correlation: 0.0,
            t: 0.0,
            p_value: 0.5,
            count: 10,
        }];
        let steep = [Trend {
            p_value: 1e-6,
            ..flat[0]
        }];
        // The floor overrides everything.
        let v = decide(true, c(1, -50.0, 0.1), c(2, -80.0, 0.05), &steep);
        assert_eq!(
            (v.kind, v.rule),
            (VerdictKind::NoMissingEffect, Rule::NoiseFloor)
        );
        // A column must beat the effect by the margin and in cross-validation.
        let v = decide(false, c(1, -30.0, 0.1), c(2, -80.0, 0.05), &flat);
        assert_eq!(
            (v.kind, v.column),
            (VerdictKind::UnexplainedStructure, Some(2))
        );
        let v = decide(false, c(1, -30.0, 0.1), c(2, -35.0, 0.05), &flat);
        assert_eq!((v.kind, v.effect), (VerdictKind::MissingEffect, Some(1)));
        let v = decide(false, c(1, -30.0, 0.1), c(2, -80.0, 0.12), &flat);
        assert_eq!(v.effect, Some(1), "worse cross-validated: the effect stays");
        // A column alone, a trend alone, nothing.
        assert_eq!(
            decide(false, None, c(0, -12.0, 0.1), &flat).rule,
            Rule::Column
        );
        let v = decide(false, None, None, &steep);
        assert_eq!((v.rule, v.covariate), (Rule::Trend, Some(0)));
        assert_eq!(decide(false, None, None, &flat).rule, Rule::Nothing);
    }
}
