//! The noise floor: how much a measured strength scatters, and whether a model's misfit
//! stands above that scatter.
//!
//! Scatter is relative (a coefficient of variation): laboratory strengths scatter in
//! proportion to their size (Table 2 of the paper: 4-7 % at 1-5 MPa). Three sources, the
//! first available wins:
//!
//! 1. **given**: the user knows it (`--noise-pct`);
//! 2. **replicates**: the pooled relative standard deviation of rows with the same
//!    condition, `s^2 = sum_g sum_i (y_i / mean_g - 1)^2 / sum_g (n_g - 1)`, when the
//!    replicates give at least [`MIN_REPLICATE_DOF`] degrees of freedom;
//! 3. **residuals**: a robust scale (`1.4826 x` the median absolute deviation, Hampel 1974)
//!    of the relative residuals of the best explanation the diagnosis found, corrected
//!    for its fitted parameters by `sqrt(n / (n - p))`: the scatter the data show around
//!    their best fit, not swayed by a few outlying tests.
//!
//! The test ([`floor_test`]): with relative residuals `r_i = (y_i - f_i) / y_i` of the
//! current model, `X = sum (r_i / s)^2` is chi-square with `n - p` degrees of freedom
//! when the model is right and the scatter is `s`. The misfit is at the noise floor when
//! `P(chi2 >= X) >= FLOOR_ALPHA`; then no candidate is named for that quantity, whatever
//! small gain a flexible one finds.

use super::stats::chi_square_upper_p;
use crate::rom::{Observation, Quantity};

/// Significance level of the noise-floor test.
pub const FLOOR_ALPHA: f64 = 0.01;

/// Replicate degrees of freedom needed before replicates set the scatter.
pub const MIN_REPLICATE_DOF: usize = 4;

/// Normal-consistency constant of the median absolute deviation (`1 / Phi^-1(3/4)`).
pub const MAD_TO_SD: f64 = 1.4826;

/// Where the scatter came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Given,
    Replicates,
    Residuals,
}

impl Source {
    /// The name used in reports.
    pub fn as_str(&self) -> &'static str {
        match self {
            Source::Given => "given",
            Source::Replicates => "replicates",
            Source::Residuals => "residuals",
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

/// Robust relative scatter of residuals `r` (reordered in place) of a fit with
/// `free_params` parameters: `1.4826 MAD sqrt(n / (n - p))`. `None` for fewer than three
/// residuals.
pub fn robust_scatter(r: &mut [f64], free_params: usize) -> Option<Scatter> {
    let n = r.len();
    if n < 3 {
        return None;
    }
    let centre = median(r);
    for v in r.iter_mut() {
        *v = (*v - centre).abs();
    }
    let mad = median(r);
    let dof = n.saturating_sub(free_params).max(1);
    Some(Scatter {
        relative_sd: MAD_TO_SD * mad * libm::sqrt(n as f64 / dof as f64),
        dof,
        source: Source::Residuals,
    })
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_unstable_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The noise-floor test of one quantity's misfit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorTest {
    pub scatter: Scatter,
    /// Root-mean-square relative residual of the model (fraction).
    pub relative_rmse: f64,
    /// `sum (r_i / s)^2`.
    pub chi_square: f64,
    pub dof: usize,
    /// `P(chi2 >= chi_square)`.
    pub p_value: f64,
    /// The misfit is consistent with the scatter (`p_value >= FLOOR_ALPHA`).
    pub at_floor: bool,
}

/// Tests relative residuals `r` of a model with `free_params` parameters against `scatter`.
pub fn floor_test(r: impl Iterator<Item = f64>, free_params: usize, scatter: Scatter) -> FloorTest {
    let (mut n, mut ss) = (0usize, 0.0);
    for v in r.filter(|v| v.is_finite()) {
        n += 1;
        ss += v * v;
    }
    let s = scatter.relative_sd.max(f64::MIN_POSITIVE);
    let chi_square = ss / (s * s);
    let dof = n.saturating_sub(free_params).max(1);
    let p_value = chi_square_upper_p(chi_square, dof as f64);
    FloorTest {
        scatter,
        relative_rmse: libm::sqrt(ss / n.max(1) as f64),
        chi_square,
        dof,
        p_value,
        at_floor: p_value >= FLOOR_ALPHA,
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
    fn the_robust_scale_ignores_an_outlier_and_the_test_flags_a_misfit() {
        // -0.10..0.10 by 0.01 (MAD 0.05), the largest replaced by a wild value: the MAD
        // stays at 0.05.
        let mut r: [f64; 21] = core::array::from_fn(|i| 0.01 * (i as f64 - 10.0));
        r[20] = 0.9;
        let s = robust_scatter(&mut r.clone(), 0).unwrap();
        assert!((s.relative_sd - MAD_TO_SD * 0.05).abs() < 1e-12, "{s:?}");
        let p = robust_scatter(&mut r.clone(), 5).unwrap();
        assert!((p.relative_sd / s.relative_sd - libm::sqrt(21.0 / 16.0)).abs() < 1e-12);
        let given = Scatter {
            relative_sd: 0.03,
            dof: 0,
            source: Source::Given,
        };
        let clean: [f64; 40] = core::array::from_fn(|i| if i % 2 == 0 { 0.03 } else { -0.03 });
        let t = floor_test(clean.iter().copied(), 2, given);
        assert!(t.at_floor && (t.chi_square - 40.0).abs() < 1e-9, "{t:?}");
        // Twice the scatter: chi-square 160 on 38 dof.
        let t = floor_test(clean.iter().map(|v| 2.0 * v), 2, given);
        assert!(!t.at_floor && t.p_value < 1e-10, "{t:?}");
        r[7] = f64::NAN;
        assert_eq!(floor_test(r.iter().copied(), 0, given).dof, 20);
    }
}
