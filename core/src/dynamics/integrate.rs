//! Explicit central-difference update of one disc with local non-viscous damping.
//!
//! With the time unit equal to one step (velocities are displacements per step):
//!
//! ```text
//! F_d = F - alpha |F| sign(v)              (local damping, per degree of freedom; PFC)
//! v  <- v + F_d dt^2/m                     x <- x + v
//! w  <- w + M_d dt^2/I                     theta <- theta + w
//! ```
//!
//! `alpha` is the local damping coefficient (0.7). `v` on the right is the half-step
//! velocity of the previous update, as in PFC, measured relative to the block the particle
//! belongs to: the upper block translates with the frame at the shear velocity and climbs
//! at the frame's steady (smoothed) dilation rate, and damping the absolute velocity there
//! would act as a drag of `alpha |F|` against the shearing and the dilation (local damping
//! is meant for motion about equilibrium, not rigid translation). Measured: a planar joint
//! with mu_j = 0.3 then shears at tau/sigma = 0.300, instead of 0.33 with absolute damping. Products are formed in `i128` and rounded to
//! nearest; every narrowing is checked.

use crate::particle::Particle;
use crate::units::{
    mul_shift_round, Overflow, Quantity, ANGLE_SHIFT, FORCE_SHIFT, FRACTION_SHIFT,
    INV_INERTIA_SHIFT, INV_MASS_SHIFT, LENGTH_SHIFT, MOMENT_SHIFT,
};

/// Shift from (force units x `dt^2/m` units) to velocity units.
pub const FORCE_TO_VELOCITY_SHIFT: u32 = INV_MASS_SHIFT + FORCE_SHIFT - LENGTH_SHIFT;
/// Shift from (moment units x `dt^2/I` units) to angular velocity units.
pub const MOMENT_TO_SPIN_SHIFT: u32 = INV_INERTIA_SHIFT + MOMENT_SHIFT - ANGLE_SHIFT;

/// Local damping of one generalised force against the motion `v`.
#[inline(always)]
pub fn damp(f: i64, v: i64, alpha: i64) -> Result<i64, Overflow> {
    if v == 0 || alpha == 0 {
        return Ok(f);
    }
    // cut = |f| alpha <= |f| for alpha in [0, 1], so it fits; f -+ cut is at most 2|f| in
    // magnitude, which fits for the gathered forces (< 2^62, see CONTACT_LIMIT).
    let alpha = alpha.clamp(0, crate::units::FRACTION_ONE);
    let abs = f.checked_abs().ok_or(Overflow(Quantity::Force))?;
    let cut = ((abs as i128 * alpha as i128) >> FRACTION_SHIFT) as i64;
    let damped = if v > 0 {
        f.checked_sub(cut)
    } else {
        f.checked_add(cut)
    };
    damped.ok_or(Overflow(Quantity::Force))
}

/// Advances a free particle under force `f` and moment `m`. Returns the squared distance
/// from its anchor (for the neighbour-search trigger).
#[inline(always)]
pub fn advance(
    p: &mut Particle,
    f: [i64; 2],
    m: i64,
    alpha: i64,
    reference: [i64; 2],
) -> Result<u128, Overflow> {
    for d in 0..2 {
        let fd = damp(f[d], p.vel[d].wrapping_sub(reference[d]), alpha)?;
        let dv = mul_shift_round(fd, p.inv_mass, FORCE_TO_VELOCITY_SHIFT, Quantity::Velocity)?;
        p.vel[d] = p.vel[d]
            .checked_add(dv)
            .ok_or(Overflow(Quantity::Velocity))?;
        p.pos[d] = p.pos[d]
            .checked_add(p.vel[d])
            .ok_or(Overflow(Quantity::Length))?;
    }
    let md = damp(m, p.spin, alpha)?;
    let dw = mul_shift_round(
        md,
        p.inv_inertia,
        MOMENT_TO_SPIN_SHIFT,
        Quantity::AngularVelocity,
    )?;
    p.spin = p
        .spin
        .checked_add(dw)
        .ok_or(Overflow(Quantity::AngularVelocity))?;
    p.angle = p.angle.wrapping_add(p.spin);
    let dx = (p.pos[0] - p.anchor[0]) as i128;
    let dy = (p.pos[1] - p.anchor[1]) as i128;
    Ok((dx * dx + dy * dy) as u128)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::convert::{force, length, length_m};

    #[test]
    fn constant_force_gives_uniform_acceleration() {
        // dt^2/m = 1e-12 m/N; F = 1 N for 100 steps: x = F dt^2/m n(n+1)/2.
        let mut p = Particle::at([0, 0], length(1e-3).unwrap());
        p.inv_mass = crate::units::convert::scaled(1e-12, INV_MASS_SHIFT).unwrap();
        p.inv_inertia = 1;
        let f = force(1.0).unwrap();
        for _ in 0..100 {
            advance(&mut p, [f, 0], 0, 0, [0, 0]).unwrap();
        }
        let x = length_m(p.pos[0]);
        let expected = 1e-12 * 100.0 * 101.0 / 2.0;
        assert!((x - expected).abs() / expected < 1e-4, "{x} vs {expected}");
        assert_eq!(p.pos[1], 0);
    }

    #[test]
    fn damping_opposes_motion() {
        assert_eq!(damp(1000, 5, crate::units::FRACTION_ONE / 2).unwrap(), 500);
        assert_eq!(
            damp(1000, -5, crate::units::FRACTION_ONE / 2).unwrap(),
            1500
        );
        assert_eq!(
            damp(-1000, 5, crate::units::FRACTION_ONE / 2).unwrap(),
            -1500
        );
        assert_eq!(damp(1000, 0, crate::units::FRACTION_ONE / 2).unwrap(), 1000);
    }

    #[test]
    fn damping_is_relative_to_the_reference_velocity() {
        // A particle moving with its block under zero mean force is not dragged.
        let mut p = Particle::at([0, 0], 1);
        p.inv_mass = 1 << 40;
        p.vel = [1000, 0];
        let before = p.vel;
        advance(
            &mut p,
            [1 << 20, 0],
            0,
            crate::units::FRACTION_ONE / 2,
            [1000, 0],
        )
        .unwrap();
        let with_ref = p.vel[0] - before[0];
        let mut q = Particle::at([0, 0], 1);
        q.inv_mass = 1 << 40;
        q.vel = [1000, 0];
        advance(
            &mut q,
            [1 << 20, 0],
            0,
            crate::units::FRACTION_ONE / 2,
            [0, 0],
        )
        .unwrap();
        let without = q.vel[0] - before[0];
        assert!(with_ref > without, "{with_ref} vs {without}");
    }

    #[test]
    fn overflow_is_reported_not_wrapped() {
        let mut p = Particle::at([i64::MAX - 10, 0], 1);
        p.vel = [100, 0];
        p.inv_mass = 1;
        assert_eq!(
            advance(&mut p, [0, 0], 0, 0, [0, 0]),
            Err(Overflow(Quantity::Length))
        );
    }
}
