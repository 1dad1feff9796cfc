//! Smooth joint (paper section 4.2, eqs. 6-12; Table 4).
//!
//! A contact between particles whose centres lie on opposite sides of the profile slides
//! along the local joint plane, not along the line of centres. The joint unit normal
//! `n_j` (eq. 6) is the normal of the nearest profile segment, pointing from the lower block
//! into the upper one. With `du` the translational displacement increment of the upper
//! particle relative to the lower one, split into `dU_n = -du . n_j` (closing positive) and
//! `dU_s = du . t_j`:
//!
//! ```text
//! U_n  = -(u_upper - u_lower) . n_j;  F_n = k_nj A max(U_n, 0)  (eq. 10, compression +)
//! F_s' = F_s - k_sj A dU_s                                     (eq. 11)
//! F_s  = F_s' if |F_s'| <= mu_j F_n, else mu_j F_n sign(F_s')  (eq. 12)
//! ```
//!
//! Eq. (10) is used in its integrated form: `u` is each particle's displacement since the
//! specimen was assembled, when the two joint surfaces coincided (`U_n = 0`). The sum of
//! the increments `dU_n` over the life of a contact is the same, but a contact made while
//! sliding (a particle meeting a new partner across the joint) starts with the current
//! interpenetration of the two surfaces instead of zero. Starting new contacts at zero
//! would make the upper block sink a little at every change of partners (a spurious
//! compaction and a saw-tooth in the shear stress of a planar joint).
//!
//! with `A = 2 R t` (eq. 7), `R = lambda min(R_A, R_B)`, `k_nj = k_sj = 100 GPa/m`,
//! `mu_j = 0.3`, no tensile strength, cohesion or dilation (Table 4). The joint is active
//! while the discs overlap; when they separate its history is cleared, plane included
//! (with `material.joint_installed_only`, PFC's assignment, the contact becomes a grain
//! contact instead, `contact::kernel`).
//! The plane is chosen at the first step of touch, as the profile segment nearest to the
//! midpoint of the centres ([`plane_normal`]); choosing it when the neighbour search first
//! lists the pair would make the physics depend on when searches happen. The joint carries
//! no moment of its own (it resists no relative rotation). By default its force acts
//! through the particle centres; with `material.joint_contact_moment` it acts at the
//! contact point, as in PFC (a contact's force acts at the contact location; the body's
//! moment sums `(x_c - x) x F_c`), so the joint's shear force turns the discs on the joint
//! surface ([`contact_point_moments`]):
//!
//! ```text
//! x_c = x_a + d R_a / (R_a + R_b),   d = x_b - x_a
//! M_a = (x_c - x_a) x (-F) = -(R_a / (R_a + R_b)) (d x F),   M_b = -(d x F) - M_a
//! ```
//!
//! (`F` on `b`); the two moments and the force couple balance, so angular momentum is kept.
//!
//! DEM micro-effect `joint_dilation` (off in the paper's model, Table 4 "no dilation"): a
//! sliding joint rides up on its own sub-particle roughness at the dilation angle `psi`, as
//! PFC's smooth joint does. While the shear force is at the Coulomb limit, each slip
//! increment `|dU_s|` opens the joint by `|dU_s| tan psi`, accumulated in `D`:
//!
//! ```text
//! F_n = k_nj A max(U_n + D, 0),     D += |dU_s| tan psi   while sliding
//! ```
//!
//! so under a fixed `U_n` the normal force grows by `k_nj A tan psi` per unit of slip, and
//! under constant normal load the upper block climbs at `tan psi`. As in PFC, dilation
//! acts on the normal force only: under constant normal load on a planar joint the shear
//! stress stays at `mu_j sigma` while the block rises (tested); the strength changes where
//! the rise is resisted (interlocked asperities, constant normal stiffness). `D` is part of
//! the joint's history: cleared when the discs separate. `tan psi = 0` is the base model.
//!
//! Frictional work. A step that ends at the Coulomb limit returns the trial force's
//! excess over it as slip, `dU_s^p = (|F_s'| - |F_s|) / (k_sj A)`, and dissipates
//! `dW = |F_s| dU_s^p` (the plastic tangential work of Plesha 1987; `W / mu_j` is Archard's
//! normal force times slip). [`JointState::step`] returns it (energy units, truncated), and
//! the contact pass sums it over the joint: an integer sum, the same in any order.

use super::{compose, coulomb, dot_unit, Kinematics, CONTACT_LIMIT_LOG2};
use crate::geometry::JointProfile;
use crate::units::{
    abs_below, mul_shift, Overflow, Quantity, ENERGY_SHIFT, FORCE_SHIFT, FRACTION_SHIFT,
    LENGTH_FORCE_TO_MOMENT_SHIFT, LENGTH_SHIFT,
};

/// State and constants of one smooth joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct JointState {
    /// Joint unit normal, lower to upper block (unit scale).
    pub normal: [i64; 2],
    /// True when particle `b` is the upper one.
    pub upper_is_b: bool,
    /// Normal displacement `U_n` at the last step (length units, closing positive).
    pub normal_disp: i64,
    /// Shear force along `t_j = (-n_y, n_x)` on the upper particle (force units).
    pub shear_force: i64,
    /// Dilation `D` accumulated while sliding (length units, >= 0; `joint_dilation`).
    pub dilation: i64,
    /// `k_nj A` (N/m).
    pub normal_stiffness: i64,
    /// `k_sj A` (N/m).
    pub shear_stiffness: i64,
    /// Frictional work of the last step (energy units): what the wear pass of that step
    /// reads (`contact::joint_wear`). Not history: rewritten every step, not hashed.
    pub work: u64,
}

const K_SHIFT: u32 = LENGTH_SHIFT - FORCE_SHIFT;

/// The joint normal of a contact whose discs are not touching: no plane yet.
pub const UNASSIGNED: [i64; 2] = [0, 0];

/// The joint plane of two discs meeting (lower to upper normal): the profile's mean
/// normal over `half_width` either side of the point nearest to the midpoint of the
/// centres; with `half_width = 0`, the nearest segment's normal.
pub fn plane_normal(profile: &JointProfile, a: [i64; 2], b: [i64; 2], half_width: i64) -> [i64; 2] {
    // Half-differences: no overflow for any two positions.
    let mid = [a[0] / 2 + b[0] / 2, a[1] / 2 + b[1] / 2];
    profile.mean_normal(mid, half_width)
}

impl JointState {
    /// A joint with no history. `area_m2 = 2 R t`.
    pub fn new(
        normal: [i64; 2],
        upper_is_b: bool,
        kn_pa_m: f64,
        ks_pa_m: f64,
        area_m2: f64,
    ) -> Self {
        JointState {
            normal,
            upper_is_b,
            normal_disp: 0,
            shear_force: 0,
            dilation: 0,
            normal_stiffness: libm::round(kn_pa_m * area_m2) as i64,
            shear_stiffness: libm::round(ks_pa_m * area_m2) as i64,
            work: 0,
        }
    }

    /// Advances the joint one step. Returns the force on particle `b` (force units).
    /// `tan_dilation` is `tan psi` as a 2^16 fraction (0 = no dilation, the paper's model).
    #[inline]
    pub fn update(
        &mut self,
        kin: &Kinematics,
        friction: i64,
        tan_dilation: i64,
    ) -> Result<[i64; 2], Overflow> {
        self.step(kin, friction, tan_dilation).map(|(f, _)| f)
    }

    /// [`Self::update`], also returning the frictional work of the step (energy units,
    /// [`crate::units::ENERGY_SHIFT`]; module docs).
    #[inline]
    pub fn step(
        &mut self,
        kin: &Kinematics,
        friction: i64,
        tan_dilation: i64,
    ) -> Result<([i64; 2], u64), Overflow> {
        self.work = 0;
        if kin.overlap <= 0 {
            self.normal_disp = 0;
            self.shear_force = 0;
            self.dilation = 0;
            return Ok(([0, 0], 0));
        }
        let flip = |v: [i64; 2]| if self.upper_is_b { v } else { [-v[0], -v[1]] };
        let du = flip(kin.rel_velocity);
        let u = flip(kin.rel_displacement);
        let t = [-self.normal[1], self.normal[0]];
        let d_us = dot_unit(du, t);
        self.normal_disp = -dot_unit(u, self.normal);
        let closing = self
            .normal_disp
            .checked_add(self.dilation)
            .ok_or(Overflow(Quantity::Length))?;
        if closing <= 0 {
            self.shear_force = 0;
            return Ok(([0, 0], 0));
        }
        let f_n = mul_shift(self.normal_stiffness, closing, K_SHIFT, Quantity::Force)?;
        let d_fs = mul_shift(self.shear_stiffness, d_us, K_SHIFT, Quantity::Force)?;
        let trial = self
            .shear_force
            .checked_sub(d_fs)
            .ok_or(Overflow(Quantity::Force))?;
        let (f_s, sliding) = coulomb(trial, f_n, friction);
        self.shear_force = f_s;
        let work = if sliding {
            slip_work(trial, f_s, self.shear_stiffness)
        } else {
            0
        };
        self.work = work;
        if sliding && tan_dilation != 0 {
            let rise = mul_shift(
                d_us.checked_abs().ok_or(Overflow(Quantity::Length))?,
                tan_dilation,
                FRACTION_SHIFT,
                Quantity::Length,
            )?;
            self.dilation = self
                .dilation
                .checked_add(rise)
                .ok_or(Overflow(Quantity::Length))?;
        }
        let on_upper = compose(self.normal, f_n, f_s)?;
        let on_b = if self.upper_is_b {
            on_upper
        } else {
            [-on_upper[0], -on_upper[1]]
        };
        Ok((on_b, work))
    }
}

/// Work dissipated by returning the trial shear force `trial` to the limit `f_s` (force
/// units) on a spring of stiffness `k` (N/m): `|f_s| (|trial| - |f_s|) / k`, in energy
/// units (module docs). 0 for a non-positive stiffness (no slip can be defined).
#[inline]
pub fn slip_work(trial: i64, f_s: i64, k: i64) -> u64 {
    if k <= 0 {
        return 0;
    }
    // F (N) = f / 2^24, slip (m) = excess / (2^24 k): W (J) = f excess / (2^48 k), and
    // 2^40 energy units per joule leave a divisor of 2^8 k. |f|, |excess| < 2^64: the
    // product fits u128; k < 2^63, so k << 8 fits too.
    const DIVISOR_SHIFT: u32 = 2 * FORCE_SHIFT - ENERGY_SHIFT;
    let excess = trial.unsigned_abs().saturating_sub(f_s.unsigned_abs()) as u128;
    let w = f_s.unsigned_abs() as u128 * excess / ((k as u128) << DIVISOR_SHIFT);
    w.min(u64::MAX as u128) as u64
}

/// Moments on `a` and `b` (moment units) of the joint force `force` on `b` (`-force` on
/// `a`; force units) acting at the contact point, which divides the centre line `d = x_b -
/// x_a` (length units) in the ratio of the radii (module docs). `M_a + M_b = -(d x F)`
/// exactly, so the moments balance the force couple in the integer state.
#[inline]
pub fn contact_point_moments(
    d: [i64; 2],
    force: [i64; 2],
    radius_a: i64,
    radius_b: i64,
) -> Result<[i64; 2], Overflow> {
    // Radii are positive (assembly); a zero sum would divide by zero.
    if radius_a <= 0 || radius_b <= 0 {
        return Err(Overflow(Quantity::Length));
    }
    let r_sum = radius_a as i128 + radius_b as i128;
    // |d| < 2^63 and |F| < 2^57 (CONTACT_LIMIT): each product < 2^120, the difference fits.
    let cross = d[0] as i128 * force[1] as i128 - d[1] as i128 * force[0] as i128;
    let total = -(cross >> LENGTH_FORCE_TO_MOMENT_SHIFT);
    if !abs_below(total, CONTACT_LIMIT_LOG2) {
        return Err(Overflow(Quantity::Moment));
    }
    // |total| < 2^56 and R_a < 2^63: the product fits i128; the quotient is at most |total|.
    let on_a = total * radius_a as i128 / r_sum;
    Ok([on_a as i64, (total - on_a) as i64])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::convert::{self, force_n, fraction, length, unit};
    use crate::units::UNIT_ONE;

    #[test]
    fn contact_point_moments_balance_the_force_couple() {
        // Any force, any geometry (|d| < 2^48, |F| < 2^46): M_a + M_b + (d x F) = 0 exactly.
        let mut rng = crate::rng::Rng::new(7);
        for _ in 0..10_000 {
            let mut draw = |log2: u32| rng.range_i64(-(1 << log2), 1 << log2);
            let d = [draw(47), draw(47)];
            let f = [draw(45), draw(45)];
            let (ra, rb) = (draw(48).abs() + 1, draw(48).abs() + 1);
            let m = contact_point_moments(d, f, ra, rb).unwrap();
            let cross = d[0] as i128 * f[1] as i128 - d[1] as i128 * f[0] as i128;
            let total = -(cross >> LENGTH_FORCE_TO_MOMENT_SHIFT);
            assert_eq!(m[0] as i128 + m[1] as i128, total);
            // Each disc takes its share of the lever, up to the rounding of the quotient.
            assert!(
                (m[0] as i128).abs() * (ra as i128 + rb as i128)
                    <= total.abs() * ra as i128 + (ra as i128 + rb as i128)
            );
        }
    }

    #[test]
    fn a_tangential_joint_force_turns_each_disc_by_its_radius() {
        use crate::units::convert::{force, length, moment_nm};
        // Two 1 mm discs touching along x; 100 N along +y on b (the tangent of n = +x).
        let r = length(1e-3).unwrap();
        let f = force(100.0).unwrap();
        let m = contact_point_moments([2 * r, 0], [0, f], r, r).unwrap();
        // The linear contact's lever: M = -R f_s on each disc (0.1 N m here).
        for mi in m {
            assert!((moment_nm(mi) + 0.1).abs() < 1e-9, "{}", moment_nm(mi));
        }
        // A force along the centre line turns nothing.
        assert_eq!(
            contact_point_moments([2 * r, 0], [f, 0], r, r).unwrap(),
            [0, 0]
        );
        // Unequal discs: the larger one gets the longer lever.
        let m = contact_point_moments([3 * r, 0], [0, f], 2 * r, r).unwrap();
        assert!((moment_nm(m[0]) + 0.2).abs() < 1e-9 && (moment_nm(m[1]) + 0.1).abs() < 1e-9);
        assert!(contact_point_moments([2 * r, 0], [0, f], 0, r).is_err());
    }

    #[test]
    fn slides_along_the_joint_plane_not_the_line_of_centres() {
        // Joint inclined at 30 deg; line of centres horizontal.
        let a = 30f64.to_radians();
        let n = [unit(-libm::sin(a)).unwrap(), unit(libm::cos(a)).unwrap()];
        let mut j = JointState::new(n, true, 100e9, 100e9, 1e-3);
        let ov = length(1e-6).unwrap();
        let mu = fraction(0.3).unwrap();
        // The upper particle has moved 1 um into the joint along -n_j.
        let push = Kinematics {
            normal: [UNIT_ONE, 0],
            overlap: ov,
            rel_displacement: [
                length(1e-6 * libm::sin(a)).unwrap(),
                length(-1e-6 * libm::cos(a)).unwrap(),
            ],
            ..Default::default()
        };
        let f = j.update(&push, mu, 0).unwrap();
        let fmag = libm::hypot(force_n(f[0]), force_n(f[1]));
        assert!(
            (fmag - 100e9 * 1e-3 * 1e-6).abs() < 1e-3,
            "k_nj A U_n = {fmag}"
        );
        // Force along +n_j: x component negative for this inclination.
        assert!(f[0] < 0 && f[1] > 0);
        // Slide far along t_j: the shear force saturates at mu_j F_n.
        let slide = Kinematics {
            rel_velocity: [
                length(1e-6 * libm::cos(a)).unwrap(),
                length(1e-6 * libm::sin(a)).unwrap(),
            ],
            ..push
        };
        // Sliding along the joint plane does not change U_n.
        for _ in 0..10 {
            j.update(&slide, mu, 0).unwrap();
        }
        assert_eq!(j.dilation, 0, "no dilation in the paper's model");
        let ratio = -force_n(j.shear_force)
            / force_n(
                mul_shift(j.normal_stiffness, j.normal_disp, K_SHIFT, Quantity::Force).unwrap(),
            );
        // Sliding along -t_j here, so the shear force is positive: |F_s| = mu_j F_n.
        assert!((ratio.abs() - 0.3).abs() < 1e-4, "mu_j = {ratio}");
    }

    #[test]
    fn separation_clears_history_and_no_tension() {
        let mut j = JointState::new([0, UNIT_ONE], false, 100e9, 100e9, 1e-3);
        // b is the lower particle; b having moved down relative to the upper a opens the joint.
        let open = Kinematics {
            overlap: 10,
            rel_displacement: [0, -length(1e-7).unwrap()],
            ..Default::default()
        };
        let f = j.update(&open, 0, 0).unwrap();
        assert_eq!(f, [0, 0]);
        assert!(j.normal_disp <= 0);
    }

    /// Slides the upper particle of a flat joint, pressed `u_n` in, 100 steps of `step`
    /// along -x; returns the distance slid and the frictional work.
    fn slide(j: &mut JointState, u_n: i64, step: i64, mu: i64, tan_psi: i64) -> (i64, u64) {
        let (mut x, mut work) = (0, 0u64);
        for _ in 0..100 {
            x += step;
            let kin = Kinematics {
                overlap: 1,
                rel_velocity: [-step, 0],
                rel_displacement: [-x, -u_n],
                ..Default::default()
            };
            work += j.step(&kin, mu, tan_psi).unwrap().1;
        }
        (x, work)
    }

    #[test]
    fn sliding_dissipates_the_friction_force_times_the_slip() {
        // Flat joint, k A = 1e8 N/m, pressed 1 um in (F_n = 100 N, mu 0.3: limit 30 N),
        // then slid 100 x 1 um. The first step's spring takes 0.3 um, so the slip is
        // 99.7 um and the work 30 N x 99.7 um; an elastic step dissipates nothing.
        let mut j = JointState::new([0, UNIT_ONE], true, 100e9, 100e9, 1e-3);
        let mu = fraction(0.3).unwrap();
        let u_n = length(1e-6).unwrap();
        let press = Kinematics {
            overlap: 1,
            rel_displacement: [0, -u_n],
            ..Default::default()
        };
        assert_eq!(j.step(&press, mu, 0).unwrap().1, 0);
        let step = length(1e-6).unwrap();
        let (x, work) = slide(&mut j, u_n, step, mu, 0);
        let limit_n = force_n(j.shear_force).abs();
        let expected = limit_n * 99.7e-6;
        let got = convert::energy_j(work);
        assert!((limit_n - 30.0).abs() < 1e-3, "{limit_n} N");
        assert!(
            (got - expected).abs() < 1e-6 * expected,
            "{got} J vs {expected}"
        );
        // A tiny elastic step back: no slip, no work.
        let back = Kinematics {
            overlap: 1,
            rel_velocity: [length(1e-8).unwrap(), 0],
            rel_displacement: [-x, -u_n],
            ..Default::default()
        };
        assert_eq!(j.step(&back, mu, 0).unwrap().1, 0);
        assert_eq!(slip_work(1 << 30, 1 << 29, 0), 0);
    }

    #[test]
    fn a_sliding_joint_dilates_at_tan_psi() {
        // Flat joint, upper particle b pressed 1 um in, then slid 100 x 1 um along t_j.
        let mut j = JointState::new([0, UNIT_ONE], true, 100e9, 100e9, 1e-3);
        let mu = fraction(0.3).unwrap();
        let tan_psi = fraction(libm::tan(10f64.to_radians())).unwrap();
        let u_n = length(1e-6).unwrap();
        let step = length(1e-6).unwrap();
        let mut x = 0;
        let f0 = {
            let kin = Kinematics {
                overlap: 1,
                rel_displacement: [0, -u_n],
                ..Default::default()
            };
            j.update(&kin, mu, tan_psi).unwrap()[1]
        };
        x += slide(&mut j, u_n, step, mu, tan_psi).0;
        // Sliding from the first micrometre on (k A du = 100 N > mu F_n = 30 N): the joint
        // opened by ~99 um x tan 10 deg, and F_n grew by k A D.
        let d_um = convert::length_m(j.dilation) * 1e6;
        let expected = 99.0 * libm::tan(10f64.to_radians());
        assert!(
            (d_um - expected).abs() < 0.02 * expected,
            "{d_um} um vs {expected}"
        );
        let kin = Kinematics {
            overlap: 1,
            rel_displacement: [-x, -u_n],
            ..Default::default()
        };
        let f1 = j.update(&kin, mu, tan_psi).unwrap()[1];
        let growth = force_n(f1) / force_n(f0);
        assert!(
            (growth - (1.0 + d_um)).abs() < 0.01 * growth,
            "F_n x{growth}"
        );
        // Separation clears it.
        j.update(&Kinematics::default(), mu, tan_psi).unwrap();
        assert_eq!(j.dilation, 0);
    }
}
