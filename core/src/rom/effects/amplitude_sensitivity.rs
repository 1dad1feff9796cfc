//! `amplitude_sensitivity`: degradation is faster at larger cyclic amplitude.
//!
//! A larger amplitude `A` (fraction of the direct peak) pushes each cycle closer to the
//! peak and does more plastic work per cycle (the paper's section 5.1: more cracks at 80 %
//! than at 30 %). The degradation rate scales as a power of the amplitude:
//!
//! ```text
//! g <- g (A / A_ref)^alpha,   A_ref = 0.5 (the paper's cyclic series, A = 50 %)
//! ```

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

/// Reference amplitude: the paper's cyclic series is run at A = 50 % (section 3).
pub const REFERENCE_AMPLITUDE: f64 = 0.5;

pub struct AmplitudeSensitivity;

impl Effect for AmplitudeSensitivity {
    fn name(&self) -> &'static str {
        "amplitude_sensitivity"
    }
    fn mechanism(&self) -> &'static str {
        "cycles that come closer to the peak do more plastic work on the asperities, so the \
         joint degrades faster at larger cyclic amplitude"
    }
    fn signature(&self) -> &'static str {
        "after many cycles the model overpredicts at large amplitude and underpredicts at \
         small: residuals fall with `amplitude`"
    }
    fn reads(&self) -> &'static [&'static str] {
        &["amplitude"]
    }
    fn acts_on(&self) -> &'static [Quantity] {
        &Quantity::ALL
    }
    fn params(&self) -> &'static [ParamSpec] {
        &[ParamSpec {
            name: "amplitude_exponent",
            unit: "-",
            lower: 0.0,
            upper: 8.0,
            default: 1.0,
            starts: &[3.0],
        }]
    }
    fn requires(&self) -> &'static [&'static str] {
        &["asperity_degradation"]
    }
    fn apply(&self, p: &[f64], c: &Condition, t: &mut Terms) {
        t.degradation_rate *= libm::pow(c.amplitude / REFERENCE_AMPLITUDE, p[0]);
    }
}
