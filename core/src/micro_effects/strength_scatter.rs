//! `strength_scatter`: how the bond strengths scatter about Table 3's means
//! ([`crate::specimen::strength_scatter`] draws them; parameters
//! [`crate::params::StrengthScatterParams`]). On by default (normal, as Table 3's
//! `+-5 MPa` reads), so it is chosen in the config rather than switched on by name.
//!
//! Searched over the distributions other than the current one.

use super::{MicroEffect, Search, SearchValues};
use crate::params::EffectsParams;
use crate::specimen::strength_scatter::Distribution;

/// The distributions and their config names, in the order of [`SearchValues::Choices`].
const DISTRIBUTIONS: [Distribution; 3] = [
    Distribution::Normal,
    Distribution::Uniform,
    Distribution::None,
];
const NAMES: [&str; 3] = ["normal", "uniform", "none"];

pub struct StrengthScatter;

impl MicroEffect for StrengthScatter {
    fn name(&self) -> &'static str {
        "strength_scatter"
    }
    fn mechanism(&self) -> &'static str {
        "the bond strengths scatter otherwise than Table 3's normal +-5 MPa, which moves where and when the first bonds fail"
    }
    fn enable(&self, _e: &mut EffectsParams) -> Result<(), &'static str> {
        Err("strength_scatter is on by default (normal, Table 3); choose its distribution in the config: [effects.strength_scatter] distribution = \"normal\" | \"uniform\" | \"none\"")
    }
    fn is_on(&self, e: &EffectsParams) -> bool {
        e.strength_scatter.distribution != Distribution::None
    }
    fn describe(&self, e: &EffectsParams, out: &mut dyn core::fmt::Write) -> core::fmt::Result {
        write!(out, "distribution={:?}", e.strength_scatter.distribution)
    }
    fn search(&self) -> Option<Search> {
        Some(Search {
            param: "effects.strength_scatter.distribution",
            unit: "-",
            values: SearchValues::Choices(&NAMES),
        })
    }
    fn set(&self, e: &mut EffectsParams, value: f64) {
        let i = (value.max(0.0) as usize).min(DISTRIBUTIONS.len() - 1);
        e.strength_scatter.distribution = DISTRIBUTIONS[i];
    }
    fn choice(&self, e: &EffectsParams) -> Option<usize> {
        DISTRIBUTIONS
            .iter()
            .position(|d| *d == e.strength_scatter.distribution)
    }
}
