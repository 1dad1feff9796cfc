//! `interaction_range`: bonds between near neighbours that do not touch at assembly, every
//! same-side pair whose gap is at most `g min(R_A, R_B)` (in place of
//! `material.bond_gap_ratio`; [`crate::specimen::assembly`] installs them; parameters
//! [`crate::params::InteractionRangeParams`]).
//!
//! A remedy for a bonded-particle material's too high tensile strength against its UCS
//! (Potyondy & Cundall 2004): with more bonds per disc the block interlocks more, which
//! raises the compressive strength more than the tensile one (Scholtes & Donze 2013, who
//! bond pairs within an interaction range `gamma (R_A + R_B)`, `gamma` about 1.1-1.5; for
//! equal discs `g = 2 (gamma - 1)`). Measured here in docs/calibration.md ("The tensile
//! strength"). Searched over `g` from 0.1 to 0.5, the range the parameter allows.

use super::{MicroEffect, Search, SearchValues};
use crate::params::EffectsParams;

pub struct InteractionRange;

impl MicroEffect for InteractionRange {
    fn name(&self) -> &'static str {
        "interaction_range"
    }
    fn mechanism(&self) -> &'static str {
        "near neighbours that do not touch at assembly are bonded too (a gap up to g times the smaller radius), so the block interlocks and is stronger in compression against tension, as rock is"
    }
    fn enable(&self, e: &mut EffectsParams) -> Result<(), &'static str> {
        e.interaction_range.enabled = true;
        Ok(())
    }
    fn is_on(&self, e: &EffectsParams) -> bool {
        e.interaction_range.enabled
    }
    fn describe(&self, e: &EffectsParams, out: &mut dyn core::fmt::Write) -> core::fmt::Result {
        write!(out, "gap_ratio={}", e.interaction_range.gap_ratio)
    }
    fn search(&self) -> Option<Search> {
        Some(Search {
            param: "effects.interaction_range.gap_ratio",
            unit: "- (largest bonded gap over the smaller radius)",
            values: SearchValues::Log {
                lo: 0.1,
                hi: 0.5,
                points: 4,
            },
        })
    }
    fn set(&self, e: &mut EffectsParams, value: f64) {
        e.interaction_range.enabled = true;
        e.interaction_range.gap_ratio = value;
    }
}
