//! The reference run: a small simulation whose state hash must be the same on every
//! target (x86_64 hosts, the Cortex-M4F of `firmware/cortex-m`), thread count and store.
//!
//! A 40 x 40 mm specimen at coarse resolution (about a hundred discs; the smallest the
//! parameter checks allow, 20 R_max on a side) with a 15 deg joint under 1 MPa: packing
//! genesis, assembly (bonds, smooth joints), then [`STEPS`] steps of consolidation under
//! the normal load. Everything the stepping loop does runs: integer contact detection,
//! linear contacts, parallel bonds, smooth joints, the CNL servo, damping.

use crate::error::Error;
use crate::exec::Serial;
use crate::params::{MaterialParams, Resolution, RunParams};
use crate::specimen::{assembly, packing};
use crate::store::Store;
use crate::world::World;

/// Steps after assembly.
pub const STEPS: u64 = 2000;

/// The reference run's smooth joint: the plane averaged over two contact radii and
/// mu_j = 0.27 (the one-packing hand calibration that preceded `rockjoint calibrate`).
const REFERENCE_JOINT_FRICTION: f64 = 0.27;
const REFERENCE_JOINT_PLANE_WINDOW: f64 = 2.0;

/// The reference material: Tables 3 and 4 with the smooth joint above
/// (`data/targets/paper-start.toml` sets the same). Pinned, not the defaults, so that
/// what is measured with it keeps its meaning when the defaults are recalibrated.
pub fn material() -> MaterialParams {
    MaterialParams {
        joint_friction: REFERENCE_JOINT_FRICTION,
        joint_plane_window: REFERENCE_JOINT_PLANE_WINDOW,
        ..MaterialParams::paper()
    }
}

/// The reference parameters: the defaults of [`RunParams`] but for the size, the
/// resolution and the material ([`material`]), so that the hash witnesses the physics
/// code, not the default values: a recalibrated default leaves it (and the calibration
/// caches keyed by it) unchanged.
pub fn params() -> RunParams {
    let mut p = RunParams {
        material: material(),
        ..RunParams::default()
    };
    p.specimen.radius_factor = Resolution::Coarse.radius_factor();
    p.specimen.width_m = 0.060;
    p.specimen.height_m = 0.050;
    p.specimen.angle_deg = 15.0;
    p.loading.normal_stress_pa = 1.0e6;
    p
}

/// Builds the reference specimen in `store` and runs it; returns the final state hash.
/// A store too small for it gives [`Error`] (capacity), never a panic.
pub fn run<S: Store>(store: S, steps: u64) -> Result<u64, Error> {
    let p = params().checked()?;
    let mut world = World::new(store, packing::packing_constants(&p)?);
    packing::generate(&mut world, &p, &Serial)?;
    assembly::assemble(&mut world, &p)?;
    world.state.frame.shear_velocity = 0;
    world.state.frame.normal_load_on = true;
    for _ in 0..steps {
        world.step(&Serial)?;
        // Crack events are tallied in the state; the buffer must be emptied.
        world.drain_cracks(|_| {});
    }
    Ok(world.state_hash())
}
