//! The specimen: a deterministic dense packing, cut into two blocks by the joint profile.

pub mod assembly;
pub mod grading;
pub mod packing;
pub mod strength_scatter;
