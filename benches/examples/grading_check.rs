//! Checks a graded specimen against a uniform one at its band's disc size: the intact
//! block's Young's modulus and UCS (unconfined compression, as `rockjoint calibrate`
//! runs it) on each packing, and their means. (The tensile strength and its ratio to the
//! UCS: the `tensile_ratio` example.)
//!
//! `cargo run --release -p rockjoint-benches --example grading_check -- [PACKINGS] [BAND]
//!  [CONFIG]` (defaults: 5 packings, band `medium`, the calibrated defaults at coarse
//! resolution with the band's other settings from `CONFIG` if given). Runs the packings side by side on all
//! cores; prints one row per packing and specimen, then the means and the graded over
//! uniform ratios. The direct cases of the same comparison run as a sweep
//! (`data/plans/grading-direct.toml`).

use rayon::prelude::*;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_run::uniaxial_test::{run_uniaxial, Sense};

/// The calibration's uniaxial settings (`rockjoint_run::calibration::targets`): quasi-static
/// for the coarse block, to 2 % strain at most.
const PLATEN_VELOCITY_M_S: f64 = 0.05;
const MAX_STRAIN: f64 = 0.02;

fn main() {
    let mut args = std::env::args().skip(1);
    let packings: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let band = match args.next().as_deref() {
        None | Some("medium") => Resolution::Medium.radius_factor(),
        Some("paper") => Resolution::Paper.radius_factor(),
        Some(f) => f.parse().expect("BAND: medium, paper or a radius factor"),
    };
    let mut base = match args.next() {
        Some(path) => rockjoint_run::config::load(std::path::Path::new(&path)).expect("config"),
        None => RunParams::default(),
    };
    base.specimen.radius_factor = Resolution::Coarse.radius_factor();
    let uniform = {
        let mut p = base;
        p.specimen.radius_factor = band;
        p.specimen.band_radius_factor = 0.0;
        p
    };
    let graded = {
        let mut p = base;
        p.specimen.band_radius_factor = band;
        p
    };
    let jobs: Vec<(&str, u64, RunParams)> = (1..=packings)
        .flat_map(|seed| {
            [("uniform", uniform), ("graded", graded)].map(|(name, mut p)| {
                p.specimen.seed = seed;
                (name, seed, p)
            })
        })
        .collect();
    let results: Vec<_> = jobs
        .par_iter()
        .map(|(name, seed, p)| {
            let clock = std::time::Instant::now();
            let r = run_uniaxial(p, Sense::Compression, PLATEN_VELOCITY_M_S, MAX_STRAIN, None)
                .expect("run");
            let s = clock.elapsed().as_secs_f64();
            println!(
                "{name:<8} seed {seed:>2}: UCS {:7.2} MPa, E {:6.2} GPa, {} steps, {s:.0} s",
                r.strength_mpa, r.youngs_modulus_gpa, r.steps
            );
            (*name, r.strength_mpa, r.youngs_modulus_gpa)
        })
        .collect();
    let mean = |name: &str, f: &dyn Fn(&(&str, f64, f64)) -> f64| {
        let v: Vec<f64> = results
            .iter()
            .filter(|r| r.0 == name)
            .map(f)
            .filter(|v| v.is_finite())
            .collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() as f64 - 1.0)).sqrt();
        (m, sd)
    };
    println!("band radius factor {band:.4}, {packings} packings");
    for (label, f) in [
        ("UCS (MPa)", &|r: &(&str, f64, f64)| r.1),
        ("E (GPa)", &|r: &(&str, f64, f64)| r.2),
    ] as [(&str, &dyn Fn(&(&str, f64, f64)) -> f64); 2]
    {
        let (u, su) = mean("uniform", f);
        let (g, sg) = mean("graded", f);
        println!(
            "{label:<10} uniform {u:7.2} sd {su:.2}   graded {g:7.2} sd {sg:.2}   graded / uniform {:.3}",
            g / u
        );
    }
}
