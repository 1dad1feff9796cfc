//! Test protocols and what they observe: direct and pre-peak cyclic shear under CNL,
//! uniaxial compression of the intact material, crack records.

pub mod cyclic;
pub mod direct;
pub mod failure_mode;
pub mod observe;
pub mod uniaxial;

/// A velocity ramped linearly from zero over `ramp_steps` (step `steps` of the ramp), so
/// a test starts without a shock.
pub fn ramped(velocity: i64, steps: u64, ramp_steps: u64) -> i64 {
    let ramp = ramp_steps.max(1);
    if steps >= ramp {
        velocity
    } else {
        ((velocity as i128 * (steps + 1) as i128) / ramp as i128) as i64
    }
}
