//! Building the jointed specimen of a test: the packing (generated, or read from the
//! [`PackingCache`]), then assembly (bonds, the smooth joint, the shear box).

use crate::error::{InputError, RunError};
use crate::exec::Rayon;
use crate::packing_cache::PackingCache;
use crate::store::VecStore;
use rockjoint_core::params::{RunParams, ValidParams};
use rockjoint_core::specimen::assembly::{assemble, AssemblyReport};
use rockjoint_core::specimen::packing::{self, PackingReport};
use rockjoint_core::world::World;

/// A specimen ready for a test.
#[derive(Clone)]
pub struct Specimen {
    pub world: World<VecStore>,
    pub packing: PackingReport,
    pub assembly: AssemblyReport,
    /// The packing came from the cache.
    pub cached: bool,
    pub store_bytes: usize,
    /// What went wrong with the packing cache (the packing was then generated): for the
    /// caller to show; the specimen is the same either way.
    pub warnings: Vec<String>,
}

/// Builds the jointed specimen: the packing (from the cache when there), then assembly.
pub fn build_specimen(
    p: &RunParams,
    exec: &Rayon,
    cache: Option<&PackingCache>,
) -> Result<Specimen, RunError> {
    let p = &p.checked().map_err(|e| InputError(e.to_string()))?;
    let n = packing::particle_count(p);
    let store = VecStore::new(n + 1, rockjoint_core::specimen::assembly::grid_cells(p));
    let store_bytes = store.bytes();
    let blank = packing::packing_constants(p)?;
    let mut world = World::new(store, blank);
    let mut warnings = vec![];
    let (report, cached) = match cache.and_then(|c| c.load(p, &mut world).transpose()) {
        Some(Ok(report)) => (report, true),
        Some(Err(e)) => {
            warnings.push(format!("packing cache unusable ({e}); regenerating"));
            (generate(p, &mut world, exec, cache, &mut warnings)?, false)
        }
        None => (generate(p, &mut world, exec, cache, &mut warnings)?, false),
    };
    let assembly = assemble(&mut world, p)?;
    Ok(Specimen {
        world,
        packing: report,
        assembly,
        cached,
        store_bytes,
        warnings,
    })
}

fn generate(
    p: &ValidParams,
    world: &mut World<VecStore>,
    exec: &Rayon,
    cache: Option<&PackingCache>,
    warnings: &mut Vec<String>,
) -> Result<PackingReport, RunError> {
    let report = packing::generate(world, p, exec)?;
    if let Some(c) = cache {
        if let Err(e) = c.store(p, world, &report) {
            warnings.push(format!("could not write the packing cache: {e}"));
        }
    }
    Ok(report)
}

/// Generates (or checks in the cache) the packing of every parameter set, one at a time
/// and each in parallel inside: runs that share a packing then read it from the cache
/// instead of generating it side by side. Returns the cache's warnings.
pub fn warm_packings<'a>(
    params: impl IntoIterator<Item = &'a RunParams>,
    exec: &Rayon,
    cache: &PackingCache,
) -> Result<Vec<String>, RunError> {
    let mut seen = std::collections::BTreeSet::new();
    let mut warnings = vec![];
    for p in params {
        if seen.insert(crate::packing_cache::key(p)) {
            warnings.extend(
                exec.install(|| build_specimen(p, exec, Some(cache)))?
                    .warnings,
            );
        }
    }
    Ok(warnings)
}
