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
//! Each event also keeps the loads the bond broke under ([`BreakLoads`]): the two terms of
//! the peak tensile stress, `sigma_max A = -F_n + beta |M| 3/R` (pull and bending), the
//! shear load `tau_max A = |F_s|`, and the bond's two capacities, so that why a bond broke
//! (pulled apart, bent, or sheared) is read off the record rather than guessed.
//!
//! The step's bookkeeping that makes these events is [`crate::pipeline::cracks`].

use crate::contact::parallel_bond::BondState;
use crate::contact::BreakKind;
use crate::geometry::JointProfile;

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

/// The loads on a bond in the step it broke (force units: a stress times the bond's area
/// `A = 2 R t`). It broke in tension when `pull + bending >= tensile_capacity`, else in
/// shear (`shear >= shear_capacity`); the capacities are the bond's own (scattered, and
/// lowered by `bond_fatigue` when that is on).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BreakLoads {
    /// `-F_n`: the normal force's term of the peak tensile stress (tension positive;
    /// negative when the bond was compressed).
    pub pull: i64,
    /// `beta |M| 3/R`: the bending moment's term (`|M| R / I` times `A`).
    pub bending: i64,
    /// `|F_s|`.
    pub shear: i64,
    /// `sigma_c A`.
    pub tensile_capacity: i64,
    /// `tau_c A`.
    pub shear_capacity: i64,
}

impl BreakLoads {
    /// The loads of `bond` now.
    pub fn of(bond: &BondState) -> Self {
        BreakLoads {
            pull: bond.normal_force.saturating_neg(),
            bending: bond.bending_load(),
            shear: bond.shear_load(),
            tensile_capacity: bond.tensile_capacity,
            shear_capacity: bond.shear_capacity,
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
    /// What the bond broke under.
    pub loads: BreakLoads,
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
            loads: BreakLoads::default(),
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
