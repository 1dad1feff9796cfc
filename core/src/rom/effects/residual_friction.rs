//! `residual_friction`: the residual strength rests on a friction angle of its own.
//!
//! Sheared, weathered or polished joint walls slide at a lower friction angle than the
//! fresh saw-cut surfaces that define the basic friction angle `phi_b`: Barton & Choubey
//! (1977) write the residual friction angle as `phi_r = (phi_b - 20 deg) + 20 deg r / R`
//! from Schmidt-hammer rebounds on the weathered (`r`) and fresh (`R`) walls, so
//! `phi_r <= phi_b`. The residual law then reads
//!
//! ```text
//! tau_res = sigma_n * tan(phi_r + r * D * i_1)
//! ```
//!
//! and `phi_b` is left to the peak. The bounds are those of `phi_b` (the fit does not
//! force `phi_r <= phi_b`; a fitted `phi_r` above `phi_b` says the residual law, not the
//! wall friction, is what is missing).

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

pub struct ResidualFriction;

impl Effect for ResidualFriction {
    fn name(&self) -> &'static str {
        "residual_friction"
    }
    fn mechanism(&self) -> &'static str {
        "the sheared, worn walls slide at a residual friction angle below the basic one \
         (Barton & Choubey 1977), so the residual strength does not share the peak's \
         friction angle"
    }
    fn signature(&self) -> &'static str {
        "the model overpredicts the residual strength at every condition while the peak \
         fits: residual-strength residuals are negative and grow with `normal_stress_mpa`"
    }
    fn reads(&self) -> &'static [&'static str] {
        &[]
    }
    fn acts_on(&self) -> &'static [Quantity] {
        &[Quantity::Residual]
    }
    fn params(&self) -> &'static [ParamSpec] {
        &[ParamSpec {
            name: "residual_friction_deg",
            unit: "deg",
            lower: 0.0,
            upper: 60.0,
            // A few degrees under the baseline's prior basic angle of 30 deg.
            default: 25.0,
            starts: &[15.0, 35.0],
        }]
    }
    fn apply(&self, p: &[f64], _c: &Condition, t: &mut Terms) {
        t.residual_friction_deg = Some(p[0]);
    }
}
