//! Crack events: every bond break, with where, how and when.
//!
//! A crack is recorded at the bond's midpoint, oriented along the bond's tangent (the crack
//! plane is perpendicular to the line of centres, as in PFC), with its kind (tensile or
//! shear) and its region by distance `d` to the joint profile:
//!
//! - `subordinate`: `d <= h_s` (within one secondary-tooth height of the surface);
//! - `primary`: `h_s < d <= h_s + h_p` (inside the primary asperity layer);
//! - `bulk`: farther.
//!
//! Events are collected after the contact pass in contact order, never in the order
//! threads saw them.

use crate::contact::{BreakKind, Contact};
use crate::error::Error;
use crate::geometry::JointProfile;
use crate::world::{separation, unit_vector, Constants, Particle, WorldState};

/// Region of a crack relative to the joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Region {
    Subordinate = 0,
    Primary = 1,
    Bulk = 2,
}

impl Region {
    pub fn name(self) -> &'static str {
        match self {
            Region::Subordinate => "subordinate",
            Region::Primary => "primary",
            Region::Bulk => "bulk",
        }
    }
}

/// One bond break.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CrackEvent {
    pub step: u64,
    /// Midpoint of the bond (length units).
    pub pos: [i64; 2],
    /// Bond axis (unit scale); the crack plane is perpendicular to it.
    pub normal: [i64; 2],
    pub kind: BreakKind,
    pub region: Region,
    pub a: u32,
    pub b: u32,
}

impl Default for CrackEvent {
    fn default() -> Self {
        CrackEvent {
            step: 0,
            pos: [0; 2],
            normal: [0; 2],
            kind: BreakKind::Tensile,
            region: Region::Bulk,
            a: 0,
            b: 0,
        }
    }
}

/// Running crack counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CrackTally {
    pub tensile: u64,
    pub shear: u64,
    /// Counts by region: subordinate, primary, bulk.
    pub by_region: [u64; 3],
}

/// Region of a point by its distance to the profile.
pub fn region_of(profile: &JointProfile, pos: [i64; 2]) -> Region {
    let (d, _) = profile.nearest(pos);
    if d <= profile.secondary_height {
        Region::Subordinate
    } else if d <= profile.secondary_height + profile.primary_height {
        Region::Primary
    } else {
        Region::Bulk
    }
}

/// Turns this step's bond breaks into events (contact order) and clears the flags.
pub fn collect(
    contacts: &mut [Contact],
    particles: &[Particle],
    buffer: &mut [CrackEvent],
    st: &mut WorldState,
    profile: Option<&JointProfile>,
    k: &Constants,
) -> Result<(), Error> {
    for c in contacts.iter_mut() {
        let Some(kind) = c.broke.take() else { continue };
        let (pa, pb) = (&particles[c.a as usize], &particles[c.b as usize]);
        let d = separation(pa.pos, pb.pos, k.periodic);
        let pos = [pa.pos[0] + d[0] / 2, pa.pos[1] + d[1] / 2];
        let region = profile.map_or(Region::Bulk, |p| region_of(p, pos));
        match kind {
            BreakKind::Tensile => st.cracks.tensile += 1,
            BreakKind::Shear => st.cracks.shear += 1,
        }
        st.cracks.by_region[region as usize] += 1;
        let slot = st.pending_cracks as usize;
        if slot >= buffer.len() {
            return Err(Error::CapacityExceeded {
                what: "crack events (drain more often)",
                capacity: buffer.len(),
                needed: slot + 1,
            });
        }
        let dist = crate::units::isqrt_u128(
            (d[0] as i128 * d[0] as i128 + d[1] as i128 * d[1] as i128) as u128,
        ) as u64;
        buffer[slot] = CrackEvent {
            step: st.step,
            pos,
            normal: unit_vector(d, dist),
            kind,
            region,
            a: c.a,
            b: c.b,
        };
        st.pending_cracks += 1;
    }
    Ok(())
}
