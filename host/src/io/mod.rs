//! Input and output of the commands: result directories, SVG plots, sweep plans, the
//! ledger file. (Configurations, tables, checkpoints and saved ROMs are read and written
//! by the run library.)

pub mod ledger;
pub mod output;
pub mod plan;
pub mod plot;
