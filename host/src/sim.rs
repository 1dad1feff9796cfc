//! Building specimens and running protocols on them.

use crate::exec::Rayon;
use crate::io::packing_cache::PackingCache;
use crate::store::VecStore;
use rockjoint_core::params::RunParams;
use rockjoint_core::specimen::assembly::{assemble, AssemblyReport};
use rockjoint_core::specimen::packing::{self, PackingReport};
use rockjoint_core::world::World;

/// A specimen ready for a test.
pub struct Specimen {
    pub world: World<VecStore>,
    pub packing: PackingReport,
    pub assembly: AssemblyReport,
    /// The packing came from the cache.
    pub cached: bool,
    pub store_bytes: usize,
}

/// Grid cells needed for the specimen plus `margin_m` of travel in every direction.
pub fn grid_cells(p: &RunParams, margin_m: f64) -> usize {
    let s = &p.specimen;
    let r_max = p.material.radius_max_m * s.radius_factor;
    // Cell side is at least 2 R_max (plus the skin); a smaller divisor is conservative.
    let cell = 2.0 * r_max;
    let nx = ((s.width_m + 2.0 * margin_m) / cell).ceil() as usize + 3;
    let ny = ((s.height_m + 2.0 * margin_m) / cell).ceil() as usize + 3;
    nx * ny
}

/// Builds the jointed specimen: the packing (from the cache when there), then assembly.
pub fn build_specimen(
    p: &RunParams,
    exec: &Rayon,
    cache: Option<&PackingCache>,
) -> anyhow::Result<Specimen> {
    p.validate().map_err(|e| crate::UsageError(e.to_string()))?;
    let n = packing::particle_count(p);
    // Room for the packing's neighbour list and the travel of a 10+ mm shear.
    let margin = p.loading.max_disp_m + 0.02;
    let store = VecStore::new(n + 1, grid_cells(p, margin));
    let store_bytes = store.bytes();
    let blank = packing::packing_constants(p)?;
    let mut world = World::new(store, blank);
    let (report, cached) = match cache.and_then(|c| c.load(p, &mut world).transpose()) {
        Some(Ok(report)) => (report, true),
        Some(Err(e)) => {
            eprintln!("warning: packing cache unusable ({e:#}); regenerating");
            (generate(p, &mut world, exec, cache)?, false)
        }
        None => (generate(p, &mut world, exec, cache)?, false),
    };
    let assembly = assemble(&mut world, p)?;
    Ok(Specimen {
        world,
        packing: report,
        assembly,
        cached,
        store_bytes,
    })
}

fn generate(
    p: &RunParams,
    world: &mut World<VecStore>,
    exec: &Rayon,
    cache: Option<&PackingCache>,
) -> anyhow::Result<PackingReport> {
    let report = packing::generate(world, p, exec)?;
    if let Some(c) = cache {
        if let Err(e) = c.store(p, world, &report) {
            eprintln!("warning: could not write the packing cache: {e:#}");
        }
    }
    Ok(report)
}
