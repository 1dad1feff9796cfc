//! A column term: a multiplicative factor on one strength that follows a column the model
//! does not read, fitted with the same machinery as a candidate effect
//! ([`crate::rom::fit::RowFactor`]), so a column competes with the catalogue on the same
//! footing (same fit, same AICc, same cross-validation).
//!
//! Forms, with `u = (x - centre) / half_range` in `[-1, 1]` over the column's range:
//!
//! ```text
//! levels:      f = 1 at the reference level (code 0), f_l at level l     (a factor per level)
//! linear:      f = 1 + b u                                               (x itself)
//! log-linear:  f = 1 + b u,  u from ln x                                 (x > 0 spanning decades)
//! ```
//!
//! An empty cell (NaN) takes the factor 1. Bounds: a level factor in [0.2, 5], a slope `b`
//! in [-0.9, 0.9] (the factor stays positive).

use crate::rom::fit::RowFactor;
use crate::rom::Quantity;

/// Most levels a level column may have (its factors are parameters of the fit).
pub const MAX_LEVELS: usize = 6;

/// Bounds of a level's factor.
pub const LEVEL_FACTOR_BOUNDS: (f64, f64) = (0.2, 5.0);

/// Bounds of a linear slope (the factor over half the column's range).
pub const SLOPE_BOUNDS: (f64, f64) = (-0.9, 0.9);

/// How the factor follows the column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColumnForm {
    /// Cells hold level codes `0..count` (0: the reference level).
    Levels { count: usize },
    /// Linear in the cell's value.
    Linear { centre: f64, half_range: f64 },
    /// Linear in the natural logarithm of the (positive) value.
    LogLinear { centre: f64, half_range: f64 },
}

impl ColumnForm {
    /// The name used in reports (`levels`, `linear`, `log-linear`).
    pub fn as_str(&self) -> &'static str {
        match self {
            ColumnForm::Levels { .. } => "levels",
            ColumnForm::Linear { .. } => "linear",
            ColumnForm::LogLinear { .. } => "log-linear",
        }
    }

    /// The linear form over `values`' finite range (`None`: fewer than two distinct values).
    pub fn linear(values: &[f64]) -> Option<ColumnForm> {
        let (lo, hi) = range(values.iter().copied())?;
        Some(ColumnForm::Linear {
            centre: 0.5 * (lo + hi),
            half_range: 0.5 * (hi - lo),
        })
    }

    /// The log-linear form (`None` unless every finite value is positive and they differ).
    pub fn log_linear(values: &[f64]) -> Option<ColumnForm> {
        if values.iter().any(|v| v.is_finite() && *v <= 0.0) {
            return None;
        }
        let (lo, hi) = range(
            values
                .iter()
                .filter(|v| v.is_finite())
                .map(|v| libm::log(*v)),
        )?;
        Some(ColumnForm::LogLinear {
            centre: 0.5 * (lo + hi),
            half_range: 0.5 * (hi - lo),
        })
    }
}

fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    (hi > lo).then_some((lo, hi))
}

/// A factor on `quantity` following `values` (one cell per data row).
#[derive(Clone, Copy, Debug)]
pub struct ColumnTerm<'a> {
    pub values: &'a [f64],
    pub form: ColumnForm,
    pub quantity: Quantity,
}

impl ColumnTerm<'_> {
    /// The factor for a cell value `x` with parameters `p`.
    pub fn factor_at(&self, p: &[f64], x: f64) -> f64 {
        if !x.is_finite() {
            return 1.0;
        }
        let slope = |u: f64| 1.0 + p.first().copied().unwrap_or(0.0) * u;
        match self.form {
            ColumnForm::Levels { count } => {
                let code = x as usize;
                if code == 0 || code >= count {
                    1.0
                } else {
                    p.get(code - 1).copied().unwrap_or(1.0)
                }
            }
            ColumnForm::Linear { centre, half_range } => slope((x - centre) / half_range),
            ColumnForm::LogLinear { centre, half_range } => {
                slope((libm::log(x) - centre) / half_range)
            }
        }
    }
}

impl RowFactor for ColumnTerm<'_> {
    fn quantity(&self) -> Quantity {
        self.quantity
    }
    fn param_count(&self) -> usize {
        match self.form {
            ColumnForm::Levels { count } => count.saturating_sub(1),
            _ => 1,
        }
    }
    fn bounds(&self, _k: usize) -> (f64, f64) {
        match self.form {
            ColumnForm::Levels { .. } => LEVEL_FACTOR_BOUNDS,
            _ => SLOPE_BOUNDS,
        }
    }
    fn default(&self, _k: usize) -> f64 {
        match self.form {
            ColumnForm::Levels { .. } => 1.0,
            _ => 0.0,
        }
    }
    fn factor(&self, p: &[f64], row: usize) -> f64 {
        self.factor_at(p, self.values.get(row).copied().unwrap_or(f64::NAN))
    }
}

/// Several column terms on one strength at once, their factors multiplied, their
/// parameters laid out one term after another: the column part of the noise floor's
/// over-flexible reference fit ([`super::noise`]). Every term acts on `quantity`.
#[derive(Clone, Copy, Debug)]
pub struct ColumnTerms<'a> {
    pub terms: &'a [ColumnTerm<'a>],
    pub quantity: Quantity,
}

impl ColumnTerms<'_> {
    /// The term holding parameter `k`, and `k`'s place within it.
    fn locate(&self, mut k: usize) -> Option<(&ColumnTerm<'_>, usize)> {
        for t in self.terms {
            let n = t.param_count();
            if k < n {
                return Some((t, k));
            }
            k -= n;
        }
        None
    }
}

impl RowFactor for ColumnTerms<'_> {
    fn quantity(&self) -> Quantity {
        self.quantity
    }
    fn param_count(&self) -> usize {
        self.terms.iter().map(|t| t.param_count()).sum()
    }
    fn bounds(&self, k: usize) -> (f64, f64) {
        self.locate(k).map_or((0.0, 0.0), |(t, j)| t.bounds(j))
    }
    fn default(&self, k: usize) -> f64 {
        self.locate(k).map_or(0.0, |(t, j)| t.default(j))
    }
    fn factor(&self, p: &[f64], row: usize) -> f64 {
        let mut at = 0;
        let mut f = 1.0;
        for t in self.terms {
            let n = t.param_count();
            f *= t.factor(p.get(at..at + n).unwrap_or(&[]), row);
            at += n;
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::select::evaluate_scoped;
    use crate::rom::fit::Scope;
    use crate::rom::{Condition, ModelSpec, Observation, Params};

    /// Patton's law with phi_b 30 deg; the rows with code 1 weakened by 0.85.
    #[test]
    fn a_level_term_recovers_its_factor_and_a_linear_term_its_slope() {
        let rows: [(f64, f64); 24] =
            core::array::from_fn(|i| (1.0 + (i % 4) as f64, (i % 2) as f64));
        let condition = |s: f64, i: usize| Condition {
            angle_deg: [15.0, 30.0, 45.0][i % 3],
            normal_stress_mpa: s,
            amplitude: 0.0,
            cycles: 0.0,
        };
        let spec = ModelSpec::BASELINE;
        let law =
            |c: &Condition| c.normal_stress_mpa * libm::tan((30.0 + c.angle_deg).to_radians());
        let data: [Observation; 24] = core::array::from_fn(|i| {
            let c = condition(rows[i].0, i);
            Observation {
                condition: c,
                peak_mpa: law(&c) * if rows[i].1 == 1.0 { 0.85 } else { 1.0 },
                residual_mpa: None,
            }
        });
        let with = |term: &ColumnTerm, data: &[Observation]| {
            let scope = Scope {
                factor: Some(term),
                ..Scope::all()
            };
            let start = scope.extend(&spec, &Params::defaults(&spec));
            evaluate_scoped(&spec, data, &scope, &start, spec).unwrap()
        };
        let codes: [f64; 24] = core::array::from_fn(|i| rows[i].1);
        let term = ColumnTerm {
            values: &codes,
            form: ColumnForm::Levels { count: 2 },
            quantity: Quantity::Peak,
        };
        let e = with(&term, &data);
        assert!(e.rmse_mpa < 1e-6, "{}", e.rmse_mpa);
        assert!((e.fit.params.values[2] - 0.85).abs() < 1e-6);
        assert!((e.fit.params.values[0] - 30.0).abs() < 1e-4);
        // Without the term the same data misfit.
        let plain = evaluate_scoped(&spec, &data, &Scope::all(), &Params::defaults(&spec), spec);
        assert!(plain.unwrap().rmse_mpa > 0.05);

        // Linear: weakening 1 - 0.2 (x - 0.5) over x in [0, 1].
        let x: [f64; 24] = core::array::from_fn(|i| (i as f64 * 7.0) % 24.0 / 23.0);
        let data: [Observation; 24] = core::array::from_fn(|i| Observation {
            peak_mpa: law(&data[i].condition) * (1.0 - 0.2 * (x[i] - 0.5)),
            ..data[i]
        });
        let term = ColumnTerm {
            values: &x,
            form: ColumnForm::linear(&x).unwrap(),
            quantity: Quantity::Peak,
        };
        let e = with(&term, &data);
        assert!(e.rmse_mpa < 1e-6, "{}", e.rmse_mpa);
        // Half range 0.5: slope b = -0.2 * 0.5.
        assert!((e.fit.params.values[2] + 0.1).abs() < 1e-6);
        assert_eq!(term.factor_at(&[-0.1], f64::NAN), 1.0);
        assert!(ColumnForm::log_linear(&[0.0, 1.0]).is_none());

        // Both terms at once: the factors multiply, each with its own parameters.
        let level = ColumnTerm {
            values: &codes,
            form: ColumnForm::Levels { count: 2 },
            quantity: Quantity::Peak,
        };
        let both = [level, term];
        let terms = ColumnTerms {
            terms: &both,
            quantity: Quantity::Peak,
        };
        assert_eq!(terms.param_count(), 2);
        assert_eq!((terms.default(0), terms.default(1)), (1.0, 0.0));
        assert_eq!(terms.bounds(1), SLOPE_BOUNDS);
        let row = (0..24).find(|&i| codes[i] == 1.0 && x[i] > 0.9).unwrap();
        let expect = 0.85 * term.factor_at(&[-0.1], x[row]);
        assert!((terms.factor(&[0.85, -0.1], row) - expect).abs() < 1e-15);
        assert!(ColumnForm::linear(&[2.0, 2.0, f64::NAN]).is_none());
    }
}
