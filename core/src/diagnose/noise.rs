//! The noise floor: how much a measured strength scatters, and whether a model's misfit
//! stands above that scatter.
//!
//! Scatter is relative (a coefficient of variation): laboratory strengths scatter in
//! proportion to their size (Table 2 of the paper: 4-7 % at 1-5 MPa). Three sources, the
//! first available wins; none of them comes from a candidate being judged:
//!
//! 1. **given**: the user knows it (`--noise-pct`);
//! 2. **replicates**: the pooled relative standard deviation of rows with the same
//!    condition, `s^2 = sum_g sum_i (y_i / mean_g - 1)^2 / sum_g (n_g - 1)`, when the
//!    replicates give at least [`MIN_REPLICATE_DOF`] degrees of freedom;
//! 3. **reference**: a deliberately over-flexible reference fit (the current model with
//!    every catalogue effect and every column term the table allows at once, the same
//!    whichever candidate is judged), `s^2 = R_ref / (n - p_ref)` over its relative
//!    residuals, with `n - p_ref` degrees of freedom.
//!
//! The tests ([`FloorTest`]), with relative residuals `r_i = (y_i - f_i) / y_i` of the
//! current model (`R_0 = sum r_i^2`, `p_0` parameters):
//!
//! - against a given or replicate scatter `s`: `X = R_0 / s^2` is chi-square with
//!   `n - p_0` degrees of freedom when the model is right;
//! - against the reference: the extra-sum-of-squares (lack-of-fit) F test of nested models
//!   (Bates & Watts 1988, section 2.5; Seber & Wild 1989, section 5.9)
//!
//! ```text
//! F = ((R_0 - R_ref) / (p_ref - p_0)) / (R_ref / (n - p_ref))  ~  F(p_ref - p_0, n - p_ref)
//! ```
//!
//!   whose null distribution is that of this `n`: the scale's own uncertainty on `n`
//!   points is in the denominator's degrees of freedom, which a chi-square test with an
//!   estimated scale ignores.
//!
//! The misfit is at the noise floor when the p-value is at least [`FLOOR_ALPHA`]; then no
//! candidate is named as missing for that quantity (at most as weak evidence).
//! [`FloorTest::p_value_with`] projects the test to more rows of the same kind, which is
//! how many rows would settle a weak verdict.

use super::stats::{chi_square_upper_p, f_upper_p};
use crate::rom::{Observation, Quantity};

/// Significance level of the noise-floor test.
pub const FLOOR_ALPHA: f64 = 0.01;

/// Replicate degrees of freedom needed before replicates set the scatter.
pub const MIN_REPLICATE_DOF: usize = 4;

/// Degrees of freedom the reference fit must leave for its scale (`n - p_ref`).
pub const MIN_REFERENCE_DOF: usize = 4;

/// Where the scatter came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Given,
    Replicates,
    /// The over-flexible reference fit.
    Reference,
    /// Too few rows for a reference fit with spare degrees of freedom: no floor.
    Unavailable,
}

impl Source {
    /// The name used in reports.
    pub fn as_str(&self) -> &'static str {
        match self {
            Source::Given => "given",
            Source::Replicates => "replicates",
            Source::Reference => "reference",
            Source::Unavailable => "unavailable",
        }
    }
}

/// Relative scatter of a measured strength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scatter {
    /// Standard deviation as a fraction of the strength.
    pub relative_sd: f64,
    /// Degrees of freedom behind it (0 for a given value).
    pub dof: usize,
    pub source: Source,
}

/// The measured value of `q` in `o` (the peak always, the residual when measured).
pub fn measured(o: &Observation, q: Quantity) -> Option<f64> {
    match q {
        Quantity::Peak => Some(o.peak_mpa),
        Quantity::Residual => o.residual_mpa,
    }
}

/// Pooled relative standard deviation of `q` within groups of replicates: rows `i`, `j`
/// with `same(i, j)` (an equivalence: same condition and, where the caller says so, the
/// same extra columns). `None` with fewer than [`MIN_REPLICATE_DOF`] degrees of freedom.
pub fn replicate_scatter(
    data: &[Observation],
    q: Quantity,
    same: impl Fn(usize, usize) -> bool,
) -> Option<Scatter> {
    let value = |i: usize| measured(&data[i], q).filter(|v| *v > 0.0);
    let (mut ss, mut dof) = (0.0, 0usize);
    for i in 0..data.len() {
        if value(i).is_none() || (0..i).any(|j| value(j).is_some() && same(j, i)) {
            continue; // not the first row of its group
        }
        let members = || (i..data.len()).filter(|&j| same(i, j)).filter_map(value);
        let (n, sum) = members().fold((0usize, 0.0), |(n, s), v| (n + 1, s + v));
        if n < 2 {
            continue;
        }
        let mean = sum / n as f64;
        ss += members()
            .map(|v| (v / mean - 1.0) * (v / mean - 1.0))
            .sum::<f64>();
        dof += n - 1;
    }
    (dof >= MIN_REPLICATE_DOF).then(|| Scatter {
        relative_sd: libm::sqrt(ss / dof as f64),
        dof,
        source: Source::Replicates,
    })
}

/// Which test a [`FloorTest`] is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FloorKind {
    /// `R_0 / s^2` against chi-square with `dof` degrees of freedom (given or replicate
    /// scatter).
    ChiSquare,
    /// The lack-of-fit F test against the reference fit, with `p_ref - p_0` and `n - p_ref`
    /// degrees of freedom.
    LackOfFit {
        dof_numerator: usize,
        dof_denominator: usize,
    },
}

/// The noise-floor test of one quantity's misfit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorTest {
    pub scatter: Scatter,
    pub kind: FloorKind,
    /// Points tested (`n`).
    pub points: usize,
    /// Root-mean-square relative residual of the model (fraction).
    pub relative_rmse: f64,
    /// The chi-square or F statistic.
    pub statistic: f64,
    /// Degrees of freedom of the model's residuals, `n - p_0`.
    pub dof: usize,
    /// `P(statistic >= observed)` under the null; NaN when the floor is unavailable.
    pub p_value: f64,
    /// The misfit is consistent with the scatter (`p_value >= FLOOR_ALPHA`).
    pub at_floor: bool,
}

/// Sum of squares and count of the finite values of `r`.
fn sum_squares(r: impl Iterator<Item = f64>) -> (f64, usize) {
    r.filter(|v| v.is_finite())
        .fold((0.0, 0), |(ss, n), v| (ss + v * v, n + 1))
}

/// Tests relative residuals `r` of a model with `free_params` parameters against a given
/// or replicate `scatter` (chi-square).
pub fn floor_test(r: impl Iterator<Item = f64>, free_params: usize, scatter: Scatter) -> FloorTest {
    let (ss, n) = sum_squares(r);
    let s = scatter.relative_sd.max(f64::MIN_POSITIVE);
    let chi_square = ss / (s * s);
    let dof = n.saturating_sub(free_params).max(1);
    let p_value = chi_square_upper_p(chi_square, dof as f64);
    FloorTest {
        scatter,
        kind: FloorKind::ChiSquare,
        points: n,
        relative_rmse: libm::sqrt(ss / n.max(1) as f64),
        statistic: chi_square,
        dof,
        p_value,
        at_floor: p_value >= FLOOR_ALPHA,
    }
}

/// The lack-of-fit test of the model's relative residuals `r` (`free_params`
/// parameters) against those of the reference fit, `reference` (`reference_params`
/// parameters, the same points). Unavailable (never at the floor) when the reference has
/// no more parameters than the model or leaves fewer than [`MIN_REFERENCE_DOF`].
pub fn reference_test(
    r: impl Iterator<Item = f64>,
    free_params: usize,
    reference: impl Iterator<Item = f64>,
    reference_params: usize,
) -> FloorTest {
    let (ss0, n) = sum_squares(r);
    let (ss_ref, _) = sum_squares(reference);
    let dof = n.saturating_sub(free_params).max(1);
    let extra = reference_params.saturating_sub(free_params);
    let dof_ref = n.saturating_sub(reference_params);
    let relative_rmse = libm::sqrt(ss0 / n.max(1) as f64);
    if extra == 0 || dof_ref < MIN_REFERENCE_DOF {
        return FloorTest {
            scatter: Scatter {
                relative_sd: f64::NAN,
                dof: dof_ref,
                source: Source::Unavailable,
            },
            kind: FloorKind::ChiSquare,
            points: n,
            relative_rmse,
            statistic: f64::NAN,
            dof,
            p_value: f64::NAN,
            at_floor: false,
        };
    }
    let mean_ref = ss_ref.max(f64::MIN_POSITIVE) / dof_ref as f64;
    // A reference fitted in MPa may sit a hair above the model in relative terms.
    let statistic = ((ss0 - ss_ref).max(0.0) / extra as f64) / mean_ref;
    let p_value = f_upper_p(statistic, extra as f64, dof_ref as f64);
    FloorTest {
        scatter: Scatter {
            relative_sd: libm::sqrt(mean_ref),
            dof: dof_ref,
            source: Source::Reference,
        },
        kind: FloorKind::LackOfFit {
            dof_numerator: extra,
            dof_denominator: dof_ref,
        },
        points: n,
        relative_rmse,
        statistic,
        dof,
        p_value,
        at_floor: p_value >= FLOOR_ALPHA,
    }
}

impl FloorTest {
    /// The p-value the same test would give on `points` rows of the same kind: the same
    /// mean squares per point, the degrees of freedom of `points`.
    pub fn p_value_with(&self, points: usize) -> f64 {
        let params = self.points.saturating_sub(self.dof);
        match self.kind {
            _ if self.p_value.is_nan() => f64::NAN,
            FloorKind::ChiSquare => {
                let per_point = self.statistic / self.points.max(1) as f64;
                let dof = points.saturating_sub(params).max(1);
                chi_square_upper_p(per_point * points as f64, dof as f64)
            }
            FloorKind::LackOfFit {
                dof_numerator,
                dof_denominator,
            } => {
                let reference_params = self.points.saturating_sub(dof_denominator);
                let dof_ref = points.saturating_sub(reference_params).max(1);
                let f = self.statistic * dof_ref as f64 / dof_denominator.max(1) as f64;
                f_upper_p(f, dof_numerator as f64, dof_ref as f64)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rom::Condition;

    fn at(angle_deg: f64, peak_mpa: f64) -> Observation {
        Observation {
            condition: Condition {
                angle_deg,
                normal_stress_mpa: 1.0,
                amplitude: 0.0,
                cycles: 0.0,
            },
            peak_mpa,
            residual_mpa: None,
        }
    }

    #[test]
    fn replicates_give_the_pooled_relative_sd() {
        // Three groups of 2, 3 and 3 replicates, each with relative deviations of +-0.1.
        let data = [
            at(15.0, 0.9),
            at(30.0, 2.0),
            at(15.0, 1.1),
            at(30.0, 2.2),
            at(30.0, 1.8),
            at(45.0, 4.0),
            at(45.0, 4.4),
            at(45.0, 3.6),
        ];
        let same = |i: usize, j: usize| data[i].condition == data[j].condition;
        let s = replicate_scatter(&data, Quantity::Peak, same).unwrap();
        // ss = 0.01 * 2 + 0.01 * 2 + 0.01 * 2 over 1 + 2 + 2 dof.
        assert_eq!(s.dof, 5);
        assert!(
            (s.relative_sd - libm::sqrt(0.06 / 5.0)).abs() < 1e-12,
            "{s:?}"
        );
        // No residual strengths measured: nothing to say.
        assert!(replicate_scatter(&data, Quantity::Residual, same).is_none());
        // Too few replicates.
        assert!(replicate_scatter(&data[..4], Quantity::Peak, same).is_none());
    }

    #[test]
    fn the_chi_square_test_flags_a_misfit_and_projects_to_more_rows() {
        let given = Scatter {
            relative_sd: 0.03,
            dof: 0,
            source: Source::Given,
        };
        let clean: [f64; 40] = core::array::from_fn(|i| if i % 2 == 0 { 0.03 } else { -0.03 });
        let t = floor_test(clean.iter().copied(), 2, given);
        assert!(t.at_floor && (t.statistic - 40.0).abs() < 1e-9, "{t:?}");
        // Twice the scatter: chi-square 160 on 38 dof.
        let t = floor_test(clean.iter().map(|v| 2.0 * v), 2, given);
        assert!(!t.at_floor && t.p_value < 1e-10, "{t:?}");
        // 1.2 times the scatter on 40 points is within it; on 400 it is not.
        let t = floor_test(clean.iter().map(|v| 1.2 * v), 2, given);
        assert!(t.at_floor, "{t:?}");
        assert!((t.p_value_with(40) - t.p_value).abs() < 1e-12);
        assert!(t.p_value_with(400) < FLOOR_ALPHA);
        let mut r = clean;
        r[7] = f64::NAN;
        assert_eq!(floor_test(r.iter().copied(), 0, given).dof, 39);
    }

    #[test]
    fn the_reference_test_is_the_nested_f_test() {
        // 30 points, model misfit 0.078 rms, reference 0.05 rms with 14 parameters.
        let model = [0.078; 30];
        let reference: [f64; 30] = core::array::from_fn(|i| if i < 16 { 0.05 } else { 0.0 });
        let t = reference_test(model.iter().copied(), 2, reference.iter().copied(), 14);
        // F = ((30 * 0.078^2 - 16 * 0.05^2) / 12) / (16 * 0.05^2 / 16).
        let f = ((30.0 * 0.078 * 0.078 - 16.0 * 0.0025) / 12.0) / 0.0025;
        assert!((t.statistic - f).abs() < 1e-9, "{t:?}");
        assert!((t.scatter.relative_sd - 0.05).abs() < 1e-12);
        assert_eq!(
            t.kind,
            FloorKind::LackOfFit {
                dof_numerator: 12,
                dof_denominator: 16
            }
        );
        // F(12, 16) upper 1 % point is 3.55 (tables): 4.7 stands above the floor.
        assert!(!t.at_floor && t.p_value < 0.01 && t.p_value > 1e-4, "{t:?}");
        // The same misfit as the reference: at the floor.
        let t = reference_test(reference.iter().copied(), 2, reference.iter().copied(), 14);
        assert!(t.at_floor && t.statistic == 0.0);
        // No spare degrees of freedom: unavailable, never at the floor.
        let t = reference_test(model.iter().copied(), 2, reference.iter().copied(), 28);
        assert_eq!(t.scatter.source, Source::Unavailable);
        assert!(!t.at_floor && t.p_value.is_nan());
    }
}
