//! Input and output: configuration, result directories, writers, caches.

pub mod config;
pub mod output;
pub mod packing_cache;
pub mod plot;
