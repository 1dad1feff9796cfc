//! `joint_dilation`: PFC's smooth-joint dilation angle `psi`: while sliding, the joint
//! opens by `|dU_s| tan psi` ([`crate::contact::smooth_joint`] computes it; parameters
//! [`crate::params::JointDilationParams`]).
//!
//! Searched over `psi` from 1 to 30 deg (sandstone joints dilate at up to ~30 deg at low
//! stress; Barton & Choubey 1977).

use super::{MicroEffect, Search, SearchValues};
use crate::params::EffectsParams;

pub struct JointDilation;

impl MicroEffect for JointDilation {
    fn name(&self) -> &'static str {
        "joint_dilation"
    }
    fn mechanism(&self) -> &'static str {
        "the smooth joint opens as it slides (a dilation angle), so a sliding joint climbs and, under constant normal load, shears at a different stress"
    }
    fn enable(&self, e: &mut EffectsParams) -> Result<(), &'static str> {
        e.joint_dilation.enabled = true;
        Ok(())
    }
    fn is_on(&self, e: &EffectsParams) -> bool {
        e.joint_dilation.enabled
    }
    fn describe(&self, e: &EffectsParams, out: &mut dyn core::fmt::Write) -> core::fmt::Result {
        write!(out, "angle_deg={}", e.joint_dilation.angle_deg)
    }
    fn search(&self) -> Option<Search> {
        Some(Search {
            param: "effects.joint_dilation.angle_deg",
            unit: "deg",
            values: SearchValues::Log {
                lo: 1.0,
                hi: 30.0,
                points: 3,
            },
        })
    }
    fn set(&self, e: &mut EffectsParams, value: f64) {
        e.joint_dilation.enabled = true;
        e.joint_dilation.angle_deg = value;
    }
}
