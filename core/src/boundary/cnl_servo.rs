//! Constant normal load (CNL) on the upper frame.
//!
//! The upper frame is a rigid platen of mass `M` (the sum of its particles' masses) pressed
//! down by the target load `F_0 = sigma_n W t`. Its vertical motion follows Newton's law
//! with the specimen's reaction `R_y` and local damping, exactly like a particle:
//!
//! ```text
//! F = R_y - F_0;  F_d = F - alpha |F| sign(v_y);  v_y <- v_y + F_d dt^2/M;  y <- y + v_y
//! ```
//!
//! A dead load is the ideal CNL servo: the normal force is constant by construction, and
//! dilation needs no error signal to be followed (a velocity servo with gain `G` lags a
//! climbing rate `v tan i` by a force error `v tan i / G`). The shear stress and normal
//! stress of the test are read from `R` (see [`crate::protocol::observe`]).

use super::FrameState;
use crate::dynamics::integrate::{damp, FORCE_TO_VELOCITY_SHIFT};
use crate::units::{mul_shift_round, Overflow, Quantity};

/// Vertical velocity update of the loaded upper frame.
#[inline]
pub fn update_vertical(frame: &mut FrameState, alpha: i64) -> Result<(), Overflow> {
    if !frame.normal_load_on {
        frame.velocity[1] = frame.imposed_vertical_velocity;
        return Ok(());
    }
    let net = frame.reaction[1]
        .checked_sub(frame.normal_load)
        .ok_or(Overflow(Quantity::Force))?;
    let fd = damp(net, frame.velocity[1], alpha)?;
    let dv = mul_shift_round(
        fd,
        frame.inv_mass,
        FORCE_TO_VELOCITY_SHIFT,
        Quantity::Velocity,
    )?;
    frame.velocity[1] = frame.velocity[1]
        .checked_add(dv)
        .ok_or(Overflow(Quantity::Velocity))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_moves_down_when_reaction_is_below_the_load_and_stops_at_balance() {
        let mut f = FrameState {
            normal_load: 1_000_000,
            inv_mass: 1 << 40,
            normal_load_on: true,
            ..Default::default()
        };
        f.reaction = [0, 0];
        update_vertical(&mut f, 0).unwrap();
        assert!(f.velocity[1] < 0);
        let v = f.velocity[1];
        f.reaction = [0, 1_000_000];
        update_vertical(&mut f, 0).unwrap();
        assert_eq!(f.velocity[1], v, "no net force, no acceleration");
    }
}
