//! `bond_fatigue`: parallel bonds lose strength with every load cycle above an endurance
//! threshold ([`crate::contact::bond_fatigue`] computes it; parameters
//! [`crate::params::BondFatigueParams`]).
//!
//! Searched over its rate `C`: from a loss of 0.5 % per cycle at full over-stress (0.01:
//! nothing visible in tens of cycles) to failure in the first cycle that over-stresses a
//! bond by a third of its margin (100).

use super::{MicroEffect, Search, SearchValues};
use crate::params::EffectsParams;

pub struct BondFatigue;

impl MicroEffect for BondFatigue {
    fn name(&self) -> &'static str {
        "bond_fatigue"
    }
    fn mechanism(&self) -> &'static str {
        "parallel bonds lose strength with every load cycle above an endurance threshold (Miner-type fatigue), so the joint weakens with the number of cycles"
    }
    fn enable(&self, e: &mut EffectsParams) -> Result<(), &'static str> {
        e.bond_fatigue.enabled = true;
        Ok(())
    }
    fn is_on(&self, e: &EffectsParams) -> bool {
        e.bond_fatigue.enabled
    }
    fn describe(&self, e: &EffectsParams, out: &mut dyn core::fmt::Write) -> core::fmt::Result {
        let f = &e.bond_fatigue;
        write!(out, "threshold={}, rate={}", f.threshold, f.rate)
    }
    fn search(&self) -> Option<Search> {
        Some(Search {
            param: "effects.bond_fatigue.rate",
            unit: "- (strength loss 2 Delta K / K per cycle at full over-stress)",
            values: SearchValues::Log {
                lo: 0.01,
                hi: 100.0,
                points: 5,
            },
        })
    }
    fn set(&self, e: &mut EffectsParams, value: f64) {
        e.bond_fatigue.enabled = true;
        e.bond_fatigue.rate = value;
    }
}
