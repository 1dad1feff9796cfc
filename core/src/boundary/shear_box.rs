//! The shear box: which particles form the rigid frames, and how the upper frame moves.
//!
//! The lower frame (held still) is the bottom layer of the specimen and the lower parts of
//! its two sides; the upper frame (sheared at the imposed velocity, loaded by the CNL) is
//! the top layer and the upper parts of the sides. Layer thickness is `2 R_max`. Side
//! frames stop short of the joint: they cover only heights farther than
//! `h_p/2 + h_s + gap` from the mean plane (`gap = max(2 mm, 4 R_max)`), like the open gap
//! of a laboratory shear box, so the frames never touch across the joint.
//!
//! Shear stress is the horizontal reaction of the specimen on the upper frame divided by
//! the nominal area `W t`; shear displacement and dilation are the frame's horizontal and
//! vertical displacement (docs/design.md).

use crate::contact::ContactForce;
use crate::dynamics::gather::gather;
use crate::particle::{Particle, Role, Side};
use crate::state_hash::StateHasher;
use crate::units::{Overflow, Quantity};

/// State of the rigid upper frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FrameState {
    /// Displacement from the assembled position (length units).
    pub offset: [i64; 2],
    /// Offset at the last neighbour search.
    pub anchor: [i64; 2],
    /// Velocity (length per step).
    pub velocity: [i64; 2],
    /// Imposed horizontal velocity (length per step).
    pub shear_velocity: i64,
    /// Target normal force `sigma_n W t` (force units).
    pub normal_load: i64,
    /// Normal load applied (the frame is a dead weight); otherwise the frame moves
    /// vertically at `imposed_vertical_velocity` (a displacement-controlled platen).
    pub normal_load_on: bool,
    /// Vertical velocity when the normal load is off (length per step).
    pub imposed_vertical_velocity: i64,
    /// `dt^2 / M` of the frame (2^-72 m/N).
    pub inv_mass: i64,
    /// Force of the specimen on the frame at the last step (force units).
    pub reaction: [i64; 2],
    /// Vertical velocity averaged over ~2^SMOOTHING_SHIFT steps (length per step): the
    /// steady climbing rate, used as the damping reference of the upper block.
    pub smoothed_vertical_velocity: i64,
}

/// Time constant (log2 of steps) of the frame's smoothed vertical velocity.
pub const SMOOTHING_SHIFT: u32 = 9;

impl FrameState {
    pub fn hash_into(&self, h: &mut StateHasher) {
        for v in [
            self.offset[0],
            self.offset[1],
            self.velocity[0],
            self.velocity[1],
            self.shear_velocity,
            self.normal_load,
            self.reaction[0],
            self.reaction[1],
            self.smoothed_vertical_velocity,
            self.imposed_vertical_velocity,
        ] {
            h.i64(v);
        }
    }
}

/// Frame geometry (length units).
#[derive(Clone, Copy, Debug)]
pub struct FrameGeometry {
    pub width: i64,
    pub height: i64,
    pub layer: i64,
    /// Side frames present (shear box); absent for unconfined compression.
    pub sides: bool,
    /// Side frames only beyond this distance from the mean plane.
    pub side_clearance: i64,
    pub mean_y: i64,
}

/// The role of a particle in the shear box.
pub fn role_of(p: &Particle, g: &FrameGeometry) -> Role {
    let [x, y] = p.pos;
    if y >= g.height - g.layer {
        return Role::UpperFrame;
    }
    if y <= g.layer {
        return Role::LowerFrame;
    }
    let at_side = g.sides && (x <= g.layer || x >= g.width - g.layer);
    if at_side {
        if p.side == Side::Upper && y >= g.mean_y + g.side_clearance {
            return Role::UpperFrame;
        }
        if p.side == Side::Lower && y <= g.mean_y - g.side_clearance {
            return Role::LowerFrame;
        }
    }
    Role::Free
}

/// Gathers the specimen's reaction on the upper frame, updates the frame's motion (CNL
/// vertically, imposed velocity horizontally) and moves its particles. Returns the squared
/// displacement since the last neighbour search.
pub fn advance_upper_frame(
    particles: &mut [Particle],
    range: core::ops::Range<usize>,
    contacts: &[ContactForce],
    adjacency_start: &[u32],
    adjacency: &[u32],
    frame: &mut FrameState,
    alpha: i64,
) -> Result<u128, Overflow> {
    if range.is_empty() {
        return Ok(0);
    }
    let mut r = [0i64; 2];
    for i in range.clone() {
        let (f, _) = gather(i, contacts, adjacency_start, adjacency);
        r[0] = r[0].wrapping_add(f[0]);
        r[1] = r[1].wrapping_add(f[1]);
    }
    frame.reaction = r;
    super::cnl_servo::update_vertical(frame, alpha)?;
    frame.velocity[0] = frame.shear_velocity;
    let v = frame.velocity;
    frame.smoothed_vertical_velocity +=
        (v[1] - frame.smoothed_vertical_velocity) >> SMOOTHING_SHIFT;
    for (offset, dv) in frame.offset.iter_mut().zip(v) {
        *offset = offset.checked_add(dv).ok_or(Overflow(Quantity::Length))?;
    }
    for p in &mut particles[range] {
        p.pos[0] = p.pos[0]
            .checked_add(v[0])
            .ok_or(Overflow(Quantity::Length))?;
        p.pos[1] = p.pos[1]
            .checked_add(v[1])
            .ok_or(Overflow(Quantity::Length))?;
        p.vel = v;
        p.spin = 0;
    }
    let dx = (frame.offset[0] - frame.anchor[0]) as i128;
    let dy = (frame.offset[1] - frame.anchor[1]) as i128;
    Ok((dx * dx + dy * dy) as u128)
}
