//! rockjoint host: the command-line tool around `rockjoint-core`.
//!
//! - [`sim`]: building specimens (with the packing cache) and driving protocols;
//! - [`shear`]: the `shear` subcommand (direct shear under CNL);
//! - [`cyclic`]: the `cyclic` subcommand (pre-peak cyclic shear under CNL);
//! - [`paper`]: the paper's test programme (Table 2 cases, cyclic series) vs its data;
//! - [`sweep`]: many runs from a plan into one strength table (resumable, shardable);
//! - model vs measurement, one subcommand per file: [`effects`], [`compare`],
//!   [`diagnose`], [`ledger`], [`fit`], [`predict`]; [`model_choice`] says which model they
//!   score (calibrated, or a saved ROM) and computes the residual trends;
//! - [`io`]: configuration, output directories, CSV/JSON/SVG writers, the packing cache,
//!   strength tables ([`io::measurements`]), saved ROMs ([`io::rom_file`]), the ledger;
//! - [`store`], [`exec`]: heap storage and the rayon executor for the core.

pub mod compare;
pub mod cyclic;
pub mod dem_model;
pub mod diagnose;
pub mod effects;
pub mod exec;
pub mod fit;
pub mod io;
pub mod ledger;
pub mod model_choice;
pub mod paper;
pub mod predict;
pub mod series;
pub mod shear;
pub mod sim;
pub mod store;
pub mod sweep;

/// Errors the user must fix (bad arguments, bad files): exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);
