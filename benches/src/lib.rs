//! Shared set-up of the benches: a consolidated specimen ready to be stepped.

use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_run::exec::Rayon;
use rockjoint_run::packing_cache::PackingCache;
use rockjoint_run::specimen::{build_specimen, Specimen};

/// A 30 deg / 2 MPa specimen at `resolution`, consolidated for 2000 steps and sheared for
/// 500, so the bench measures a loaded, sliding joint. Packings are cached under
/// `target/bench-cache`.
pub fn loaded_specimen(resolution: Resolution, exec: &Rayon) -> (Specimen, RunParams) {
    let mut p = RunParams::at(resolution);
    p.specimen.angle_deg = 30.0;
    p.loading.normal_stress_pa = 2.0e6;
    let cache = PackingCache::new(
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/bench-cache"),
    );
    let mut spec = build_specimen(&p, exec, Some(&cache)).expect("specimen");
    spec.world.run(exec, 2000).expect("consolidation");
    let v = rockjoint_core::units::convert::length(
        p.loading.shear_velocity_m_s * spec.assembly.timestep_s,
    )
    .unwrap_or(0);
    spec.world.state.frame.shear_velocity = v;
    spec.world.run(exec, 500).expect("shear");
    (spec, p)
}
