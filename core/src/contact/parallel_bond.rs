//! Parallel bond (Potyondy & Cundall 2004; paper section 4.1, eqs. 3-5).
//!
//! A bond is an elastic beam of radius `R = lambda min(R_A, R_B)` (eq. 5, `lambda = 1.1`),
//! cross-section `A = 2 R t` and second moment `I = 2 R^3 t / 3` (2D, `t = 1 m`), acting in
//! parallel with the linear contact. Normal and shear stiffness per unit area
//! `k_n = E / (R_A + R_B)` (eq. 3, `E = 13.5 GPa`) and `k_s = k_n / 2.0` (eq. 4). Forces
//! and moment grow from zero at installation, incrementally:
//!
//! ```text
//! F_n += k_n A du_n        F_s -= k_s A du_s        M -= k_n I dtheta
//! ```
//!
//! Beam theory gives the peak stresses on the bond periphery (tension positive):
//! `sigma_max = -F_n/A + |M| R / I` and `tau_max = |F_s| / A`. The bond breaks in tension
//! when `sigma_max >= sigma_c` and in shear when `tau_max >= tau_c` (tension checked first);
//! it is then removed and the contact continues as a linear contact with friction (the
//! residual shear strength of section 4.1). Strengths per bond come from the assembly
//! (Table 3: `22.5 +- 5` and `36.5 +- 5` MPa, normal scatter; see
//! [`crate::specimen::assembly`]).
//!
//! PFC 5's parallel bond scales the moment term by a moment-contribution factor `beta`
//! (`sigma_max = -F_n/A + beta |M| R / I`, Itasca's `pb_mcf`); `beta = 1` (default,
//! `material.bond_moment_factor`) is the PFC2D bond the paper used.
//!
//! Both criteria are evaluated in force units: `sigma_max A = -F_n + |M| (3/R)` is
//! compared with `sigma_c A`, so no division happens in the loop.

use super::bond_fatigue::{BondFatigue, CycleCounter};
use super::joint_wear::weakened;
use super::{BreakKind, Kinematics};
use crate::units::{
    Checked, Narrowing, Overflow, Quantity, ANGLE_SHIFT, FORCE_SHIFT, LENGTH_SHIFT, MOMENT_SHIFT,
    ROT_STIFFNESS_SHIFT,
};

/// State and constants of one intact bond (all integers).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BondState {
    /// Normal force, compression positive (force units).
    pub normal_force: i64,
    /// Shear force along the contact tangent (force units).
    pub shear_force: i64,
    /// Bending moment (moment units).
    pub moment: i64,
    /// `k_n A` (N/m).
    pub normal_stiffness: i64,
    /// `k_s A` (N/m).
    pub shear_stiffness: i64,
    /// `k_n I` (rotational stiffness units, 2^-16 N m/rad).
    pub rotational_stiffness: i64,
    /// `sigma_c A` (force units).
    pub tensile_capacity: i64,
    /// `tau_c A` (force units).
    pub shear_capacity: i64,
    /// `3/R` converting |M| to an equivalent normal force: `F = |M| q >> 32`.
    pub moment_to_force: i64,
    /// Load cycles of the micro-effect `bond_fatigue` (at rest in the base DEM).
    pub fatigue: CycleCounter,
}

/// Shift of `moment_to_force`.
pub const MOMENT_TO_FORCE_SHIFT: u32 = 32;
const K_SHIFT: u32 = LENGTH_SHIFT - FORCE_SHIFT;
const KR_SHIFT: u32 = ROT_STIFFNESS_SHIFT + ANGLE_SHIFT - MOMENT_SHIFT;

/// Physical description of a bond, for [`BondState::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondSpec {
    pub radius_a_m: f64,
    pub radius_b_m: f64,
    pub modulus_pa: f64,
    pub stiffness_ratio: f64,
    pub radius_multiplier: f64,
    /// Moment-contribution factor `beta` of the tensile criterion (1 = beam theory).
    pub moment_factor: f64,
    pub thickness_m: f64,
    /// Tensile strength of this bond (Pa); `f64::INFINITY` for unbreakable.
    pub tensile_strength_pa: f64,
    /// Shear strength of this bond (Pa); `f64::INFINITY` for unbreakable.
    pub shear_strength_pa: f64,
}

impl BondState {
    /// Installs a bond (set-up code: floats allowed, converted once).
    pub fn new(s: &BondSpec) -> Option<BondState> {
        let r = s.radius_multiplier * s.radius_a_m.min(s.radius_b_m);
        let area = 2.0 * r * s.thickness_m;
        let inertia = 2.0 * r * r * r * s.thickness_m / 3.0;
        let kn = s.modulus_pa / (s.radius_a_m + s.radius_b_m);
        let ks = kn / s.stiffness_ratio;
        let cap = |stress: f64| -> Option<i64> {
            if stress.is_infinite() {
                Some(i64::MAX)
            } else {
                crate::units::convert::force(stress * area)
            }
        };
        let q = s.moment_factor * 3.0 / r
            * libm::ldexp(
                1.0,
                (MOMENT_TO_FORCE_SHIFT + FORCE_SHIFT) as i32 - MOMENT_SHIFT as i32,
            );
        Some(BondState {
            normal_force: 0,
            shear_force: 0,
            moment: 0,
            normal_stiffness: libm::round(kn * area) as i64,
            shear_stiffness: libm::round(ks * area) as i64,
            rotational_stiffness: crate::units::convert::scaled(kn * inertia, ROT_STIFFNESS_SHIFT)?,
            tensile_capacity: cap(s.tensile_strength_pa)?,
            shear_capacity: cap(s.shear_strength_pa)?,
            moment_to_force: crate::units::convert::scaled(q, 0)?,
            fatigue: CycleCounter::default(),
        })
    }

    /// Peak tensile stress times area, `-F_n + |M| 3/R` (force units).
    #[inline(always)]
    pub fn tensile_load(&self) -> i64 {
        // Both terms are bounded by the capacities checked each step; saturate anyway.
        crate::units::saturate_i64(self.bending_term() - self.normal_force as i128)
    }

    /// The bending moment's share of [`Self::tensile_load`], `beta |M| 3/R` (force units).
    #[inline(always)]
    pub fn bending_load(&self) -> i64 {
        crate::units::saturate_i64(self.bending_term())
    }

    #[inline(always)]
    fn bending_term(&self) -> i128 {
        let m = self.moment.unsigned_abs() as i128;
        (m * self.moment_to_force as i128) >> MOMENT_TO_FORCE_SHIFT
    }

    /// Shear load `|F_s|` (force units; `|F_s| < 2^63` as it is an `i64` magnitude that
    /// passed the checked update).
    #[inline(always)]
    pub fn shear_load(&self) -> i64 {
        self.shear_force.unsigned_abs().min(i64::MAX as u64) as i64
    }

    /// Advances the bond by one step. Returns `Some(kind)` when it breaks (its forces are
    /// then void: the caller turns the contact linear, after reading the loads it broke
    /// under), `None` while intact.
    #[inline]
    pub fn update(&mut self, kin: &Kinematics) -> Result<Option<BreakKind>, Overflow> {
        self.update_with::<Checked>(kin, &BondFatigue::OFF, 0)
    }

    /// [`Self::update`] with the products narrowed by `N` (see [`crate::units::Narrowing`]).
    /// With `fatigue` on, a completed load cycle costs strength ([`super::bond_fatigue`])
    /// before the break test; `wear_damage` (2^-48, [`super::joint_wear`]) takes its
    /// fraction off both strengths in the test (0: the base model).
    #[inline(always)]
    pub fn update_with<N: Narrowing>(
        &mut self,
        kin: &Kinematics,
        fatigue: &BondFatigue,
        wear_damage: u64,
    ) -> Result<Option<BreakKind>, Overflow> {
        let d_fn = N::mul_shift(
            self.normal_stiffness,
            kin.d_normal,
            K_SHIFT,
            Quantity::Force,
        )?;
        let d_fs = N::mul_shift(self.shear_stiffness, kin.d_shear, K_SHIFT, Quantity::Force)?;
        let d_m = N::mul_shift(
            self.rotational_stiffness,
            kin.d_rotation,
            KR_SHIFT,
            Quantity::Moment,
        )?;
        self.normal_force = self
            .normal_force
            .checked_add(d_fn)
            .ok_or(Overflow(Quantity::Force))?;
        self.shear_force = self
            .shear_force
            .checked_sub(d_fs)
            .ok_or(Overflow(Quantity::Force))?;
        self.moment = self
            .moment
            .checked_sub(d_m)
            .ok_or(Overflow(Quantity::Moment))?;
        if fatigue.is_on() {
            let load = [self.tensile_load(), self.shear_load()];
            [self.tensile_capacity, self.shear_capacity] = fatigue.step(
                &mut self.fatigue,
                [self.tensile_capacity, self.shear_capacity],
                load,
            );
        }
        let (tensile, shear) = if wear_damage == 0 {
            (self.tensile_capacity, self.shear_capacity)
        } else {
            (
                weakened(self.tensile_capacity, wear_damage),
                weakened(self.shear_capacity, wear_damage),
            )
        };
        if self.tensile_load() >= tensile {
            return Ok(Some(BreakKind::Tensile));
        }
        if self.shear_force.unsigned_abs() >= shear as u64 {
            return Ok(Some(BreakKind::Shear));
        }
        Ok(None)
    }
}

#[cfg(test)]
impl BondSpec {
    /// Table 3's bond (`E = 13.5 GPa`, `k_n/k_s = 2`, `lambda = 1.1`, `sigma_c = 22.5`,
    /// `tau_c = 36.5` MPa, no scatter) between two discs of radius `radius_m`, for tests.
    pub(crate) fn table3(radius_m: f64) -> Self {
        BondSpec {
            radius_a_m: radius_m,
            radius_b_m: radius_m,
            modulus_pa: 13.5e9,
            stiffness_ratio: 2.0,
            radius_multiplier: 1.1,
            moment_factor: 1.0,
            thickness_m: 1.0,
            tensile_strength_pa: 22.5e6,
            shear_strength_pa: 36.5e6,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::convert::{force_n, length, moment_nm};
    use crate::units::UNIT_ONE;

    const R: f64 = 0.5e-3;

    fn spec() -> BondSpec {
        BondSpec::table3(R)
    }

    fn area() -> f64 {
        2.0 * 1.1 * R
    }

    /// Loads a bond by `steps` equal increments; returns the step and kind of the break.
    fn load(kin: Kinematics, steps: usize) -> (BondState, Option<(usize, BreakKind)>) {
        let mut b = BondState::new(&spec()).unwrap();
        for k in 0..steps {
            if let Some(kind) = b.update(&kin).unwrap() {
                return (b, Some((k, kind)));
            }
        }
        (b, None)
    }

    #[test]
    fn a_worn_bond_breaks_at_the_worn_fraction_of_its_strengths() {
        // Pulled apart in equal increments: intact it breaks at sigma_c A; with a quarter
        // of its discs worn away (D = 0.25), at three quarters of that load, in tension.
        let kin = Kinematics {
            normal: [UNIT_ONE, 0],
            d_normal: -length(1e-9).unwrap(),
            ..Default::default()
        };
        let breaks_at = |damage: u64| {
            let mut b = BondState::new(&spec()).unwrap();
            for _ in 0..1_000_000 {
                let before = -b.normal_force;
                if let Some(kind) = b
                    .update_with::<Checked>(&kin, &BondFatigue::OFF, damage)
                    .unwrap()
                {
                    return (force_n(before), kind);
                }
            }
            panic!("the bond never broke");
        };
        let (intact, kind) = breaks_at(0);
        assert_eq!(kind, BreakKind::Tensile);
        assert!(
            (intact - 22.5e6 * area()).abs() < 1e-3 * intact,
            "{intact} N"
        );
        let (worn, kind) = breaks_at(super::super::joint_wear::DAMAGE_ONE / 4);
        assert_eq!(kind, BreakKind::Tensile);
        assert!((worn / intact - 0.75).abs() < 1e-3, "{worn} N of {intact}");
    }

    #[test]
    fn pure_tension_breaks_at_sigma_c() {
        // Pull apart by 1e-9 m per step; k_n A = E/(2R) * 2 * 1.1 R = 1.1 E.
        let du = length(1e-9).unwrap();
        let kin = Kinematics {
            normal: [UNIT_ONE, 0],
            d_normal: -du,
            ..Default::default()
        };
        let (b, broke) = load(kin, 100_000);
        let (_, kind) = broke.expect("must break");
        assert_eq!(kind, BreakKind::Tensile);
        let stress = -force_n(b.normal_force) / area();
        assert!(
            (stress - 22.5e6).abs() / 22.5e6 < 1e-3,
            "broke at {stress} Pa"
        );
        assert_eq!(b.shear_force, 0);
    }

    #[test]
    fn pure_compression_does_not_break() {
        let du = length(1e-9).unwrap();
        let kin = Kinematics {
            normal: [UNIT_ONE, 0],
            d_normal: du,
            ..Default::default()
        };
        let (_, broke) = load(kin, 20_000);
        assert!(broke.is_none());
    }

    #[test]
    fn pure_shear_breaks_at_tau_c() {
        let du = length(1e-9).unwrap();
        let kin = Kinematics {
            normal: [UNIT_ONE, 0],
            d_shear: du,
            ..Default::default()
        };
        let (b, broke) = load(kin, 100_000);
        assert_eq!(broke.map(|x| x.1), Some(BreakKind::Shear));
        let stress = force_n(b.shear_force).abs() / area();
        assert!(
            (stress - 36.5e6).abs() / 36.5e6 < 1e-3,
            "broke at {stress} Pa"
        );
        // Shear stiffness is half the normal one (k_n/k_s = 2): force per displacement.
        let d = force_n(b.shear_force).abs() / (length_m_steps(&b) * 1e-9);
        assert!(
            (d - 0.5 * 1.1 * 13.5e9).abs() / (0.5 * 1.1 * 13.5e9) < 1e-3,
            "k_s A = {d}"
        );
    }

    fn length_m_steps(b: &BondState) -> f64 {
        // Steps taken = |F_s| / (k_s A * 1e-9 m), recovered from the integer state.
        (force_n(b.shear_force).abs() / (b.shear_stiffness as f64 * 1e-9)).round()
    }

    #[test]
    fn bending_moment_follows_beam_theory() {
        // Pure relative rotation: M = -k_n I theta; tension at the periphery M R / I.
        let dtheta = crate::units::convert::scaled(1e-7, crate::units::ANGLE_SHIFT).unwrap();
        let kin = Kinematics {
            normal: [UNIT_ONE, 0],
            d_rotation: dtheta,
            ..Default::default()
        };
        let (b, broke) = load(kin, 1_000_000);
        let (k, kind) = broke.expect("bending breaks the bond");
        assert_eq!(
            kind,
            BreakKind::Tensile,
            "bending fails in tension on the periphery"
        );
        let rb = 1.1 * R;
        let inertia = 2.0 * rb * rb * rb / 3.0;
        let m = moment_nm(b.moment).abs();
        let stress = m * rb / inertia;
        assert!(
            (stress - 22.5e6).abs() / 22.5e6 < 1e-3,
            "bending stress at break {stress}"
        );
        // The moment is k_n I theta with theta = (k+1) * 1e-7 rad.
        let kn = 13.5e9 / (2.0 * R);
        let expected = kn * inertia * (k as f64 + 1.0) * 1e-7;
        assert!(
            (m - expected).abs() / expected < 1e-4,
            "M = {m}, beam theory {expected}"
        );
    }

    #[test]
    fn compression_delays_bending_failure() {
        // A compressive normal force subtracts from the bending tension (sigma = -F/A + MR/I).
        let dtheta = crate::units::convert::scaled(1e-7, crate::units::ANGLE_SHIFT).unwrap();
        let mut pre = BondState::new(&spec()).unwrap();
        pre.normal_force = crate::units::convert::force(10e6 * area()).unwrap();
        let kin = Kinematics {
            normal: [UNIT_ONE, 0],
            d_rotation: dtheta,
            ..Default::default()
        };
        let mut steps_pre = 0;
        while pre.update(&kin).unwrap().is_none() {
            steps_pre += 1;
        }
        let (_, broke) = load(kin, 1_000_000);
        let steps_free = broke.unwrap().0;
        let ratio = (steps_pre + 1) as f64 / (steps_free + 1) as f64;
        assert!((ratio - (22.5 + 10.0) / 22.5).abs() < 1e-3, "ratio {ratio}");
    }

    #[test]
    fn moment_factor_scales_the_bending_tension() {
        // beta = 0.5: the bending moment at a tensile break is twice beam theory's.
        let dtheta = crate::units::convert::scaled(1e-7, crate::units::ANGLE_SHIFT).unwrap();
        let kin = Kinematics {
            normal: [UNIT_ONE, 0],
            d_rotation: dtheta,
            ..Default::default()
        };
        let (full, broke) = load(kin, 1_000_000);
        let steps_full = broke.expect("bending breaks the bond").0;
        let mut b = BondState::new(&BondSpec {
            moment_factor: 0.5,
            ..spec()
        })
        .unwrap();
        let kind = loop {
            if let Some(kind) = b.update(&kin).unwrap() {
                break kind;
            }
        };
        assert_eq!(kind, BreakKind::Tensile);
        let ratio = moment_nm(b.moment) / moment_nm(full.moment);
        assert!((ratio - 2.0).abs() < 1e-3, "moment ratio {ratio}");
        // beta = 0: bending alone does not break the bond (four times the rotation).
        let (mut b, mut broke) = (
            BondState::new(&BondSpec {
                moment_factor: 0.0,
                ..spec()
            })
            .unwrap(),
            None,
        );
        for _ in 0..4 * steps_full {
            broke = broke.or(b.update(&kin).unwrap());
        }
        assert_eq!(broke, None);
    }
}
