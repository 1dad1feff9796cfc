//! Test protocols and what they observe: direct shear under CNL, crack records.

pub mod cracks;
pub mod direct;
pub mod observe;
