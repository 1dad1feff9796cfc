//! rockjoint host: the command-line tool over the run library (`rockjoint-run`) and the
//! core (`rockjoint-core`). One module per subcommand, and the helpers they share:
//!
//! - [`shear`]: `shear` (direct shear under CNL); [`cyclic`]: `cyclic` (pre-peak cyclic
//!   shear under CNL);
//! - [`paper`]: the paper's test programme (Table 2 cases, cyclic series) vs its data;
//! - [`sweep`]: many runs from a plan into one strength table (resumable, shardable);
//! - [`calibrate`]: micro-parameters fitted to laboratory targets over many packings;
//! - model vs measurement, one subcommand per file: [`effects`], [`compare`],
//!   [`diagnose`], [`ledger`], [`fit`], [`predict`]; [`model_choice`] says which model they
//!   score (calibrated, or a saved ROM) and computes the residual trends; [`dem_model`]
//!   holds the options of the DEM as the model;
//! - shared: [`args`] (the specimen's and a run's options), [`table2`] (the bundled
//!   measurements), [`specimen`] (building one,
//!   warnings shown), [`saver`] (checkpoints into the output directory), [`progress`],
//!   [`figures`] (a run's SVG figures), [`io`] (output directories, plots,
//!   plans).

pub mod args;
pub mod calibrate;
pub mod compare;
pub mod cyclic;
pub mod dem_model;
pub mod diagnose;
pub mod effects;
pub mod figures;
pub mod fit;
pub mod io;
pub mod ledger;
pub mod model_choice;
pub mod paper;
pub mod predict;
pub mod progress;
pub mod saver;
pub mod shear;
pub mod specimen;
pub mod sweep;
pub mod table2;

/// Errors the user must fix (bad arguments, bad files): exit code 2.
pub use rockjoint_run::InputError;
