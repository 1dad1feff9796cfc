//! # rockjoint-core
//!
//! A deterministic, fixed-point 2D bonded-particle DEM (parallel bonds + smooth joint, as in
//! PFC2D) of rock joints with two-order triangular asperities under direct shear at
//! constant normal load, after Liu, Liu, Lu & Kou, "Experimental and numerical study on
//! pre-peak cyclic shear mechanism of artificial rock joints".
//!
//! `no_std`, no allocation (the caller provides every buffer through a [`store::Store`]),
//! no `unsafe`, no floating point in the stepping loop. Same inputs give the same bits on
//! every target, build profile and thread count: the integer units are in [`units`], the
//! contract in the repository's docs/design.md.
//!
//! Table of contents (one concept per module), roughly bottom layer first. No two modules
//! import each other, directly or through others (checked by `tests/tests/layering.rs`):
//! the plain data (particles, contacts, cracks, store, world) imports nothing that steps,
//! and [`pipeline`] is the one module that imports every part of a step.
//!
//! - [`units`]: fixed-point scales, integer distances (Newton reciprocal square root with an
//!   exact integer-root fallback); [`error`]; [`rng`]; [`state_hash`]
//! - [`params`]: the physical parameters and their paper sources
//! - [`geometry`]: the two-order triangular [`geometry::joint_profile`], integer
//!   [`geometry::vector`]s
//! - [`particle`]: a disc as plain data
//! - [`contact`]: the contact record and its laws, [`contact::linear`],
//!   [`contact::parallel_bond`] (and [`contact::bond_fatigue`]), [`contact::smooth_joint`]
//! - [`cracks`]: the record of a broken bond
//! - [`store`]: the caller's buffers; [`boundary`]: the shear box, the CNL servo,
//!   containment; [`dynamics`]: gathering contact forces, integration, the timestep
//! - [`world`]: the world as data (constants, counters, state hash)
//! - [`contact::detect`] (neighbour search) and [`contact::kernel`] (one contact, one
//!   step), over the world's data
//! - [`exec`]: who runs a step's passes; [`pipeline`]: one timestep, top to bottom
//! - [`specimen::packing`], [`specimen::assembly`]: genesis of the jointed specimen
//! - [`protocol`]: direct and cyclic shear, the observables, the failure mode
//! - [`micro_effects`]: the catalogue of DEM micro-effects (what switches each on, what
//!   `diagnose --model dem` fits)
//! - [`rom`]: the reduced-order strength model, its [`rom::effects`] and [`mod@rom::fit`]
//! - [`diagnose`]: model vs measurement: errors, residual trends, candidate effects, verdict
#![no_std]
#![forbid(unsafe_code)]

pub mod boundary;
pub mod contact;
pub mod cracks;
pub mod diagnose;
pub mod dynamics;
pub mod error;
pub mod exec;
pub mod geometry;
pub mod micro_effects;
pub mod params;
pub mod particle;
pub mod pipeline;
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

/// The worked example of docs/extending-dem.md, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../docs/extending-dem.md")]
pub struct ExtendingDemDoctests;
