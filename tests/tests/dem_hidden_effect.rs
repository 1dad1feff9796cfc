//! The missing-effect workflow at the DEM level: "measurements" made by the DEM
//! with a micro-effect the model lacks (bond fatigue, parameters picked here), then
//! `compare --model dem` (the misfit grows with the cycles), `diagnose --model dem` (the
//! hidden effect is ranked first, its rate found by search) and `compare` with the effect
//! switched on at the fitted rate (the error falls by at least half).
//!
//! Coarse resolution, one specimen (30 deg / 2 MPa) of 80 x 60 mm (two primary
//! wavelengths: a quarter of the paper's 160 x 120 mm, so a quarter of its discs), N = 0..4
//! cycles at A = 0.5, tests sheared to 0.6 mm (past the peak at ~0.4 mm). The workflow does
//! not depend on the specimen's size; the fatigue's mark on it does not fade with it (the
//! hidden rate is recovered within 25 %, the error falls twentyfold), and with the fatigue's
//! loss forced to zero in the core the first assertion fails. Its own test binary, so it
//! does not share the cores with other tests.

use rockjoint_cli::compare::dem_scored;
use rockjoint_cli::dem_model::DemArgs;
use rockjoint_cli::diagnose::dem_report;
use rockjoint_cli::model_choice::ModelArgs;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_run::comparison::report;
use rockjoint_run::dem_model::{predict, Quiet, Test};
use rockjoint_run::measurements::Table;
use std::path::{Path, PathBuf};

const TMP: &str = env!("CARGO_TARGET_TMPDIR");
/// The fatigue the "laboratory" has and the model does not (rate hidden, threshold known).
const HIDDEN_THRESHOLD: f64 = 0.1;
const HIDDEN_RATE: f64 = 8.0;
const MAX_DISP_MM: f64 = 0.6;
/// The material of lab and model (`rockjoint_core::reference::material`, tested equal):
/// the one the fatigue parameters were chosen on. With the calibrated defaults, whose
/// joint smooths the teeth over ~4 contact radii, the same fatigue moves the peak after
/// 8 cycles by 0.08 MPa only.
const MATERIAL: &str = include_str!("../../data/targets/paper-start.toml");
const WIDTH_M: f64 = 0.08;
const HEIGHT_M: f64 = 0.06;
const CYCLES: [u32; 5] = [0, 1, 2, 3, 4];

fn dir() -> PathBuf {
    let d = Path::new(TMP).join("dem-hidden-effect");
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

fn args(measurements: &Path, config: &Path, effects: Option<&str>) -> ModelArgs {
    ModelArgs {
        measurements: measurements.to_path_buf(),
        effects: effects.map(str::to_string),
        model: Some(PathBuf::from("dem")),
        dem: DemArgs {
            resolution: Some("coarse".into()),
            config: Some(config.to_path_buf()),
            max_disp_mm: Some(MAX_DISP_MM),
            cache_dir: Some(Path::new(TMP).join("packings")),
            ..DemArgs::default()
        },
        ..ModelArgs::default()
    }
}

/// The laboratory: the DEM with the hidden fatigue, written as a strength table.
fn measurements() -> PathBuf {
    let mut p = RunParams {
        material: rockjoint_core::reference::material(),
        ..RunParams::at(Resolution::Coarse)
    };
    p.specimen.width_m = WIDTH_M;
    p.specimen.height_m = HEIGHT_M;
    p.loading.max_disp_m = MAX_DISP_MM * 1e-3;
    p.effects.bond_fatigue.enabled = true;
    p.effects.bond_fatigue.threshold = HIDDEN_THRESHOLD;
    p.effects.bond_fatigue.rate = HIDDEN_RATE;
    let tests: Vec<Test> = CYCLES
        .iter()
        .map(|&n| Test {
            angle_deg: 30.0,
            normal_stress_mpa: 2.0,
            amplitude: if n > 0 { 0.5 } else { 0.0 },
            cycles: n,
        })
        .collect();
    let cache = rockjoint_tests::cache(TMP);
    let out = predict(&[p], &tests, 0, Some(&cache), &Quiet).expect("lab runs");
    let mut csv = String::from(
        "test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa,residual_mpa\n",
    );
    for (t, o) in tests.iter().zip(&out[0]) {
        let o = o.as_ref().expect("a lab run completes");
        csv.push_str(&format!(
            "N{},30,2,{},{},{:.4},{:.4}\n",
            t.cycles, t.amplitude, t.cycles, o.peak_mpa, o.residual_mpa
        ));
    }
    let file = dir().join("lab.csv");
    std::fs::write(&file, csv).expect("write lab.csv");
    file
}

fn config(file: &str, rate: Option<&str>) -> PathBuf {
    let mut text = format!(
        "{MATERIAL}\n[specimen]\nwidth_m = {WIDTH_M}\nheight_m = {HEIGHT_M}\n\
         [effects.bond_fatigue]\nthreshold = {HIDDEN_THRESHOLD}\n"
    );
    if let Some(r) = rate {
        text.push_str(&format!("rate = {r}\n"));
    }
    let path = dir().join(file);
    std::fs::write(&path, text).expect("write config");
    path
}

#[test]
fn diagnose_finds_hidden_bond_fatigue_and_its_rate_halves_the_error() {
    let lab = measurements();
    let table = Table::read(&lab).expect("lab table");
    let base_config = config("base.toml", None);

    // 1. compare --model dem: the base DEM misses more the more cycles a test had.
    let base = report(
        dem_scored(&args(&lab, &base_config, None), &table).expect("base DEM"),
        &table,
    );
    let misfit: Vec<f64> = base.tests.iter().map(|t| t.residual_mpa).collect();
    assert!(
        misfit[4].abs() > 3.0 * misfit[0].abs().max(0.1),
        "misfit by cycles {misfit:?}"
    );
    let cycles = base
        .trends
        .iter()
        .find(|t| t.covariate == "cycles")
        .expect("cycles trend");
    assert!(
        cycles.slope_mpa_per_unit < -0.05,
        "the lab weakens with the cycles, the base DEM does not: {misfit:?}"
    );

    // 2. diagnose --model dem: bond fatigue first, significant, its rate near the hidden.
    let d = dem_report(&args(&lab, &base_config, None), &table).expect("diagnose");
    let first = &d.candidates[0];
    assert_eq!(first.effect, "bond_fatigue", "{}", d.verdict.explanation);
    assert_eq!(
        d.verdict.kind, "missing_effect",
        "{}",
        d.verdict.explanation
    );
    // Judged as the ROM is: each strength apart, against its floor, with its own rule.
    assert_eq!(d.verdict.effects, vec!["bond_fatigue".to_string()]);
    assert_eq!(d.quantities.len(), 2, "peak and residual strength");
    // Five tests at one condition leave no degrees of freedom for a reference fit: no
    // floor, said so, and the other rules decide.
    for q in &d.quantities {
        assert_eq!(q.noise.source, "unavailable", "{}", q.verdict.explanation);
        assert!(!q.noise.at_floor);
    }
    assert_eq!(d.decision.len(), 6, "{:?}", d.decision);
    let fitted = first.fitted.as_ref().expect("fitted rate");
    assert!(
        fitted.value > HIDDEN_RATE / 4.0 && fitted.value < HIDDEN_RATE * 4.0,
        "rate {} for a hidden {HIDDEN_RATE}",
        fitted.value
    );

    // 3. compare with the effect on at the fitted rate: the error at least halves.
    let fitted_config = config("fitted.toml", Some(&fitted.label));
    let with = report(
        dem_scored(&args(&lab, &fitted_config, Some("bond_fatigue")), &table)
            .expect("DEM with fatigue"),
        &table,
    );
    eprintln!(
        "misfit by cycles {misfit:?}; fitted rate {} (hidden {HIDDEN_RATE}); RMSE {:.4} -> {:.4} MPa",
        fitted.label, base.rmse_mpa, with.rmse_mpa
    );
    assert!(
        with.rmse_mpa <= 0.5 * base.rmse_mpa,
        "RMSE {} with fatigue (rate {}) vs {} without",
        with.rmse_mpa,
        fitted.label,
        base.rmse_mpa
    );
}
