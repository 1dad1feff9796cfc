//! `asperity_degradation`: the asperity contribution decays with the cycles (Plesha 1987).
//!
//! Plesha's joint law degrades the asperity angle exponentially with the plastic work of
//! shearing, `i = i_0 exp(-c W_p)`. Under pre-peak cycles at a given amplitude the work
//! grows in proportion to the number of cycles `N`, so
//!
//! ```text
//! D = exp(-k g N / 1000)      (multiplies i_1 + i_2, and r i_1 at residual)
//! ```
//!
//! with `k` the decay per thousand cycles and `g` the condition sensitivity (1 unless
//! `amplitude_sensitivity` or `normal_stress_sensitivity` is in the model).

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

pub struct AsperityDegradation;

impl Effect for AsperityDegradation {
    fn name(&self) -> &'static str {
        "asperity_degradation"
    }
    fn mechanism(&self) -> &'static str {
        "each loading cycle wears the asperities a little, so their contribution to strength \
         decays with the number of cycles (Plesha-type exponential degradation with plastic work)"
    }
    fn signature(&self) -> &'static str {
        "the model overpredicts after many cycles: residuals fall with `cycles`"
    }
    fn reads(&self) -> &'static [&'static str] {
        &["cycles"]
    }
    fn acts_on(&self) -> &'static [Quantity] {
        &Quantity::ALL
    }
    fn params(&self) -> &'static [ParamSpec] {
        &[ParamSpec {
            name: "decay_per_kcycle",
            unit: "1/(1000 cycles)",
            lower: 0.0,
            upper: 50.0,
            default: 1.0,
            starts: &[0.2, 5.0],
        }]
    }
    fn apply(&self, p: &[f64], _c: &Condition, t: &mut Terms) {
        t.degradation_per_kcycle += p[0];
    }
}
