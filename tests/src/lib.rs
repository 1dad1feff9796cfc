//! Helpers shared by the integration tests.

pub mod ground_truth;

use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_run::exec::Rayon;
use rockjoint_run::packing_cache::PackingCache;
use rockjoint_run::results::ShearResult;
use rockjoint_run::shear_test::direct::run_direct;
use rockjoint_run::specimen::build_specimen;
use std::path::PathBuf;

/// Coarse-resolution parameters with unbreakable bonds on a single-order sawtooth
/// (`angle_deg = 0` is planar): the verification setting of Patton's law.
pub fn verification_params(angle_deg: f64, normal_stress_mpa: f64, max_disp_mm: f64) -> RunParams {
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.angle_deg = angle_deg;
    p.specimen.secondary_teeth = 0;
    p.material.bonds_unbreakable = true;
    // The smooth joint of Table 4 (mu_j = 0.3), whose law the verification checks, on
    // the exact sawtooth (planes not averaged over the contact width, which would round
    // its crests and troughs).
    p.material.joint_friction = 0.3;
    p.material.joint_plane_window = 0.0;
    p.loading.normal_stress_pa = normal_stress_mpa * 1e6;
    p.loading.max_disp_m = max_disp_mm * 1e-3;
    p
}

/// The packing cache shared by the tests of one build (`target/tmp/packings`; the CLI
/// tests point `ROCKJOINT_CACHE` there too).
pub fn cache(tmp: &str) -> PackingCache {
    PackingCache::new(PathBuf::from(tmp).join("packings"))
}

/// Builds the specimen and runs a direct shear test on one thread.
pub fn direct_shear(p: &RunParams, tmp: &str) -> ShearResult {
    let exec = Rayon::new(1).expect("a one-thread pool can always be built");
    let mut spec = build_specimen(p, &exec, Some(&cache(tmp))).expect("specimen");
    run_direct(&mut spec, p, &exec, |_| {}).expect("direct shear")
}

/// `(shear disp mm, shear stress / normal stress, dilation mm)` per curve row.
pub fn ratios(r: &ShearResult, p: &RunParams) -> Vec<(f64, f64, f64)> {
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    r.curve
        .iter()
        .map(|c| {
            (
                mm(c.shear_disp),
                stress_pa(c.shear_force, w, t) / p.loading.normal_stress_pa,
                mm(c.normal_disp),
            )
        })
        .collect()
}

/// Least-squares slope of y on x.
pub fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}
