//! `normal_stress_sensitivity`: degradation is faster at higher normal stress (gnawing).
//!
//! At higher normal stress the asperity tips are crushed and gnawed rather than ridden
//! over (the paper's failure modes II and III), so each cycle removes more of them:
//!
//! ```text
//! g <- g (sigma_n / sigma_ref)^beta,   sigma_ref = 2 MPa (Table 2, case II)
//! ```

use crate::rom::{Condition, Effect, ParamSpec, Quantity, Terms};

/// Reference normal stress: the middle case of the paper's Table 2 (30 deg, 2 MPa).
pub const REFERENCE_STRESS_MPA: f64 = 2.0;

pub struct NormalStressSensitivity;

impl Effect for NormalStressSensitivity {
    fn name(&self) -> &'static str {
        "normal_stress_sensitivity"
    }
    fn mechanism(&self) -> &'static str {
        "under a higher normal load the asperity tips are gnawed and crushed instead of \
         ridden over, so each cycle wears them faster"
    }
    fn signature(&self) -> &'static str {
        "after many cycles the model overpredicts at high normal stress: residuals fall \
         with `normal_stress_mpa` among the cycled tests"
    }
    fn reads(&self) -> &'static [&'static str] {
        &["normal_stress_mpa"]
    }
    fn acts_on(&self) -> &'static [Quantity] {
        &Quantity::ALL
    }
    fn params(&self) -> &'static [ParamSpec] {
        &[ParamSpec {
            name: "stress_exponent",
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
        t.degradation_rate *= libm::pow(c.normal_stress_mpa / REFERENCE_STRESS_MPA, p[0]);
    }
}
