//! The intact material's UCS over its direct tensile strength, for one or more
//! configurations: each packing's unconfined compression and direct tension (as
//! `rockjoint calibrate` runs them), the means, and the ratio of the means.
//!
//! `cargo run --release -p rockjoint-benches --example tensile_ratio -- PACKINGS RESOLUTION
//!  [CONFIG.toml | default]...` runs every (configuration, packing, test) side by side on
//! all cores. A sandstone's UCS / Brazilian strength is about 10-14
//! (`docs/calibration.md`); direct tension is some 0.7 of the Brazilian strength in
//! sedimentary rock (Perras & Diederichs 2014), so the ratio to the direct strength is
//! about 14-20.

use rayon::prelude::*;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_run::uniaxial_test::{run_uniaxial, Sense};

/// The calibration's unconfined settings (`rockjoint_run::calibration::targets`).
const PLATEN_VELOCITY_M_S: f64 = 0.05;
const MAX_STRAIN: f64 = 0.02;

fn main() {
    let mut args = std::env::args().skip(1);
    let packings: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(3);
    let factor = match args.next().as_deref() {
        None | Some("coarse") => Resolution::Coarse.radius_factor(),
        Some("medium") => Resolution::Medium.radius_factor(),
        Some("paper") => Resolution::Paper.radius_factor(),
        Some(f) => f
            .parse()
            .expect("RESOLUTION: coarse, medium, paper or a factor"),
    };
    let mut configs: Vec<(String, RunParams)> = args
        .map(|name| {
            let p = if name == "default" {
                RunParams::default()
            } else {
                rockjoint_run::config::load(std::path::Path::new(&name)).expect("config")
            };
            (name, p)
        })
        .collect();
    if configs.is_empty() {
        configs.push(("default".into(), RunParams::default()));
    }
    let jobs: Vec<(usize, u64, Sense, RunParams)> = configs
        .iter()
        .enumerate()
        .flat_map(|(k, (_, base))| {
            (1..=packings).flat_map(move |seed| {
                [Sense::Compression, Sense::Tension].map(|sense| {
                    let mut p = *base;
                    p.specimen.seed = seed;
                    p.specimen.radius_factor = factor;
                    (k, seed, sense, p)
                })
            })
        })
        .collect();
    let results: Vec<(usize, Sense, f64)> = jobs
        .par_iter()
        .map(|(k, seed, sense, p)| {
            match run_uniaxial(p, *sense, PLATEN_VELOCITY_M_S, MAX_STRAIN, None) {
                Ok(r) => {
                    eprintln!(
                        "{} seed {seed}: {sense:?} {:.2} MPa, E {:.2} GPa ({} tensile / {} \
                         shear cracks)",
                        configs[*k].0,
                        r.strength_mpa,
                        r.youngs_modulus_gpa,
                        r.cracks_tensile,
                        r.cracks_shear
                    );
                    (*k, *sense, r.strength_mpa)
                }
                Err(e) => {
                    eprintln!("{} seed {seed}: {sense:?} failed: {e}", configs[*k].0);
                    (*k, *sense, f64::NAN)
                }
            }
        })
        .collect();
    println!("{packings} packings, radius factor {factor:.4}");
    println!(
        "{:<40} {:>10} {:>10} {:>12}",
        "configuration", "UCS MPa", "sigma_t", "UCS/sigma_t"
    );
    for (k, (name, _)) in configs.iter().enumerate() {
        let mean = |s: Sense| {
            let v: Vec<f64> = results
                .iter()
                .filter(|r| r.0 == k && r.1 == s && r.2.is_finite())
                .map(|r| r.2)
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        let (ucs, st) = (mean(Sense::Compression), mean(Sense::Tension));
        println!("{name:<40} {ucs:>10.2} {st:>10.2} {:>12.2}", ucs / st);
    }
}
