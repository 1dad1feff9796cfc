//! What a test measures, in SI units (output side: floats allowed).
//!
//! - shear stress `tau = -R_x / (W t)`: the horizontal force the upper frame needs against
//!   the specimen's reaction `R_x`, over the nominal area (docs/design.md);
//! - normal stress `sigma = R_y / (W t)`;
//! - shear displacement and dilation: the upper frame's displacement since shearing began.
//! - peak strength: the largest shear stress of the curve; residual strength: the mean
//!   shear stress over the last 20 % of the shear displacement (the rule of docs/design.md).

use crate::units::convert::{force_n, length_m};

/// Fraction of the displacement range, at its end, averaged for the residual strength.
pub const RESIDUAL_WINDOW: f64 = 0.2;

/// Stress (Pa) from a force (force units) over the nominal area.
pub fn stress_pa(force: i64, width_m: f64, thickness_m: f64) -> f64 {
    force_n(force) / (width_m * thickness_m)
}

/// Length units to mm.
pub fn mm(length: i64) -> f64 {
    length_m(length) * 1e3
}

/// Peak and residual of a curve given as (displacement, stress) pairs in any units.
/// `None` for an empty curve.
pub fn peak_and_residual(curve: &[(f64, f64)]) -> Option<(f64, f64)> {
    let last = curve.last()?;
    let peak = curve.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let start = last.0 - RESIDUAL_WINDOW * (last.0 - curve[0].0);
    let (mut sum, mut n) = (0.0, 0u32);
    for p in curve.iter().filter(|p| p.0 >= start) {
        sum += p.1;
        n += 1;
    }
    Some((peak, sum / n.max(1) as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_and_residual_rule() {
        let curve: [(f64, f64); 11] = core::array::from_fn(|i| {
            let x = i as f64;
            (
                x,
                if i == 3 {
                    5.0
                } else if i >= 8 {
                    2.0
                } else {
                    1.0
                },
            )
        });
        let (peak, residual) = peak_and_residual(&curve).unwrap();
        assert_eq!(peak, 5.0);
        assert_eq!(residual, 2.0, "mean of the points at x >= 8");
        assert!(peak_and_residual(&[]).is_none());
    }
}
