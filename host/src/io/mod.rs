//! Input and output of the commands: result directories, SVG plots, sweep plans.
//! (Configurations, tables, checkpoints, saved ROMs and the ledger are read and written
//! by the run library.)

pub mod output;
pub mod plan;
pub mod plot;
