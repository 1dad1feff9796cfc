//! rockjoint's run library: what every front end (the `rockjoint` CLI, the C ABI, tests,
//! benches) needs to run the core's DEM and to read and write its files. No argument
//! parsing, no plotting, no progress bars, no printing: warnings are returned to the
//! caller, errors are values ([`RunError`]).
//!
//! Layers, bottom up (no two modules import each other, directly or through others:
//! `tests/tests/layering.rs`):
//! - [`error`]: [`RunError`] and its families ([`InputError`], [`TestFailure`],
//!   [`CheckpointError`]), the core's [`rockjoint_core::error::Error`] kept as it is;
//! - [`files`]: atomic writes; [`ledger`]: one line per comparison of a model with a table;
//! - [`store`], [`exec`]: heap storage and the rayon executor for the core's world;
//! - [`config`]: TOML configurations into [`rockjoint_core::params::RunParams`];
//!   [`options`]: a user's options (angle, stress, resolution, ...) checked over them;
//! - [`packing_cache`], [`specimen`]: building a jointed specimen (packing, assembly);
//! - [`results`]: what a test produced (curve, cracks, strengths), `summary.json` and the
//!   CSV files;
//! - [`shear_test`]: a direct or cyclic test driven event by event;
//! - [`checkpoint`]: a test and its world saved whole, to resume bit for bit;
//! - [`series`]: cyclic series on one specimen, grown as one chain of cycles;
//! - [`measurements`], [`rom_file`]: strength tables and saved reduced-order models;
//! - [`rom_model`], [`dem_model`]: the ROM and the DEM as models of a strength table;
//!   [`model_choice`]: which ROM a comparison scores; [`comparison`]: where it fails;
//!   [`diagnosis`]: which effect a model is missing; [`rom_fit`]: a ROM fitted to a table
//!   (forward selection over the diagnosis);
//! - [`uniaxial_test`]: the intact block's UCS and modulus, and its tensile strength;
//! - [`calibration`]: micro-parameters fitted to laboratory values over many packings.

pub mod calibration;
pub mod checkpoint;
pub mod comparison;
pub mod config;
pub mod dem_model;
pub mod diagnosis;
pub mod error;
pub mod exec;
pub mod files;
pub mod ledger;
pub mod measurements;
pub mod model_choice;
pub mod options;
pub mod packing_cache;
pub mod results;
pub mod rom_file;
pub mod rom_fit;
pub mod rom_model;
pub mod series;
pub mod shear_test;
pub mod specimen;
pub mod store;
pub mod uniaxial_test;

pub use error::{CheckpointError, InputError, RunError, TestFailure};
