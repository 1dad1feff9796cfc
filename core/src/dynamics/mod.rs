//! Time integration: explicit central differences with local damping, and the stable timestep.

pub mod gather;
pub mod integrate;
pub mod timestep;
