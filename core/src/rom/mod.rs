//! Reduced-order model (ROM) of joint strength under pre-peak cyclic shear
//! (docs/design.md): a physically readable law, not a black box.
//!
//! Baseline (Patton 1966), with the basic friction angle `phi_b` fitted:
//!
//! ```text
//! tau_peak = H * sigma_n * tan(phi_b + D * (i_1 + i_2)) + c
//! tau_res  =     sigma_n * tan(phi_r + r * D * i_1)
//! ```
//!
//! `i_1` is the effective first-order asperity angle (the primary angle `i_w`, reduced where
//! asperities are sheared through), `i_2` the extra angle of the second-order teeth, `D` the
//! fraction of the asperity angle that survives the cycles, `D = exp(-k * g * N / 1000)`,
//! with `k` the degradation per thousand cycles and `g` its sensitivity to amplitude and
//! normal stress, `H` the hardening factor of abrasion and `c` the cohesion of intact rock
//! bridges; `r` is the fraction of the asperity angle left at residual, `phi_r` the
//! friction angle of the residual law. The baseline alone has `i_1 = i_w`, `i_2 = 0`,
//! `D = H = 1`, `c = 0`, `phi_r = phi_b`. Each of the other terms is a named
//! [`Effect`] in [`effects`], switched on by the model's [`ModelSpec`].
//!
//! Everything is `f64` with [`libm`] functions in a fixed order, so a prediction is the
//! same bits on every target. [`mod@fit`] is a bounded Levenberg-Marquardt without
//! allocation (normal equations accumulated row by row).

pub mod condition;
pub mod effect;
pub mod effects;
pub mod fit;
pub mod model;

pub use condition::{Condition, InvalidObservation, Observation};
pub use effect::{Effect, ParamSpec, Quantity, Terms, CONDITION_COLUMNS};
pub use fit::{fit, FitOptions, FitReport};
pub use model::{ModelSpec, Params, RomError, MAX_PARAMS};
