//! # rockjoint-core
//!
//! A deterministic, fixed-point 2D bonded-particle DEM (parallel bonds + smooth joint, as in
//! PFC2D) of rock joints with two-order triangular asperities under direct shear at
//! constant normal load, after Liu, Liu, Lu & Kou, "Experimental and numerical study on
//! pre-peak cyclic shear mechanism of artificial rock joints".
//!
//! `no_std`, no allocation (the caller provides every buffer through a [`world::Store`]),
//! no `unsafe`, no floating point in the stepping loop. Same inputs give the same bits on
//! every target, build profile and thread count: the integer units are in [`units`], the
//! contract in the repository's docs/design.md.
//!
//! Table of contents (one concept per module):
//!
//! - [`units`]: fixed-point scales, integer distances (Newton reciprocal square root with an
//!   exact integer-root fallback); [`rng`]; [`state_hash`]
//! - [`params`]: the physical parameters and their paper sources
//! - [`geometry::joint_profile`]: the two-order triangular profile
//! - [`specimen::packing`], [`specimen::assembly`]: genesis of the jointed specimen
//! - [`contact`]: [`contact::detect`] (neighbour search), [`contact::linear`],
//!   [`contact::parallel_bond`], [`contact::smooth_joint`]
//! - [`dynamics::integrate`], [`dynamics::timestep`]
//! - [`boundary::shear_box`], [`boundary::cnl_servo`]
//! - [`protocol::direct`], [`protocol::observe`], [`protocol::cracks`]
//! - [`world`]: the step pipeline; [`exec`]: who runs its passes
//! - [`rom`]: the reduced-order strength model, its [`rom::effects`] and [`mod@rom::fit`]
//! - [`diagnose`]: model vs measurement: errors, residual trends, candidate effects, verdict
#![no_std]
#![forbid(unsafe_code)]

pub mod boundary;
pub mod contact;
pub mod diagnose;
pub mod dynamics;
pub mod error;
pub mod exec;
pub mod geometry;
pub mod params;
pub mod protocol;
pub mod reference;
pub mod rng;
pub mod rom;
pub mod specimen;
pub mod state_hash;
pub mod store;
pub mod units;
pub mod world;

pub use error::Error;
pub use params::RunParams;
pub use world::World;

/// The worked example of docs/extending-rom.md, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../docs/extending-rom.md")]
pub struct ExtendingRomDoctests;
