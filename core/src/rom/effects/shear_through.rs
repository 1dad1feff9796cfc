//! `shear_through`: at high normal stress the asperities are sheared through rather than
//! climbed, so the effective angle falls with normal stress (Ladanyi & Archambault 1970).
//!
//! Ladanyi and Archambault's dilation-rate reduction, with their exponent `k_2 = 4` and the
//! transition stress `sigma_T` at which no asperity is climbed any more (of the order of
//! the rock's uniaxial compressive strength):
//!
//! ```text
//! i_1 <- i_1 (1 - min(sigma_n / sigma_T, 1))^4
//! ```
//!
//! Default `sigma_T` = 60.34 MPa, the UCS of the paper's sandstone (section 2).

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

/// Exponent of the dilation-rate reduction (Ladanyi & Archambault 1970, `k_2`).
pub const DILATION_EXPONENT: i32 = 4;

pub struct ShearThrough;

impl Effect for ShearThrough {
    fn name(&self) -> &'static str {
        "shear_through"
    }
    fn mechanism(&self) -> &'static str {
        "at high normal stress the asperities are sheared off at their base instead of \
         being climbed, so the joint behaves as if its asperity angle were smaller"
    }
    fn signature(&self) -> &'static str {
        "the model overpredicts at high normal stress and steep angles: residuals fall with \
         `normal_stress_mpa`, in direct tests too"
    }
    fn reads(&self) -> &'static [&'static str] {
        &["normal_stress_mpa"]
    }
    fn acts_on(&self) -> &'static [Quantity] {
        &Quantity::ALL
    }
    fn params(&self) -> &'static [ParamSpec] {
        &[ParamSpec {
            name: "transition_stress_mpa",
            unit: "MPa",
            lower: 1.0,
            upper: 1000.0,
            default: 60.34,
            starts: &[8.0, 20.0],
        }]
    }
    fn apply(&self, p: &[f64], c: &Condition, t: &mut Terms) {
        let ratio = (c.normal_stress_mpa / p[0]).min(1.0);
        t.asperity_angle_deg *= libm::pow(1.0 - ratio, DILATION_EXPONENT as f64);
    }
}
