//! Geometry of the joint: the two-order triangular profile that splits the specimen.

pub mod joint_profile;
pub mod vector;

pub use joint_profile::JointProfile;
