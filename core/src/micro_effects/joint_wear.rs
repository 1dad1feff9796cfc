//! `joint_wear`: the joint's sliding contacts wear the discs they slide on (Archard), and
//! a worn disc's bonds lose strength ([`crate::contact::joint_wear`] computes it;
//! parameters [`crate::params::JointWearParams`]).
//!
//! Searched over Archard's coefficient `k`, from fretting wear (1e-5) past the abrasive
//! range (1e-1): the literature's span for rock and comparable materials.

use super::{MicroEffect, Search, SearchValues};
use crate::params::EffectsParams;

pub struct JointWear;

impl MicroEffect for JointWear {
    fn name(&self) -> &'static str {
        "joint_wear"
    }
    fn mechanism(&self) -> &'static str {
        "the joint's sliding contacts wear the walls in proportion to their frictional work (Archard), and the worn discs' bonds lose strength, so the asperities weaken with every cycle that slips"
    }
    fn enable(&self, e: &mut EffectsParams) -> Result<(), &'static str> {
        e.joint_wear.enabled = true;
        Ok(())
    }
    fn is_on(&self, e: &EffectsParams) -> bool {
        e.joint_wear.enabled
    }
    fn describe(&self, e: &EffectsParams, out: &mut dyn core::fmt::Write) -> core::fmt::Result {
        let w = &e.joint_wear;
        write!(
            out,
            "coefficient={}, hardness_pa={}",
            w.coefficient, w.hardness_pa
        )
    }
    fn search(&self) -> Option<Search> {
        Some(Search {
            param: "effects.joint_wear.coefficient",
            unit: "- (Archard's k: worn volume x hardness / (normal force x slip))",
            values: SearchValues::Log {
                lo: 1e-5,
                hi: 1e-1,
                points: 5,
            },
        })
    }
    fn set(&self, e: &mut EffectsParams, value: f64) {
        e.joint_wear.enabled = true;
        e.joint_wear.coefficient = value;
    }
}
