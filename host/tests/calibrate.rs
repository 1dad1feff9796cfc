//! `rockjoint calibrate` at small scale: a small specimen, a uniaxial and a joint target,
//! a handful of evaluations. An interrupted calibration resumes to the same bytes as an
//! uninterrupted one, without redoing its finished simulations; the calibrated TOML gives
//! back the calibrated values through `--config`; bad targets files are refused with file,
//! line and field, and a directory of another calibration is refused.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_rockjoint");
const TMP: &str = env!("CARGO_TARGET_TMPDIR");

/// A 60 x 50 mm specimen (about 200 coarse discs) sheared 1.5 mm: a simulation takes a
/// second or two.
const SMALL: &str = "[specimen]\nwidth_m = 0.06\nheight_m = 0.05\nwavelength_m = 0.02\n\
[loading]\nmax_disp_m = 0.0015\n";

const TARGETS: &str = r#"[search]
packings = 2
validation_packings = 1
max_iterations = 3

[[parameter]]
name = "material.bond_tensile_strength_pa"
min = 10.0e6
max = 40.0e6

[[parameter]]
name = "material.joint_friction"
min = 0.15
max = 0.45

[[target]]
test = "uniaxial"
quantity = "ucs_mpa"
value = 60.0

[[target]]
test = "joint_shear"
angle_deg = 30.0
normal_stress_mpa = 2.0
quantity = "peak_mpa"
value = 3.0
mode = "climbing-gnawing"
"#;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(TMP).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn file(name: &str, text: &str) -> String {
    let p = Path::new(TMP).join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn command(targets: &str, config: &str, out: &Path) -> Command {
    let mut c = Command::new(BIN);
    c.args([
        "calibrate",
        "--targets",
        targets,
        "--config",
        config,
        "--out",
    ])
    .arg(out)
    .args(["--threads", "2"])
    .env("ROCKJOINT_CACHE", Path::new(TMP).join("calibrate-cache"));
    c
}

fn run(c: &mut Command) -> Output {
    c.output().expect("run rockjoint")
}

fn ok(c: &mut Command) -> String {
    let o = run(c);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{err}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn simulations(out: &Path) -> usize {
    std::fs::read_dir(out.join("simulations")).map_or(0, |d| {
        d.filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".json"))
        })
        .count()
    })
}

const RESULTS: [&str; 4] = [
    "calibration.json",
    "calibrated.toml",
    "targets.csv",
    "trace.csv",
];

#[test]
fn an_interrupted_calibration_resumes_to_the_same_result() {
    let (targets, config) = (
        file("cal-targets.toml", TARGETS),
        file("cal-small.toml", SMALL),
    );
    let whole = dir("cal-whole");
    let stdout = ok(&mut command(&targets, &config, &whole));
    assert!(stdout.contains("validation"), "{stdout}");
    let total = simulations(&whole);
    assert!(total > 6, "{total} simulations");

    // The same calibration, killed once some simulations are cached.
    let cut = dir("cal-cut");
    let mut child = command(&targets, &config, &cut)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while simulations(&cut) < 3 && started.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = simulations(&cut);
    assert!(
        before >= 3 && before < total,
        "killed after {before} of {total}"
    );
    assert!(
        !cut.join("calibration.json").exists(),
        "interrupted before the report"
    );
    let mut resumed = command(&targets, &config, &cut);
    let o = run(&mut resumed);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains(&format!("resuming ({before} simulations cached)")),
        "{err}"
    );
    assert_eq!(
        simulations(&cut),
        total,
        "nothing run twice, nothing missing"
    );
    for name in RESULTS {
        assert_eq!(
            std::fs::read(whole.join(name)).unwrap(),
            std::fs::read(cut.join(name)).unwrap(),
            "{name} differs between the whole and the resumed calibration"
        );
    }

    // The report: each target with its fit and validation rows; the trace; the plots.
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("calibration.json")).unwrap()).unwrap();
    assert_eq!(report["fit_seeds"], serde_json::json!([1, 2]));
    assert_eq!(report["validation_seeds"], serde_json::json!([3]));
    let stages = report["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 2, "intact, then joint");
    let trace = report["trace"].as_array().unwrap();
    assert!(trace.len() >= 4);
    let best = report["stages"][1]["best_objective"].as_f64().unwrap();
    let in_trace = trace
        .iter()
        .filter(|r| r["stage"] == "joint")
        .map(|r| r["objective"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best, in_trace);
    // Each evaluation's means: a joint evaluation measures the joint target (the second)
    // and not the uniaxial one; the last joint evaluation at the calibrated point gives
    // the fit statistics' mean.
    let joint_rows: Vec<_> = trace.iter().filter(|r| r["stage"] == "joint").collect();
    for r in &joint_rows {
        assert!(r["means"][0].is_null(), "{r}");
        assert!(r["means"][1].as_f64().unwrap() > 0.0, "{r}");
    }
    let fit_mean = report["targets"][1]["fit"]["mean"].as_f64().unwrap();
    let at_best = joint_rows
        .iter()
        .find(|r| r["objective"].as_f64() == Some(best))
        .unwrap();
    assert_eq!(at_best["means"][1].as_f64(), Some(fit_mean));
    let trace_csv = std::fs::read_to_string(whole.join("trace.csv")).unwrap();
    assert!(
        trace_csv
            .lines()
            .next()
            .unwrap()
            .ends_with(",mean: uniaxial ucs_mpa,mean: joint_shear 30 deg / 2 MPa peak_mpa"),
        "{trace_csv}"
    );
    // The validation packing's climbing index places the mode thresholds: one mode, so no
    // boundary moves (both kept), and one packing leaves none to check them on.
    let index = &report["targets"][1]["validation"]["climbing_indices"];
    assert!(index[0].as_f64().is_some_and(|c| c.is_finite()), "{index}");
    let m = &report["mode_thresholds"];
    assert_eq!(m["derived_on_seeds"], serde_json::json!([3]), "{m}");
    assert_eq!(m["checked_on_seeds"], serde_json::json!([]), "{m}");
    assert!(
        m["derived"]["gnawing"].is_null() && m["derived"]["climbing"].is_null(),
        "{m}"
    );
    assert_eq!(m["derived"]["thresholds"]["climbing_min_index"], 0.5, "{m}");
    assert!(stdout.contains("climbing from 0.500: kept"), "{stdout}");
    let csv = std::fs::read_to_string(whole.join("targets.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 2, "{csv}");
    for svg in ["targets.svg", "trace.svg"] {
        assert!(std::fs::read_to_string(whole.join(svg))
            .unwrap()
            .contains("<svg"));
    }
    // The joint target's panel: the laboratory value (not one of Table 2's cases: no
    // specimens), the fitting and validation packings with their means.
    let direct = std::fs::read_to_string(whole.join("direct.svg")).unwrap();
    let validation_mean = report["targets"][1]["validation"]["mean"].as_f64().unwrap();
    for text in [
        "30 deg / 2 MPa".to_string(),
        "target value".to_string(),
        format!("mean {fit_mean:.2} ("),
        format!("mean {validation_mean:.2} ("),
        "2 packings, sd".to_string(),
        "1 packing".to_string(),
    ] {
        assert!(direct.contains(&text), "{text} not in direct.svg");
    }

    // The calibrated TOML is a config: the base's keys and the calibrated values.
    let toml_text = std::fs::read_to_string(whole.join("calibrated.toml")).unwrap();
    let p = rockjoint_run::config::parse(&toml_text).unwrap();
    assert_eq!(p.specimen.width_m, 0.06, "the base config's own keys stay");
    assert_eq!(
        p.specimen.radius_factor,
        rockjoint_core::params::Resolution::Coarse.radius_factor(),
        "the resolution calibrated at"
    );
    for (i, name) in [
        "material.bond_tensile_strength_pa",
        "material.joint_friction",
    ]
    .iter()
    .enumerate()
    {
        let v = report["parameters"][i]["value"].as_f64().unwrap();
        assert_eq!(report["parameters"][i]["name"], *name);
        let got = rockjoint_run::calibration::parameters::field_value(&p, name).unwrap();
        assert_eq!(got.to_bits(), v.to_bits(), "{name}");
    }

    // Another calibration's directory is refused, and nothing in it changes.
    let other = file(
        "cal-other.toml",
        &TARGETS.replace("value = 3.0", "value = 3.5"),
    );
    let o = run(&mut command(&other, &config, &whole));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("holds a calibration of other targets"),
        "{err}"
    );
    assert_eq!(simulations(&whole), total);
}

#[test]
fn bad_targets_files_are_refused_with_file_line_and_field() {
    let config = file("cal-small-bad.toml", SMALL);
    for (name, text, expect) in [
        (
            "cal-bad-name.toml",
            TARGETS.replace("material.joint_friction", "material.joint_frictoin"),
            "line 12, field `name`: unknown parameter `material.joint_frictoin`",
        ),
        (
            "cal-bad-bounds.toml",
            TARGETS.replace("max = 40.0e6", "max = 1.0e6"),
            "line 9, field `max`: bounds reversed",
        ),
        (
            "cal-bad-condition.toml",
            TARGETS.replace("normal_stress_mpa = 2.0\n", ""),
            "line 21, field `normal_stress_mpa`: a joint_shear target needs the normal stress",
        ),
        (
            "cal-bad-key.toml",
            TARGETS.replace("value = 60.0", "value = 60.0\nunits = \"MPa\""),
            "line 20",
        ),
    ] {
        let targets = file(name, &text);
        let out = dir("cal-bad-out");
        let o = run(&mut command(&targets, &config, &out));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name) && err.contains(expect), "{name}: {err}");
        assert!(!out.exists(), "{name}: nothing written");
    }
}
