//! Fixed-point quantities of the stepping loop.
//!
//! Every quantity the time-stepping loop touches is a plain `i64` (or `u64`) holding an
//! integer count of a fixed binary unit. The unit of *time* is one timestep `dt`: velocities
//! are stored as displacement per step, angular velocities as rotation per step. The
//! physical timestep only enters through the per-particle coefficients `dt^2/m` and
//! `dt^2/I` (computed once at assembly), so the loop needs no multiplication by `dt`.
//!
//! | quantity | type | unit of the integer | resolution | range (i64) |
//! |---|---|---|---|---|
//! | length, position, displacement, overlap | `i64` | 2^-56 m | 1.4e-17 m | +-128 m |
//! | velocity | `i64` | 2^-56 m per step | 1.4e-17 m/step | |
//! | angle, angular velocity | `i64` | 2^-48 rad (per step) | 3.6e-15 rad | |
//! | force | `i64` | 2^-24 N | 6.0e-8 N | +-5.5e11 N |
//! | moment | `i64` | 2^-40 N m | 9.1e-13 N m | +-8.4e6 N m |
//! | stiffness (translational) | `i64` | 1 N/m | 1 N/m (contacts are 1e7..3e10 N/m) | 9.2e18 N/m |
//! | stiffness (rotational) | `i64` | 2^-16 N m/rad | 1.5e-5 N m/rad | |
//! | unit vector component | `i64` | 2^-30 | 9.3e-10 | |
//! | `dt^2/m` | `i64` | 2^-72 m/N | 2.1e-22 m/N (values ~1e-13..1e-10) | |
//! | `dt^2/I` | `i64` | 2^-48 rad/(N m) | 3.6e-15 (values ~1e-6..1e-3) | |
//!
//! Sizing against the worst cases of the determinism contract (docs/design.md): positions
//! to 0.2 m use 2^53.7 units; a per-step increment of 1e-10 m is 7.2e6 units (relative
//! resolution 1.4e-7); overlaps of 1e-6 m are 7.2e10 units; forces to 1e6 N use 2^43.9
//! units. The fine length unit is for the velocity: a force of 1 N on a disc with `dt^2/m = 1e-11 m/N` changes its
//! velocity by 7.2e5 units per step, so small out-of-balance forces are resolved. Squared
//! distances (to 2^108) are formed in `u128`. Stiffness to
//! 3e10 N/m times displacement increments is formed in `i128` before the shift, so the
//! product cannot overflow, and the narrowing back to `i64` is checked
//! ([`narrow`]). Force accumulators use wrapping addition: integer addition is
//! associative and commutative, so any summation order gives the same bits, and the
//! per-contact forces are bounded far below `i64::MAX / max_contacts_per_particle`.

/// Binary scale of lengths: 1 unit = 2^-56 m.
pub const LENGTH_SHIFT: u32 = 56;
/// Binary scale of angles: 1 unit = 2^-48 rad.
pub const ANGLE_SHIFT: u32 = 48;
/// Binary scale of forces: 1 unit = 2^-24 N.
pub const FORCE_SHIFT: u32 = 24;
/// Binary scale of moments: 1 unit = 2^-40 N m.
pub const MOMENT_SHIFT: u32 = 40;
/// Shift that turns a length times a force (`r F`, `d x F`, formed in `i128`) into moment
/// units: `2^-56 m * 2^-24 N = 2^-80 N m`, moments are `2^-40 N m`.
pub const LENGTH_FORCE_TO_MOMENT_SHIFT: u32 = LENGTH_SHIFT + FORCE_SHIFT - MOMENT_SHIFT;
/// Binary scale of energies (frictional work): 1 unit = 2^-40 J. A sliding joint contact
/// dissipates ~1e-7 J a step (100 N over 1 nm), 10^5 units; a u64 sum holds 1.7e7 J.
pub const ENERGY_SHIFT: u32 = 40;
/// Binary scale of rotational stiffness: 1 unit = 2^-16 N m/rad.
pub const ROT_STIFFNESS_SHIFT: u32 = 16;
/// Binary scale of unit-vector components: 1.0 = 2^30.
pub const UNIT_SHIFT: u32 = 30;
/// 1.0 as a unit-vector component.
pub const UNIT_ONE: i64 = 1 << UNIT_SHIFT;
/// Binary scale of `dt^2/m`: 1 unit = 2^-72 m/N.
pub const INV_MASS_SHIFT: u32 = 72;
/// Binary scale of `dt^2/I`: 1 unit = 2^-48 rad/(N m).
pub const INV_INERTIA_SHIFT: u32 = 48;
/// Binary scale of dimensionless fractions (damping, friction): 1.0 = 2^16.
pub const FRACTION_SHIFT: u32 = 16;
/// 1.0 as a fraction.
pub const FRACTION_ONE: i64 = 1 << FRACTION_SHIFT;

/// A value left the range of its fixed-point type. Carries which quantity overflowed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overflow(pub Quantity);

/// The physical quantity an [`Overflow`] happened in, for error messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Quantity {
    Length,
    Velocity,
    AngularVelocity,
    Force,
    Moment,
    Stiffness,
    Coefficient,
}

/// Narrows an `i128` intermediate to `i64`, reporting overflow instead of wrapping.
#[inline(always)]
pub fn narrow(x: i128, q: Quantity) -> Result<i64, Overflow> {
    // Fits iff the high half is the sign extension of the low half (cheaper than the
    // two 128-bit range comparisons of `i64::try_from`).
    let lo = x as i64;
    if ((x >> 64) as i64) == (lo >> 63) {
        Ok(lo)
    } else {
        Err(Overflow(q))
    }
}

/// `(a * b) >> shift` with the product formed in `i128`; arithmetic shift (floor).
#[inline(always)]
pub fn mul_shift(a: i64, b: i64, shift: u32, q: Quantity) -> Result<i64, Overflow> {
    narrow(((a as i128) * (b as i128)) >> shift, q)
}

/// How a kernel narrows its `i128` products back to `i64`: [`Checked`] for any input,
/// [`Proven`] where a range gate has shown that no product can leave `i64`.
pub trait Narrowing {
    /// `(a * b) >> shift` (floor), as an `i64`.
    fn mul_shift(a: i64, b: i64, shift: u32, q: Quantity) -> Result<i64, Overflow>;
}

/// Every narrowing checked ([`mul_shift`]).
pub struct Checked;

/// Narrowing by truncation. Only for inputs inside the bounds of
/// [`crate::contact::proven_range`]: every product then fits `i64` by construction, so
/// the result is bit for bit that of [`Checked`], without the check.
pub struct Proven;

impl Narrowing for Checked {
    #[inline(always)]
    fn mul_shift(a: i64, b: i64, shift: u32, q: Quantity) -> Result<i64, Overflow> {
        mul_shift(a, b, shift, q)
    }
}

impl Narrowing for Proven {
    #[inline(always)]
    fn mul_shift(a: i64, b: i64, shift: u32, _: Quantity) -> Result<i64, Overflow> {
        Ok((((a as i128) * (b as i128)) >> shift) as i64)
    }
}

/// `(a * b) >> shift` with rounding to nearest (ties toward +inf), product in `i128`.
///
/// Used where a floor bias would accumulate step after step (velocity and position
/// updates): the floor of a shift is biased by half a unit on average.
#[inline(always)]
pub fn mul_shift_round(a: i64, b: i64, shift: u32, q: Quantity) -> Result<i64, Overflow> {
    let p = (a as i128) * (b as i128);
    narrow((p + (1i128 << (shift - 1))) >> shift, q)
}

/// Floor of the square root of a `u128`, exact, bit by bit (no floating point).
///
/// Used when no good first guess exists; see [`distance_and_reciprocal`] for the per-step path.
pub fn isqrt_u128(n: u128) -> u128 {
    if n < 2 {
        return n;
    }
    // Newton's iteration from a power of two above the root decreases monotonically
    // to floor(sqrt(n)) (standard integer Newton; exact, no rounding involved).
    let bits = 128 - n.leading_zeros();
    let mut x: u128 = 1u128 << bits.div_ceil(2);
    loop {
        let y = (x + n / x) >> 1;
        if y >= x {
            return x;
        }
        x = y;
    }
}

/// Binary scale of the stored reciprocal distance: `recip = 2^RECIP_SHIFT / d`.
pub const RECIP_SHIFT: u32 = 92;

/// Distance `d = sqrt(d2)` and the reciprocal `2^92 / d`, from last step's reciprocal.
///
/// The fast path refines the guess by one Newton step for the inverse square root,
/// `R' = R (3 - d^2 R^2) / 2`, with multiplications only (no division, no square root):
/// the relative error of the guess squares at every step, and a contact's distance changes
/// by ~1e-5 per step, so the reciprocal stays at the resolution of its 42-47 bits. When
/// there is no usable guess (a new contact, a jump of more than 1.6 %) the exact integer
/// root and one division are used instead. Either way the result is a pure function of
/// integer inputs, identical on every target. Valid for `2^30 <= d < 2^60` length units
/// (15 nm to 16 m); outside, `recip = 0` and only the exact root is returned.
#[inline(always)]
pub fn distance_and_reciprocal(d2: u128, guess: u64) -> (u64, u64) {
    // `2^60 <= d2 < 2^120` without two 128-bit comparisons.
    if guess != 0 && (d2 >> 60) != 0 && (d2 >> 120) == 0 {
        let a = d2 >> 32;
        // The u64 form where its operands fit (nearly always at medium and paper
        // resolution); the u128 form, same values, where they do not.
        let refined = u64::try_from(a)
            .ok()
            .and_then(|a| newton_step_u64(a, guess))
            .or_else(|| newton_step_u128(a, guess));
        if let Some(result) = refined {
            return result;
        }
    }
    let dist = isqrt_u128(d2) as u64;
    if !(1 << 30..1 << 60).contains(&dist) {
        return (dist, 0);
    }
    (dist, ((1u128 << RECIP_SHIFT) / dist as u128) as u64)
}

/// `1.0` of the Newton step's error term `e = d^2 R^2` (2^62).
const NEWTON_ONE: u64 = 1 << 62;
/// A guess is usable when `|e - 1| < 2^-6` (the 1.6 % of [`distance_and_reciprocal`]).
const NEWTON_TOLERANCE: u64 = 1 << 56;

/// One Newton step with `a = d2 >> 32` and the guess `r`, for `a < 2^64` (distances below
/// 2^48 units, 3.9 mm). Every product is of two `u64` operands, one 64x64->128 multiply
/// each, where the general form needs two or three. Returns `None` when it rejects the
/// guess or an intermediate does not fit `u64` (near d = 2^48 with a guess on the high
/// side); where it returns a value, it is that of [`newton_step_u128`].
#[inline(always)]
fn newton_step_u64(a: u64, r: u64) -> Option<(u64, u64)> {
    let mul = |x: u64, y: u64| x as u128 * y as u128;
    let q = u64::try_from(mul(a, r) >> 44).ok()?;
    let e = u64::try_from(mul(q, r) >> 46).ok()?;
    if e.abs_diff(NEWTON_ONE) >= NEWTON_TOLERANCE {
        return None;
    }
    // e < 2^62 + 2^56, so 3 * 2^62 - e is positive and below 2^64.
    let r1 = u64::try_from(mul(r, 3 * NEWTON_ONE - e) >> 63).ok()?;
    let dist = u64::try_from(mul(a, r1) >> 60).ok()?;
    Some((dist, r1))
}

/// The same step for `a >= 2^64` (coarse resolution and larger discs), in `u128`.
///
/// Where `a < 2^66` and `r < 2^61` (distances below 2^49 units, 7.8 mm, the coarse
/// resolution's discs of 3.3-4.8 mm), every product has a 64-bit factor and, by those bounds,
/// fits `u128`: it is one 64x64->128 multiply plus a small one, with no overflow test. The
/// expressions are those of [`newton_step_u128_checked`], so are the bits. Other inputs
/// take the checked form.
#[inline(always)]
fn newton_step_u128(a: u128, r: u64) -> Option<(u64, u64)> {
    if (a >> 66) != 0 || (r >> 61) != 0 {
        return newton_step_u128_checked(a, r);
    }
    let one = NEWTON_ONE as u128;
    let wide = r as u128;
    // a r < 2^66 2^61: fits.
    let q = a.wrapping_mul(wide) >> 44;
    if (q >> 67) != 0 {
        // q r might leave u128 (a guess far off): let the checked form decide.
        return newton_step_u128_checked(a, r);
    }
    // q r < 2^67 2^61.
    let e = q.wrapping_mul(wide) >> 46;
    if e.abs_diff(one) >= NEWTON_TOLERANCE as u128 {
        return None;
    }
    // |e - 2^62| < 2^56: r (3 2^62 - e) < 2^61 2^63.6, and r1 < 1.02 r < 2^62, so that
    // a r1 < 2^66 2^62.
    let r1 = wide.wrapping_mul(3 * one - e) >> 63;
    let dist = (a.wrapping_mul(r1) >> 60) as u64;
    Some((dist, r1 as u64))
}

/// [`newton_step_u128`] for any input: a guess so far off that a product would leave
/// `u128` is rejected (exact root instead).
#[inline(never)]
fn newton_step_u128_checked(a: u128, r: u64) -> Option<(u64, u64)> {
    let r = r as u128;
    let one = NEWTON_ONE as u128;
    let q = a.checked_mul(r)? >> 44;
    let e = q.checked_mul(r)? >> 46;
    if e.abs_diff(one) >= NEWTON_TOLERANCE as u128 {
        return None;
    }
    let r1 = (r * (3 * one - e)) >> 63;
    let dist = (a.checked_mul(r1)? >> 60) as u64;
    Some((dist, r1 as u64))
}

/// `|x| < 2^log2`, without forming the 128-bit absolute value: `x` is inside
/// `(-2^log2, 2^log2)` exactly when `x + 2^log2 - 1` is inside `[0, 2^(log2+1) - 2]`.
/// For `|x| < 2^126` (products of two `i64` and their sums).
#[inline(always)]
pub fn abs_below(x: i128, log2: u32) -> bool {
    let bound = 1i128 << log2;
    (x + (bound - 1)) as u128 <= (2 * bound - 2) as u128
}

/// `x` saturated to the range of `i64` (the cheap fit test of [`narrow`]).
#[inline(always)]
pub fn saturate_i64(x: i128) -> i64 {
    match narrow(x, Quantity::Force) {
        Ok(v) => v,
        Err(_) if x < 0 => i64::MIN,
        Err(_) => i64::MAX,
    }
}

/// Conversions between SI floats and the fixed units. Only for set-up and output,
/// never called from the stepping loop.
pub mod convert {
    use super::*;

    #[inline]
    fn to_raw(x: f64, shift: u32) -> Option<i64> {
        let scaled = x * libm::ldexp(1.0, shift as i32);
        if !scaled.is_finite() || scaled.abs() >= 9.2e18 {
            return None;
        }
        Some(libm::round(scaled) as i64)
    }

    /// Metres to length units; `None` when out of range or not finite.
    pub fn length(m: f64) -> Option<i64> {
        to_raw(m, LENGTH_SHIFT)
    }
    /// Metres to length units for a named parameter, with an error naming it.
    pub fn length_param(m: f64, name: &'static str) -> Result<i64, crate::Error> {
        length(m).ok_or(crate::Error::InvalidParameter {
            name,
            reason: "length out of range",
        })
    }

    /// Length units to metres.
    pub fn length_m(raw: i64) -> f64 {
        raw as f64 / libm::ldexp(1.0, LENGTH_SHIFT as i32)
    }
    /// Newtons to force units.
    pub fn force(n: f64) -> Option<i64> {
        to_raw(n, FORCE_SHIFT)
    }
    /// Force units to newtons.
    pub fn force_n(raw: i64) -> f64 {
        raw as f64 / libm::ldexp(1.0, FORCE_SHIFT as i32)
    }
    /// Moment units to N m.
    pub fn moment_nm(raw: i64) -> f64 {
        raw as f64 / libm::ldexp(1.0, MOMENT_SHIFT as i32)
    }
    /// Energy units to joules.
    pub fn energy_j(raw: u64) -> f64 {
        raw as f64 / libm::ldexp(1.0, ENERGY_SHIFT as i32)
    }
    /// A fraction (0..=1 typically) to its fixed form.
    pub fn fraction(x: f64) -> Option<i64> {
        to_raw(x, FRACTION_SHIFT)
    }
    /// A dimensionless ratio at any shift.
    pub fn scaled(x: f64, shift: u32) -> Option<i64> {
        to_raw(x, shift)
    }
    /// Unit-vector component from a float in [-1, 1].
    pub fn unit(x: f64) -> Option<i64> {
        to_raw(x, UNIT_SHIFT)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isqrt_exact_at_edges() {
        for n in [0u128, 1, 2, 3, 4, 15, 16, 17, u64::MAX as u128, u128::MAX] {
            let r = isqrt_u128(n);
            assert!(r * r <= n);
            assert!(r
                .checked_add(1)
                .and_then(|r1| r1.checked_mul(r1))
                .is_none_or(|s| s > n));
        }
    }

    #[test]
    fn reciprocal_distance_tracks_the_exact_root() {
        // A contact whose length drifts by ~1e-5 per step for 10,000 steps.
        let mut d: u128 = 1 << 46;
        let mut recip = 0u64;
        for k in 0..10_000u128 {
            d += (d >> 17) * ((k % 7) + 1) / 4;
            if k % 3 == 0 {
                d -= d >> 18;
            }
            let (dist, r) = distance_and_reciprocal(d * d, recip);
            recip = r;
            // One Newton step leaves 1.5 x (relative change)^2 ~ 2.5e-10 of error.
            assert!(
                (dist.abs_diff(d as u64) as f64) < 1e-9 * d as f64,
                "step {k}: {dist} vs {d}"
            );
        }
        // At rest it converges to the resolution of the reciprocal.
        for _ in 0..3 {
            recip = distance_and_reciprocal(d * d, recip).1;
        }
        let (dist, r) = distance_and_reciprocal(d * d, recip);
        assert!(dist.abs_diff(d as u64) <= 4, "{dist} vs {d}");
        let exact = (1u128 << RECIP_SHIFT) / d;
        assert!((r as u128).abs_diff(exact) <= 4, "recip {r} vs {exact}");
        // A bad guess falls back to the exact path.
        let (dist, r) = distance_and_reciprocal(1u128 << 100, 12345);
        assert_eq!(dist, 1 << 50);
        assert_eq!(r as u128, (1u128 << RECIP_SHIFT) >> 50);
        assert_eq!(distance_and_reciprocal(4, 0), (2, 0));
    }

    #[test]
    fn both_newton_forms_agree_where_both_apply() {
        // Distances just below and above 2^48 units, guesses good and poor.
        for d in [1u128 << 40, (1 << 48) - 12_345, 1 << 47, 3 << 45] {
            let d2 = d * d;
            let exact = ((1u128 << RECIP_SHIFT) / d) as u64;
            for guess in [exact, exact + exact / 100, exact - exact / 1000, exact / 2] {
                let a = d2 >> 32;
                if let Some(fast) = newton_step_u64(a as u64, guess) {
                    assert_eq!(
                        Some(fast),
                        newton_step_u128(a, guess),
                        "d {d} guess {guess}"
                    );
                }
            }
        }
        // A guess far off overflows neither form (no wrap, no panic): it is rejected.
        assert_eq!(newton_step_u128(1u128 << 88, u64::MAX), None);
        assert_eq!(newton_step_u64(u64::MAX, u64::MAX), None);
    }

    /// A deterministic stream of test inputs (xorshift64).
    fn xorshift(mut x: u64) -> impl FnMut() -> u64 {
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        }
    }

    #[test]
    fn bounded_u128_form_gives_the_bits_of_the_checked_form() {
        // (a, r) on both sides of the bounds a < 2^66, r < 2^61 and of q < 2^67: good
        // guesses (r ~ 2^76 / sqrt(a)), poor ones, and arbitrary pairs.
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let edges = [(1u128 << 66) - 1, 1 << 66, 1 << 64, (1 << 65) + 12_345];
        let mut accepted_in_bounds = 0;
        for i in 0..300_000 {
            let a = match i % 4 {
                0 => edges[(next() % 4) as usize],
                _ => ((next() as u128) << 64 | next() as u128) >> (next() % 66 + 60),
            };
            let good = ((1u128 << 76) / isqrt_u128(a).max(1)) as u64;
            let r = match i % 3 {
                0 => good,
                1 => good.wrapping_add(good >> (next() % 12 + 1)),
                _ => next() >> (next() % 8),
            };
            for r in [
                r,
                r | 1 << 60,
                (1 << 61) - 1 - (r & 0xffff),
                r & ((1 << 61) - 1),
            ] {
                let result = newton_step_u128(a, r);
                assert_eq!(result, newton_step_u128_checked(a, r), "a {a} r {r}");
                if result.is_some() && a >> 66 == 0 && r >> 61 == 0 {
                    accepted_in_bounds += 1;
                }
            }
        }
        // The bounded form itself produced values, not only rejections.
        assert!(accepted_in_bounds > 50_000, "{accepted_in_bounds}");
    }

    /// The Newton step as first written (all in u128), the reference of the split forms.
    fn reference_distance_and_reciprocal(d2: u128, guess: u64) -> (u64, u64) {
        const ONE: u128 = 1 << 62;
        if guess != 0 && (1 << 60..1 << 120).contains(&d2) {
            let r = guess as u128;
            let a = d2 >> 32;
            let q = (a * r) >> 44;
            let e = (q * r) >> 46;
            if e.abs_diff(ONE) < 1 << 56 {
                let r1 = (r * (3 * ONE - e)) >> 63;
                let dist = ((a * r1) >> 60) as u64;
                return (dist, r1 as u64);
            }
        }
        let dist = isqrt_u128(d2) as u64;
        if !(1 << 30..1 << 60).contains(&dist) {
            return (dist, 0);
        }
        (dist, ((1u128 << RECIP_SHIFT) / dist as u128) as u64)
    }

    #[test]
    fn split_newton_forms_give_the_bits_of_the_reference() {
        // Distances from 2^30 to 2^54 units (15 nm to 0.25 m; both sides of the u64 limit
        // at 2^48), guesses exact or off by up to half, on either side.
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        for _ in 0..200_000 {
            let d = (next() >> (next() % 34 + 10)) as u128 | (1 << 30);
            let d2 = d * d + (next() % 4096) as u128;
            let exact = ((1u128 << RECIP_SHIFT) / d) as u64;
            let off = exact >> (next() % 24 + 1);
            for guess in [exact, exact + off, exact - off] {
                assert_eq!(
                    distance_and_reciprocal(d2, guess),
                    reference_distance_and_reciprocal(d2, guess),
                    "d {d} guess {guess}"
                );
            }
        }
    }

    #[test]
    fn abs_below_and_saturate_match_their_definitions() {
        for log2 in [1u32, 30, 56, 100] {
            let b = 1i128 << log2;
            for x in [0, 1, -1, b - 1, b, b + 1, -b + 1, -b, -b - 1, 3 * b, -3 * b] {
                assert_eq!(
                    abs_below(x, log2),
                    x.unsigned_abs() < b as u128,
                    "{x} {log2}"
                );
            }
        }
        for x in [
            0i128,
            -5,
            i64::MAX as i128,
            i64::MIN as i128,
            1 << 70,
            -(1 << 70),
        ] {
            assert_eq!(
                saturate_i64(x),
                x.clamp(i64::MIN as i128, i64::MAX as i128) as i64
            );
        }
    }

    #[test]
    fn narrow_agrees_with_try_from() {
        for x in [
            0i128,
            1,
            -1,
            i64::MAX as i128,
            i64::MIN as i128,
            i64::MAX as i128 + 1,
            i64::MIN as i128 - 1,
            i128::MAX,
            i128::MIN,
            1 << 64,
            -(1 << 64),
        ] {
            assert_eq!(
                narrow(x, Quantity::Force).ok(),
                i64::try_from(x).ok(),
                "{x}"
            );
        }
    }

    #[test]
    fn mul_shift_reports_overflow() {
        assert!(mul_shift(i64::MAX, i64::MAX, 10, Quantity::Force).is_err());
        assert_eq!(mul_shift(3 << 20, 5, 20, Quantity::Force), Ok(15));
        assert_eq!(mul_shift_round(3, 1, 1, Quantity::Force), Ok(2));
        assert_eq!(mul_shift_round(-3, 1, 1, Quantity::Force), Ok(-1));
    }

    #[test]
    fn conversions_round_trip() {
        let raw = convert::length(0.2).unwrap();
        assert!((convert::length_m(raw) - 0.2).abs() < 1e-14);
        assert!(convert::length(f64::NAN).is_none());
        assert!(convert::length(1e9).is_none());
    }
}
