//! Test protocols and what they observe: direct shear under CNL, uniaxial compression of
//! the intact material, crack records.

pub mod cracks;
pub mod direct;
pub mod observe;
pub mod uniaxial;
