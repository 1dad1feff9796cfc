//! `cohesion`: intact rock bridges add strength that breaks down with cycles.
//!
//! Unbroken bridges across the joint carry a cohesion `c_0` until the cycles crack them,
//! with a characteristic number of cycles `N_c`:
//!
//! ```text
//! c = c_0 exp(-N / N_c)      (added to the peak strength)
//! ```

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

pub struct Cohesion;

impl Effect for Cohesion {
    fn name(&self) -> &'static str {
        "cohesion"
    }
    fn mechanism(&self) -> &'static str {
        "intact rock bridges across the joint add a cohesive strength of their own, which \
         the loading cycles crack and break down"
    }
    fn signature(&self) -> &'static str {
        "the model underpredicts direct and lightly cycled tests by about the same stress \
         at every normal stress: an offset in the residuals that fades with `cycles`"
    }
    fn reads(&self) -> &'static [&'static str] {
        &["cycles"]
    }
    fn acts_on(&self) -> &'static [Quantity] {
        &[Quantity::Peak]
    }
    fn params(&self) -> &'static [ParamSpec] {
        &[
            ParamSpec {
                name: "cohesion_mpa",
                unit: "MPa",
                lower: 0.0,
                upper: 20.0,
                default: 0.5,
                starts: &[2.0],
            },
            ParamSpec {
                name: "bridge_cycles",
                unit: "cycles",
                lower: 1.0,
                upper: 100000.0,
                default: 100.0,
                starts: &[20.0, 2000.0],
            },
        ]
    }
    fn apply(&self, p: &[f64], c: &Condition, t: &mut Terms) {
        t.cohesion_mpa += p[0] * libm::exp(-c.cycles / p[1]);
    }
}
