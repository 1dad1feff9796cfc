//! Model vs measurement (docs/measurements.md): how wrong a model is, and which physical
//! effect it is missing.
//!
//! - [`residuals`]: errors of a model on a table (RMSE, MAPE) and the trend of its
//!   residuals against any covariate (least-squares slope with a t-test);
//! - [`select`]: fit the current model, then each admissible candidate effect added to it,
//!   all parameters refitted; rank by AICc and by k-fold cross-validated RMSE;
//! - [`criteria`]: what a candidate must do to be named (AICc, cross-validated error, the
//!   error cut);
//! - [`mod@verdict`]: the decision (a missing effect, nothing missing, or residual structure
//!   that no candidate explains) and the thresholds it uses;
//! - [`stats`]: Student's t distribution, without std.

pub mod column_term;
pub mod criteria;
pub mod noise;
pub mod residuals;
pub mod select;
pub mod stats;
pub mod verdict;

pub use residuals::{errors, trend, Errors, Trend};
pub use select::{diagnose, Candidate, Diagnosis, Evaluated};
pub use verdict::{verdict, Verdict, VerdictKind};
