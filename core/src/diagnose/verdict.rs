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
    /// A candidate points the way, but the table cannot settle it: the misfit is within
    /// the noise floor, or the gain falls short of the margin.
    WeakEvidence,
}

impl VerdictKind {
    /// The name used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            VerdictKind::MissingEffect => "missing_effect",
            VerdictKind::NoMissingEffect => "no_missing_effect",
            VerdictKind::UnexplainedStructure => "unexplained_structure",
            VerdictKind::WeakEvidence => "weak_evidence",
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
    /// Effects together passed, and beat the best single effect with its best companion.
    Combination,
    /// The residuals still follow a column (Bonferroni trend test).
    Trend,
    /// Nothing passed; the best candidate has some support, short of the margin.
    SmallGain,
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
            Rule::Combination => "combination",
            Rule::Trend => "trend",
            Rule::SmallGain => "small_gain",
            Rule::Nothing => "nothing_significant",
        }
    }
}

/// A candidate (effect, combination of effects or column term) as the rules see it: its
/// index in the caller's list, its AICc against the current model and its cross-validated
/// RMSE, both on the quantity judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contender {
    pub index: usize,
    pub delta_ic: f64,
    pub cv_rmse_mpa: f64,
}

impl Contender {
    /// The best of `(index, delta_ic, cv_rmse_mpa)` candidates: the lowest AICc, then the
    /// lowest cross-validated error, then the lowest index (a fixed order, same bits).
    pub fn best(candidates: impl Iterator<Item = (usize, f64, f64)>) -> Option<Contender> {
        candidates
            .min_by(|a, b| {
                a.1.total_cmp(&b.1)
                    .then(a.2.total_cmp(&b.2))
                    .then(a.0.cmp(&b.0))
            })
            .map(|(index, delta_ic, cv_rmse_mpa)| Contender {
                index,
                delta_ic,
                cv_rmse_mpa,
            })
    }
}

/// An explanation made of effects: one ([`Pick::Effect`], index into the caller's
/// effects) or several together ([`Pick::Combination`], index into its combinations).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pick {
    Effect(usize),
    Combination(usize),
}

/// The verdict on one quantity and the rule that gave it. `effect` and `combination`
/// index the caller's lists of effects and combinations, `column` its column terms,
/// `covariate` its trends. A weak-evidence verdict names what it points to the same way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QuantityVerdict {
    pub kind: VerdictKind,
    pub rule: Rule,
    pub effect: Option<usize>,
    pub combination: Option<usize>,
    pub column: Option<usize>,
    pub covariate: Option<usize>,
}

/// What the rules weigh on one quantity. Every contender passes
/// ([`passes`](super::criteria::passes)) but `weak`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Weighed<'a> {
    /// The misfit is consistent with the noise floor ([`super::noise`]).
    pub at_floor: bool,
    /// The best passing single effect.
    pub effect: Option<Contender>,
    /// The best passing combination that holds `effect`: that effect with its best
    /// companion, the path of a user who adds one effect at a time.
    pub greedy: Option<Contender>,
    /// The best passing combination that does not hold `effect`.
    pub combination: Option<Contender>,
    /// The best passing column term.
    pub column: Option<Contender>,
    /// The best explanation that does not pass but has some support
    /// ([`super::criteria::supported`]).
    pub weak: Option<Pick>,
    /// The trends of the model's residuals.
    pub trends: &'a [Trend],
}

/// True when `column` beats `effect` by the verdict's margin.
pub fn column_beats(column: &Contender, effect: &Contender) -> bool {
    beats(column, effect)
}

/// True when `a` beats `b` by the verdict's margin: AICc lower by more than
/// [`SIGNIFICANT_DELTA_IC`], and a lower cross-validated error.
pub fn beats(a: &Contender, b: &Contender) -> bool {
    a.delta_ic < b.delta_ic - SIGNIFICANT_DELTA_IC && a.cv_rmse_mpa < b.cv_rmse_mpa
}

/// The rules of this module's docs on one quantity.
pub fn decide(w: &Weighed) -> QuantityVerdict {
    let v = |kind, rule| QuantityVerdict {
        kind,
        rule,
        effect: None,
        combination: None,
        column: None,
        covariate: None,
    };
    // The explanation made of effects: a combination only when it beats the greedy path.
    let explanation = match (w.effect, w.combination) {
        (e, Some(c)) if e.is_none_or(|e| beats(&c, &w.greedy.unwrap_or(e))) => {
            Some((Pick::Combination(c.index), c))
        }
        (Some(e), _) => Some((Pick::Effect(e.index), e)),
        _ => None,
    };
    let mut out = match (explanation, w.column) {
        (e, Some(c)) if e.is_none_or(|(_, e)| column_beats(&c, &e)) => QuantityVerdict {
            column: Some(c.index),
            ..v(VerdictKind::UnexplainedStructure, Rule::Column)
        },
        (Some((Pick::Effect(i), _)), _) => QuantityVerdict {
            effect: Some(i),
            ..v(VerdictKind::MissingEffect, Rule::Effect)
        },
        (Some((Pick::Combination(i), _)), _) => QuantityVerdict {
            combination: Some(i),
            ..v(VerdictKind::MissingEffect, Rule::Combination)
        },
        (None, _) => match strongest_trend(w.trends) {
            Some(i) => QuantityVerdict {
                covariate: Some(i),
                ..v(VerdictKind::UnexplainedStructure, Rule::Trend)
            },
            None => v(VerdictKind::NoMissingEffect, Rule::Nothing),
        },
    };
    if w.at_floor {
        // What passed is only pointed to; a trend at the floor is no finding.
        return match out.rule {
            Rule::Effect | Rule::Combination | Rule::Column => QuantityVerdict {
                kind: VerdictKind::WeakEvidence,
                rule: Rule::NoiseFloor,
                ..out
            },
            _ => v(VerdictKind::NoMissingEffect, Rule::NoiseFloor),
        };
    }
    if out.rule == Rule::Nothing {
        match w.weak {
            Some(Pick::Effect(i)) => {
                out = QuantityVerdict {
                    effect: Some(i),
                    ..v(VerdictKind::WeakEvidence, Rule::SmallGain)
                }
            }
            Some(Pick::Combination(i)) => {
                out = QuantityVerdict {
                    combination: Some(i),
                    ..v(VerdictKind::WeakEvidence, Rule::SmallGain)
                }
            }
            None => {}
        }
    }
    out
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
        fn w<'a>(
            effect: Option<Contender>,
            column: Option<Contender>,
            trends: &'a [Trend],
        ) -> Weighed<'a> {
            Weighed {
                effect,
                column,
                trends,
                ..Weighed::default()
            }
        }
        let (steep, flat) = (&steep[..], &flat[..]);
        // The floor turns what passed into weak evidence, and anything else into nothing.
        let v = decide(&Weighed {
            at_floor: true,
            ..w(c(1, -50.0, 0.1), c(2, -80.0, 0.05), steep)
        });
        assert_eq!(
            (v.kind, v.rule, v.column),
            (VerdictKind::WeakEvidence, Rule::NoiseFloor, Some(2))
        );
        let v = decide(&Weighed {
            at_floor: true,
            ..w(None, None, steep)
        });
        assert_eq!(
            (v.kind, v.rule),
            (VerdictKind::NoMissingEffect, Rule::NoiseFloor)
        );
        // A column must beat the effect by the margin and in cross-validation.
        let v = decide(&w(c(1, -30.0, 0.1), c(2, -80.0, 0.05), flat));
        assert_eq!(
            (v.kind, v.column),
            (VerdictKind::UnexplainedStructure, Some(2))
        );
        let v = decide(&w(c(1, -30.0, 0.1), c(2, -35.0, 0.05), flat));
        assert_eq!((v.kind, v.effect), (VerdictKind::MissingEffect, Some(1)));
        let v = decide(&w(c(1, -30.0, 0.1), c(2, -80.0, 0.12), flat));
        assert_eq!(v.effect, Some(1), "worse cross-validated: the effect stays");
        // A column alone, a trend alone, nothing, a small gain.
        assert_eq!(decide(&w(None, c(0, -12.0, 0.1), flat)).rule, Rule::Column);
        let v = decide(&w(None, None, steep));
        assert_eq!((v.rule, v.covariate), (Rule::Trend, Some(0)));
        assert_eq!(decide(&w(None, None, flat)).rule, Rule::Nothing);
        let v = decide(&Weighed {
            weak: Some(Pick::Combination(3)),
            ..w(None, None, flat)
        });
        assert_eq!(
            (v.kind, v.rule, v.combination),
            (VerdictKind::WeakEvidence, Rule::SmallGain, Some(3))
        );
    }

    #[test]
    fn a_combination_must_beat_the_greedy_path() {
        let w = |effect, greedy, combination| Weighed {
            effect,
            greedy,
            combination,
            ..Weighed::default()
        };
        // The pair beats the best single effect with its best companion: the pair.
        let v = decide(&w(c(0, -70.0, 0.4), c(1, -90.0, 0.3), c(2, -150.0, 0.1)));
        assert_eq!((v.rule, v.combination), (Rule::Combination, Some(2)));
        // Within the margin of the greedy path: the single effect, then its companion.
        let v = decide(&w(c(0, -70.0, 0.4), c(1, -145.0, 0.12), c(2, -150.0, 0.1)));
        assert_eq!((v.rule, v.effect), (Rule::Effect, Some(0)));
        // Beaten in AICc but not in cross-validation: the single effect.
        let v = decide(&w(c(0, -70.0, 0.4), c(1, -90.0, 0.05), c(2, -150.0, 0.1)));
        assert_eq!(v.effect, Some(0));
        // No single effect passes (one needs the other): the pair.
        let v = decide(&w(None, None, c(4, -40.0, 0.2)));
        assert_eq!(
            (v.kind, v.combination),
            (VerdictKind::MissingEffect, Some(4))
        );
    }
}
