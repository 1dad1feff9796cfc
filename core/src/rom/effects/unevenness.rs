//! `unevenness`: the second-order (45 deg) teeth add to strength at low normal stress.
//!
//! Patton's bilinear envelope: at low normal stress the small, steep second-order teeth
//! are ridden over and add their angle; as the normal stress grows they are sheared off
//! and the first-order angle alone remains (Barton's roughness fades the same way):
//!
//! ```text
//! i_2 = i_u exp(-sigma_n / sigma_u)
//! ```
//!
//! `i_u` is bounded by the teeth's 45 deg (the paper's section 2).

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

pub struct Unevenness;

impl Effect for Unevenness {
    fn name(&self) -> &'static str {
        "unevenness"
    }
    fn mechanism(&self) -> &'static str {
        "at low normal stress the small second-order teeth are ridden over and add their \
         own angle to the primary one; at higher stress they are sheared off"
    }
    fn signature(&self) -> &'static str {
        "the model underpredicts at low normal stress: residuals fall with \
         `normal_stress_mpa`, at every angle"
    }
    fn reads(&self) -> &'static [&'static str] {
        &["normal_stress_mpa"]
    }
    fn acts_on(&self) -> &'static [Quantity] {
        &[Quantity::Peak]
    }
    fn params(&self) -> &'static [ParamSpec] {
        &[
            ParamSpec {
                name: "unevenness_angle_deg",
                unit: "deg",
                lower: 0.0,
                upper: 45.0,
                default: 10.0,
                starts: &[25.0],
            },
            ParamSpec {
                name: "fade_stress_mpa",
                unit: "MPa",
                lower: 0.05,
                upper: 100.0,
                default: 2.0,
                starts: &[0.7, 6.0],
            },
        ]
    }
    fn apply(&self, p: &[f64], c: &Condition, t: &mut Terms) {
        t.secondary_angle_deg += p[0] * libm::exp(-c.normal_stress_mpa / p[1]);
    }
}
