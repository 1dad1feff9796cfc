//! Input and output: configuration, result directories, writers, caches.

pub mod checkpoint;
pub mod config;
pub mod ledger;
pub mod measurements;
pub mod output;
pub mod packing_cache;
pub mod plan;
pub mod plot;
pub mod rom_file;
