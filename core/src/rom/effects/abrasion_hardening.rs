//! `abrasion_hardening`: abrasion of the secondary teeth grows the contact area over the
//! first cycles, so strength rises before it falls (the paper's section 5: peak strength
//! after a few pre-peak cycles exceeds the direct one).
//!
//! The worn tips of the second-order teeth spread the load over a growing contact area,
//! which saturates after a characteristic number of cycles `N_h`:
//!
//! ```text
//! H = 1 + h (1 - exp(-N / N_h))      (multiplies the peak strength)
//! ```
//!
//! With `asperity_degradation` in the model, `H D` first rises and then falls with `N`.

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

pub struct AbrasionHardening;

impl Effect for AbrasionHardening {
    fn name(&self) -> &'static str {
        "abrasion_hardening"
    }
    fn mechanism(&self) -> &'static str {
        "abrasion flattens the tips of the secondary teeth over the first cycles and so \
         enlarges the true contact area: the joint gets stronger before wear wins"
    }
    fn signature(&self) -> &'static str {
        "the model underpredicts after a few tens of cycles: residuals rise over the first \
         cycles, then level off"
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
                name: "hardening",
                unit: "- (fraction of peak strength)",
                lower: 0.0,
                upper: 1.0,
                default: 0.1,
                starts: &[0.3],
            },
            ParamSpec {
                name: "hardening_cycles",
                unit: "cycles",
                lower: 1.0,
                upper: 2000.0,
                default: 20.0,
                starts: &[5.0, 100.0],
            },
        ]
    }
    fn apply(&self, p: &[f64], c: &Condition, t: &mut Terms) {
        t.strength_factor *= 1.0 + p[0] * (1.0 - libm::exp(-c.cycles / p[1]));
    }
}
