//! The criteria a candidate (an effect or a column term) must meet to be named: what
//! the verdict ([`mod@super::verdict`]) and the candidates' ranking ([`super::select`]) both
//! read.
//!
//! A difference of AICc of 10 means "essentially no support" for the worse model (Burnham
//! & Anderson 2002, section 2.6); asking for a lower cross-validated error as well keeps a
//! diagnosis from crying wolf on noise, and the error cut keeps a flexible term that bends
//! the model towards a misfit of another origin from being named.

/// AICc drop a candidate needs (Burnham & Anderson 2002: > 10, no support for the other).
pub const SIGNIFICANT_DELTA_IC: f64 = 10.0;

/// Share of a quantity's RMSE a candidate must remove to be named (practical
/// significance). A flexible term bending the model towards a misfit of another origin (a
/// law the model has in another form) gains AICc too; on the null tables of
/// `tests/tests/diagnosis_rules.rs` such gains cut 12-20 % of the error, a missing effect
/// of the catalogue 30-91 %.
pub const MIN_ERROR_CUT: f64 = 0.25;

/// Rule 1 per quantity: [`significant`], and the candidate's RMSE at least
/// [`MIN_ERROR_CUT`] below the model's.
pub fn passes(
    delta_ic: f64,
    candidate_cv_rmse: f64,
    model_cv_rmse: f64,
    candidate_rmse: f64,
    model_rmse: f64,
) -> bool {
    significant(delta_ic, candidate_cv_rmse, model_cv_rmse)
        && candidate_rmse <= (1.0 - MIN_ERROR_CUT) * model_rmse
}

/// Rule 1 on plain numbers: AICc lower by more than [`SIGNIFICANT_DELTA_IC`] and a lower
/// cross-validated error.
pub fn significant(delta_ic: f64, candidate_cv_rmse: f64, model_cv_rmse: f64) -> bool {
    delta_ic < -SIGNIFICANT_DELTA_IC && candidate_cv_rmse < model_cv_rmse
}

/// AICc drop that gives a candidate some support (Burnham & Anderson 2002, section 2.6:
/// a model more than 2 above the best has less support): what a weak-evidence verdict
/// points to when nothing passes.
pub const SUPPORT_DELTA_IC: f64 = 2.0;

/// Some support short of passing: AICc lower by more than [`SUPPORT_DELTA_IC`], a lower
/// cross-validated error, and the error cut of [`passes`].
pub fn supported(
    delta_ic: f64,
    candidate_cv_rmse: f64,
    model_cv_rmse: f64,
    candidate_rmse: f64,
    model_rmse: f64,
) -> bool {
    delta_ic < -SUPPORT_DELTA_IC
        && candidate_cv_rmse < model_cv_rmse
        && candidate_rmse <= (1.0 - MIN_ERROR_CUT) * model_rmse
}
