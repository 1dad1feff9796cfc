//! Wear of the joint walls by the smooth joint's sliding (DEM micro-effect `joint_wear`;
//! off in the paper's model).
//!
//! Archard's law (Archard 1953): sliding a distance `s` under a normal force `F_n` wears a
//! volume `V = k F_n s / H`, `k` the dimensionless wear coefficient, `H` the hardness of
//! the softer wall. A smooth-joint contact at its Coulomb limit dissipates `dW = mu_j F_n
//! ds` (its frictional work, [`super::smooth_joint`]), so each step's wear is `dV = k dW /
//! (mu_j H)`: the law in Plesha's form, loss proportional to the plastic tangential work
//! (Plesha 1987). Both walls are of the same rock, so each of the contact's two discs loses
//! half of it.
//!
//! How the wear acts in the bonded-particle model: a disc that has lost the fraction
//! `D = V_worn / (pi R^2 t)` of its material carries its bonds with that much less
//! section, so every parallel bond of the disc keeps `1 - D` of its tensile and shear
//! strength, `D` the larger of its two discs' (a bond is as weak as its weaker end):
//!
//! ```text
//! dD_i = (k / (mu_j H pi R_i^2 t)) dW / 2          sigma_c, tau_c  ->  (1 - max(D_a, D_b)) sigma_c, tau_c
//! ```
//!
//! The damage belongs to the disc, not to the contact: it survives the contact's
//! separation and grows with every contact the disc slides on, cycle after cycle. It is
//! a pure loss: nothing heals. `D` is kept in 2^-48 units ([`DAMAGE_ONE`]), capped at 1.
//!
//! Parameters (`effects.joint_wear`): `k` (default 1e-3) and `H` (default the sandstone's
//! UCS, 60.34 MPa, paper section 2). Literature ranges, not fitted to the paper: `k` of
//! 1e-4 (adhesive) to 1e-2 (abrasive) for rock, steady-state 1e-3 to 1e-2 (Wang & Scholz
//! 1994); pre-peak cycles of tens of micrometres sit in wear's initial stage (Boneh et al.
//! 2014), for which no separate value is known. Archard's `H` is an indentation hardness,
//! several times a rock's UCS: the UCS overstates the wear, an upper bound.
//!
//! Integers: with `C = mu_j H pi t / k` (J/m^2), `dW` in energy units (2^-40 J) and `R`
//! in length units (2^-56 m), `dD = 2^48 (dW / 2) / (C R^2)` in damage units is
//! `(dW / 2) K / R^2` with `K = 2^120 / C`, formed once from the parameters
//! ([`JointWear::new`]). Products in `u128`, saturating; sums of damage are integer
//! additions, the same in any order (the wear pass runs in contact order anyway).

/// `D = 1` in damage units.
pub const DAMAGE_SHIFT: u32 = 48;
/// Full damage: the disc's bonds have no strength left.
pub const DAMAGE_ONE: u64 = 1 << DAMAGE_SHIFT;
/// `2^(DAMAGE_SHIFT + 2 LENGTH_SHIFT - ENERGY_SHIFT)`: see the module docs.
const SCALE_LOG2: i32 =
    DAMAGE_SHIFT as i32 + 2 * crate::units::LENGTH_SHIFT as i32 - crate::units::ENERGY_SHIFT as i32;

/// The wear law's integer constant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct JointWear {
    /// `K = 2^120 / C` (module docs); 0 = off.
    pub rate: u128,
}

impl JointWear {
    /// Off: the base model.
    pub const OFF: JointWear = JointWear { rate: 0 };

    /// The law for wear coefficient `k`, hardness `H` (Pa), joint friction `mu_j` and
    /// thickness `t` (m). `None` when a parameter is out of its range (non-positive,
    /// not finite) or the constant leaves `u128`.
    pub fn new(k: f64, hardness_pa: f64, friction: f64, thickness_m: f64) -> Option<JointWear> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(k) && ok(hardness_pa) && ok(friction) && ok(thickness_m)) {
            return None;
        }
        let c = friction * hardness_pa * core::f64::consts::PI * thickness_m / k;
        let rate = libm::ldexp(1.0, SCALE_LOG2) / c;
        (rate.is_finite() && rate >= 1.0 && rate < libm::ldexp(1.0, 127))
            .then_some(JointWear { rate: rate as u128 })
    }

    /// Whether the law acts.
    #[inline(always)]
    pub fn is_on(&self) -> bool {
        self.rate != 0
    }

    /// The damage (2^-48) a disc of radius `radius` (length units) takes from its half
    /// of the frictional work `work` (energy units) of one contact-step.
    #[inline]
    pub fn damage_of(&self, work: u64, radius: i64) -> u64 {
        let r = radius.unsigned_abs() as u128;
        let r2 = r.saturating_mul(r).max(1);
        let d = (work as u128 / 2).saturating_mul(self.rate) / r2;
        d.min(DAMAGE_ONE as u128) as u64
    }
}

/// `capacity` (force units) with the fraction `damage` (2^-48, at most 1) taken away.
#[inline(always)]
pub fn weakened(capacity: i64, damage: u64) -> i64 {
    let d = damage.min(DAMAGE_ONE) as i128;
    // |capacity| < 2^63 and d <= 2^48: the product fits i128; the result is at most capacity.
    capacity - ((capacity as i128 * d) >> DAMAGE_SHIFT) as i64
}

/// A disc's damage after adding `more` (capped at 1).
#[inline(always)]
pub fn accumulate(damage: u64, more: u64) -> u64 {
    damage.saturating_add(more).min(DAMAGE_ONE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::convert::{length, length_m};
    use crate::units::ENERGY_SHIFT;

    #[test]
    fn the_worn_fraction_is_archards_volume_over_the_discs() {
        // k = 1e-3, H = 60 MPa, mu_j = 0.25, t = 1 m, R = 2 mm: 1 J of frictional work is
        // F_n s = 4 N m, V = k F_n s / H = 6.67e-11 m^3, half of it on this disc, whose
        // volume is pi R^2 t = 1.257e-5 m^3: D = 2.65e-6.
        let w = JointWear::new(1e-3, 60e6, 0.25, 1.0).unwrap();
        let r = length(2e-3).unwrap();
        let one_joule = 1u64 << ENERGY_SHIFT;
        let d = w.damage_of(one_joule, r) as f64 / DAMAGE_ONE as f64;
        let rr = length_m(r);
        let expected = 0.5 * 1e-3 * (1.0 / 0.25) / 60e6 / (core::f64::consts::PI * rr * rr);
        assert!((d - expected).abs() < 1e-6 * expected, "{d} vs {expected}");
        // Ten times the coefficient, ten times the damage; a disc twice as large, a quarter.
        let w10 = JointWear::new(1e-2, 60e6, 0.25, 1.0).unwrap();
        let d10 = w10.damage_of(one_joule, r) as f64 / DAMAGE_ONE as f64;
        assert!((d10 / d - 10.0).abs() < 1e-6);
        let d2 = w.damage_of(one_joule, 2 * r) as f64 / DAMAGE_ONE as f64;
        assert!((d2 / d - 0.25).abs() < 1e-6);
    }

    #[test]
    fn damage_is_capped_and_weakens_in_proportion() {
        let w = JointWear::new(1.0, 1e6, 0.1, 0.01).unwrap();
        assert_eq!(w.damage_of(u64::MAX, 1), DAMAGE_ONE);
        assert_eq!(accumulate(DAMAGE_ONE - 1, 5), DAMAGE_ONE);
        assert_eq!(weakened(1000, DAMAGE_ONE / 4), 750);
        assert_eq!(weakened(1000, 0), 1000);
        assert_eq!(weakened(1000, DAMAGE_ONE), 0);
        assert_eq!(weakened(i64::MAX, DAMAGE_ONE), 0);
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(JointWear::new(0.0, 60e6, 0.25, 1.0).is_none());
        assert!(JointWear::new(1e-3, f64::NAN, 0.25, 1.0).is_none());
        assert!(JointWear::new(1e-3, 60e6, -0.25, 1.0).is_none());
        assert!(!JointWear::OFF.is_on());
    }
}
