//! DEM micro-effect `strength_scatter`: how bond strengths scatter about their means.
//!
//! Table 3 gives the parallel-bond strengths as `22.5 +- 5` MPa (tensile) and `36.5 +- 5`
//! MPa (shear) without naming a distribution. Each bond draws its two strengths once, at
//! assembly, in contact order, from the specimen's seeded generator:
//!
//! - `normal` (default): `N(mean, sd)` truncated at `+-2 sd` and at 10 % of the mean
//!   (redrawn outside; Box-Muller), so no bond is absurdly weak;
//! - `uniform`: uniform on `mean +- sqrt(3) sd` (the same standard deviation), clamped at
//!   10 % of the mean;
//! - `none`: every bond at the mean (the scatter switched off).
//!
//! Set-up code: floating point through `libm`, identical on every target.

use crate::rng::Rng;

/// Distribution of bond strengths.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    #[default]
    Normal,
    Uniform,
    None,
}

/// Truncation of the normal distribution, in standard deviations.
pub const NORMAL_TRUNCATION_SD: f64 = 2.0;
/// No bond is weaker than this fraction of the mean.
pub const MIN_FRACTION_OF_MEAN: f64 = 0.1;

/// One strength drawn from `distribution` about `mean` with standard deviation `sd`.
pub fn draw(rng: &mut Rng, distribution: Distribution, mean: f64, sd: f64) -> f64 {
    if sd <= 0.0 || distribution == Distribution::None {
        return mean;
    }
    match distribution {
        Distribution::Normal => loop {
            let u1 = rng.unit_f64().max(1e-300);
            let u2 = rng.unit_f64();
            let z = libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2);
            let x = mean + sd * z;
            if z.abs() <= NORMAL_TRUNCATION_SD && x >= MIN_FRACTION_OF_MEAN * mean {
                return x;
            }
        },
        Distribution::Uniform => {
            let half = libm::sqrt(3.0) * sd;
            (mean - half + 2.0 * half * rng.unit_f64()).max(MIN_FRACTION_OF_MEAN * mean)
        }
        Distribution::None => mean,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(d: Distribution) -> (f64, f64, f64, f64) {
        let mut rng = Rng::new(7);
        let n = 20_000;
        let (mut s, mut s2, mut lo, mut hi) = (0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        for _ in 0..n {
            let x = draw(&mut rng, d, 22.5, 5.0);
            s += x;
            s2 += x * x;
            lo = lo.min(x);
            hi = hi.max(x);
        }
        let mean = s / n as f64;
        (mean, libm::sqrt(s2 / n as f64 - mean * mean), lo, hi)
    }

    #[test]
    fn distributions_have_their_mean_spread_and_bounds() {
        let (m, sd, lo, hi) = stats(Distribution::Normal);
        assert!((m - 22.5).abs() < 0.1, "normal mean {m}");
        // Truncation at 2 sd leaves 0.88 sd.
        assert!((sd - 0.88 * 5.0).abs() < 0.15, "normal sd {sd}");
        assert!(lo >= 12.5 && hi <= 32.5, "within +-2 sd: {lo}..{hi}");
        let (m, sd, lo, hi) = stats(Distribution::Uniform);
        assert!((m - 22.5).abs() < 0.1, "uniform mean {m}");
        assert!((sd - 5.0).abs() < 0.1, "uniform sd {sd}");
        let half = libm::sqrt(3.0) * 5.0;
        assert!(lo >= 22.5 - half && hi <= 22.5 + half);
        assert_eq!(stats(Distribution::None), (22.5, 0.0, 22.5, 22.5));
    }
}
