//! Boundary conditions of the shear box: rigid frames and the constant normal load.

pub mod cnl_servo;
pub mod shear_box;

pub use shear_box::FrameState;
