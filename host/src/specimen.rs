//! Specimens for the commands: the run library's, with its warnings (an unusable packing
//! cache) shown on stderr.

use rockjoint_core::params::RunParams;
use rockjoint_run::exec::Rayon;
use rockjoint_run::packing_cache::PackingCache;
use rockjoint_run::specimen::{self, Specimen};

fn warn(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

/// Builds the jointed specimen ([`specimen::build_specimen`]), showing its warnings.
pub fn build_specimen(
    p: &RunParams,
    exec: &Rayon,
    cache: Option<&PackingCache>,
) -> anyhow::Result<Specimen> {
    let spec = specimen::build_specimen(p, exec, cache)?;
    warn(&spec.warnings);
    Ok(spec)
}

/// Generates or checks the packing of every parameter set ([`specimen::warm_packings`]),
/// showing the warnings.
pub fn warm_packings<'a>(
    params: impl IntoIterator<Item = &'a RunParams>,
    exec: &Rayon,
    cache: &PackingCache,
) -> anyhow::Result<()> {
    warn(&specimen::warm_packings(params, exec, cache)?);
    Ok(())
}
