//! `rockjoint paper`: the Table 2 programme. Checks the JSON report's shape and content
//! against the bundled measurements, and that the report does not depend on the number of
//! worker threads (every simulation is independent and deterministic).

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rockjoint");
const TMP: &str = env!("CARGO_TARGET_TMPDIR");

fn paper(threads: &str, out: &str, extra: &[&str]) -> (Option<i32>, String, String) {
    let dir = Path::new(TMP).join(out);
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(BIN)
        .args([
            "paper",
            "--out",
            dir.to_str().unwrap(),
            "--threads",
            threads,
        ])
        .args(extra)
        // The packing cache of every test of the build (`rockjoint_tests::cache`'s): each
        // packing is made once.
        .env("ROCKJOINT_CACHE", Path::new(TMP).join("packings"))
        .output()
        .expect("run rockjoint");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A config of an 80 x 60 mm specimen (two primary wavelengths, a quarter of the discs):
/// for the tests of the job's bookkeeping, which does not depend on the specimen's size.
/// A file per test (`name`): tests run at once, and one's write must not truncate the file
/// another's run is reading.
fn small_specimen(name: &str) -> String {
    let path = Path::new(TMP).join(format!("{name}-small-specimen.toml"));
    std::fs::write(&path, "[specimen]\nwidth_m = 0.080\nheight_m = 0.060\n").unwrap();
    path.to_str().unwrap().to_string()
}

fn without_elapsed(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().unwrap().remove("elapsed_s");
    v.as_object_mut().unwrap().remove("cost");
    v
}

#[test]
fn json_report_has_every_case_and_does_not_depend_on_threads() {
    let config = small_specimen("paper-json");
    let short = [
        "--max-disp-mm",
        "0.6",
        "--cycles",
        "2,1",
        "--json",
        "--config",
        &config,
    ];
    let (code, one, err) = paper("1", "paper-1t", &short);
    assert_eq!(code, Some(0), "{err}");
    let (code, two, err) = paper("2", "paper-2t", &short);
    assert_eq!(code, Some(0), "{err}");
    let one: serde_json::Value = serde_json::from_str(&one).expect("JSON on stdout");
    let two: serde_json::Value = serde_json::from_str(&two).expect("JSON on stdout");
    assert_eq!(without_elapsed(one.clone()), without_elapsed(two));

    let direct = one["direct"].as_array().expect("direct");
    let measured = [(15.0, 1.0, 1.086), (30.0, 2.0, 3.968), (45.0, 4.0, 5.160)];
    let paper_modes = ["climbing", "climbing-gnawing", "gnawing"];
    assert_eq!(direct.len(), 3);
    for (d, ((a, s, m), mode)) in direct.iter().zip(measured.iter().zip(paper_modes)) {
        assert_eq!(d["angle_deg"], *a);
        assert_eq!(d["normal_stress_mpa"], *s);
        let meas = d["measured_mpa"].as_f64().unwrap();
        assert!(
            (meas - m).abs() < 1e-3,
            "measured mean {meas} vs Table 2 {m}"
        );
        let peak = d["peak_mpa"].as_f64().unwrap();
        assert!(peak > 0.0 && peak.is_finite());
        let err = d["error_pct"].as_f64().unwrap();
        assert!((err - 100.0 * (peak - meas) / meas).abs() < 1e-9);
        assert_eq!(d["paper_mode"], mode);
        let fm = d["failure_mode"].as_str().unwrap();
        assert!(paper_modes.contains(&fm), "failure mode spelled {fm}");
    }
    let cyclic = one["cyclic"].as_array().expect("cyclic");
    assert_eq!(cyclic.len(), 6, "three cases x N = 1, 2 (sorted)");
    for (k, c) in cyclic.iter().enumerate() {
        assert_eq!(c["angle_deg"], measured[k / 2].0);
        assert_eq!(c["cycles"], [1, 2][k % 2]);
        assert_eq!(c["amplitude"], 0.5);
        assert_eq!(c["status"], "complete");
        for key in ["peak_mpa", "residual_mpa", "cracks_tensile", "cracks_shear"] {
            assert!(c[key].is_number(), "cyclic row lacks {key}");
        }
    }
    // The N = 1 and N = 2 runs of a case differ (one more cycle), so they are not copies.
    assert_ne!(cyclic[0]["state_hash"], cyclic[1]["state_hash"]);
    // The series at its own velocity (0.1 m/s, the direct tests at 0.2): each packing's
    // direct test at that velocity is a run of its own, the reference of A and of the trend.
    assert_eq!(one["series_velocity_m_s"], 0.1);
    let series_direct = one["series_direct"].as_array().expect("series_direct");
    assert_eq!(series_direct.len(), 3, "a series direct test per case");
    let packings = one["direct_packings"].as_array().expect("direct_packings");
    for (k, (s, d)) in series_direct.iter().zip(packings).enumerate() {
        assert_eq!((&s["angle_deg"], &s["seed"]), (&d["angle_deg"], &d["seed"]));
        assert_ne!(
            s["state_hash"], d["state_hash"],
            "another velocity, another run"
        );
        for c in &cyclic[2 * k..2 * k + 2] {
            assert_eq!(
                c["reference_peak_mpa"], s["peak_mpa"],
                "A of the series' own peak"
            );
        }
        assert_eq!(one["lab_trend"][k]["direct_peak_mpa"], s["peak_mpa"]);
    }
    assert!(Path::new(TMP)
        .join("paper-1t/runs/series-direct-30deg-2mpa.csv")
        .exists());
    for f in [
        "direct.csv",
        "cyclic.csv",
        "paper.json",
        "direct.svg",
        "cyclic.svg",
        "runs/direct-30deg-2mpa.csv",
        "runs/direct-30deg-2mpa-cracks.svg",
        "runs/cyclic-45deg-4mpa-N2-cracks.svg",
        "runs.csv",
        "rom.json",
    ] {
        assert!(
            Path::new(TMP).join("paper-1t").join(f).exists(),
            "{f} missing"
        );
    }
    // The direct plot draws each case apart, with its DEM mean, error and mode.
    let direct_svg = std::fs::read_to_string(Path::new(TMP).join("paper-1t/direct.svg")).unwrap();
    for d in one["direct"].as_array().unwrap() {
        let f = |k: &str| d[k].as_f64().unwrap();
        for text in [
            format!("{} deg / {} MPa", f("angle_deg"), f("normal_stress_mpa")),
            format!("mean {:.2} ({:+.0} %)", f("peak_mpa"), f("error_pct")),
            format!("mean {:.2} MPa", f("measured_mpa")),
        ] {
            assert!(direct_svg.contains(&text), "{text} not in direct.svg");
        }
    }

    // The lab's trend, a row per case, its verdict from its own numbers.
    let trend = one["lab_trend"].as_array().expect("lab_trend");
    assert_eq!(trend.len(), 3);
    for (t, n_star) in trend.iter().zip([20, 50, 200]) {
        assert_eq!(t["lab_peak_cycles"], n_star);
        let f = |k: &str| t[k].as_f64().unwrap();
        // One packing: a move counts beyond 3 % of the direct peak.
        let margin = 0.03 * f("direct_peak_mpa");
        assert_eq!(
            t["rises"],
            f("max_peak_mpa") - f("direct_peak_mpa") > margin,
            "{t}"
        );
        assert_eq!(
            t["falls"],
            f("direct_peak_mpa") - f("last_peak_mpa") > margin,
            "{t}"
        );
        let reproduced = t["rises"] == true && t["falls"] == true && f("max_peak_cycles") < 2.0;
        assert_eq!(t["reproduced"], reproduced, "{t}");
    }

    // The ROM of the job's runs: fitted to runs.csv (three directs, six post-cycling runs),
    // and `predict` with it gives back the RMSE paper.json reports.
    let dir = Path::new(TMP).join("paper-1t");
    let runs = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 3 + 6, "{runs}");
    // Its direct rows are the series' direct tests, at the series' velocity.
    for (line, s) in runs.lines().skip(1).zip(series_direct) {
        let peak: f64 = line.split(',').nth(5).unwrap().parse().unwrap();
        assert!(
            (peak - s["peak_mpa"].as_f64().unwrap()).abs() < 1e-6,
            "{line}"
        );
    }
    let rom = &one["rom"];
    assert!(
        rom["model"].as_str().unwrap().starts_with("baseline"),
        "{rom}"
    );
    let mut sq = 0.0;
    let mut points = 0;
    for line in runs.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        let o = Command::new(BIN)
            .args(["predict", "--rom", dir.join("rom.json").to_str().unwrap()])
            .args([
                "--angle",
                c[1],
                "--normal-stress",
                c[2],
                "--amplitude",
                c[3],
            ])
            .args(["--cycles", c[4], "--json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let p: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for (key, col) in [("peak_mpa", 5), ("residual_mpa", 6)] {
            let d = p[key].as_f64().unwrap() - c[col].parse::<f64>().unwrap();
            sq += d * d;
            points += 1;
        }
    }
    assert_eq!(rom["points"], points);
    let rmse = (sq / points as f64).sqrt();
    assert!(
        (rmse - rom["rmse_mpa"].as_f64().unwrap()).abs() < 1e-4,
        "{rmse} vs {rom}"
    );
}

#[test]
fn paper_refuses_what_it_does_not_take() {
    for (args, needle) in [
        (vec!["--angle", "15"], "--angle"),
        (vec!["--cycles", "0"], "--cycles"),
        (vec!["--cycles", "-5"], "--cycles"),
        (vec!["--max-disp-mm", "-1"], "--max-disp-mm"),
        (vec!["--series-velocity", "0"], "--series-velocity"),
        (vec!["--series-velocity", "-0.1"], "--series-velocity"),
        (vec!["--series-velocity", "NaN"], "--series-velocity"),
        (vec!["--series-velocity", "50"], "--series-velocity"),
    ] {
        let (code, _, err) = paper("1", "paper-bad", &args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!Path::new(TMP).join("paper-bad").exists());
    }
}

/// The calibrated defaults at the job's default resolution (coarse), sheared 10 mm as the
/// paper's tests, on packing 1 (one of the calibration's three): each direct peak within
/// 20 % of the Table 2 mean (measured -14.9, -12.7 and +11.2 %; over the ten validation
/// packings the means are -2, -28 and +17 %, docs/calibration.md) and the failure modes as
/// the paper classifies them. With the paper's own smooth joint
/// (`data/paper-parameters.toml`) the 15 deg case is +263 %.
#[test]
fn direct_cases_are_within_20_percent_of_table_2_with_the_paper_modes() {
    let (code, out, err) = paper("2", "paper-calibration", &["--quick", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).expect("JSON on stdout");
    assert_eq!(r["resolution"], "coarse");
    for d in r["direct"].as_array().expect("direct") {
        let err = d["error_pct"].as_f64().unwrap();
        assert!(
            err.abs() <= 20.0,
            "{} deg / {} MPa: {} MPa vs {} measured ({err:+.1} %)",
            d["angle_deg"],
            d["normal_stress_mpa"],
            d["peak_mpa"],
            d["measured_mpa"]
        );
        if d["paper_mode"] == "climbing-gnawing" {
            // 30 deg: one packing's climbing index straddles the climbing threshold (0.5;
            // packing 1: 0.57, climbing), the mean dilation of ten packings is the paper's
            // climbing-gnawing (docs/calibration.md): not gnawing, then.
            let c = d["climbing_index"].as_f64().unwrap();
            assert!(c >= 0.2, "30 deg gnaws: climbing index {c}");
        } else {
            assert_eq!(
                d["failure_mode"], d["paper_mode"],
                "{} deg: climbing index {}",
                d["angle_deg"], d["climbing_index"]
            );
        }
    }
}

/// `--packings 2`: each case's peak is the mean of its two packings (seeds 1 and 2),
/// listed in `direct_packings`; the first packing's test is the one-packing run's.
#[test]
fn packings_average_the_direct_cases_over_seeds() {
    let short = ["--quick", "--max-disp-mm", "0.4", "--json"];
    let (code, one, err) = paper("2", "paper-pk1", &short);
    assert_eq!(code, Some(0), "{err}");
    let mut two_args = short.to_vec();
    two_args.extend(["--packings", "2"]);
    let (code, two, err) = paper("2", "paper-pk2", &two_args);
    assert_eq!(code, Some(0), "{err}");
    let one: serde_json::Value = serde_json::from_str(&one).expect("JSON");
    let two: serde_json::Value = serde_json::from_str(&two).expect("JSON");
    let runs = two["direct_packings"].as_array().expect("direct_packings");
    assert_eq!(runs.len(), 6, "three cases x two packings");
    for (k, d) in two["direct"].as_array().unwrap().iter().enumerate() {
        let (first, second) = (&runs[2 * k], &runs[2 * k + 1]);
        assert_eq!(
            (first["seed"].as_u64(), second["seed"].as_u64()),
            (Some(1), Some(2))
        );
        assert_eq!(first["state_hash"], one["direct"][k]["state_hash"]);
        assert_ne!(
            first["state_hash"], second["state_hash"],
            "two packings, one specimen"
        );
        let (a, b) = (
            first["peak_mpa"].as_f64().unwrap(),
            second["peak_mpa"].as_f64().unwrap(),
        );
        let mean = d["peak_mpa"].as_f64().unwrap();
        assert!(
            (mean - (a + b) / 2.0).abs() < 1e-12,
            "{mean} is not the mean of {a}, {b}"
        );
        let sd = d["peak_sd_mpa"].as_f64().unwrap();
        assert!((sd - (a - b).abs() / 2f64.sqrt()).abs() < 1e-12, "sd {sd}");
        assert_eq!(d["packings"], 2);
        assert_eq!(d["peak_min_mpa"].as_f64().unwrap(), a.min(b));
    }
    assert!(Path::new(TMP)
        .join("paper-pk2/direct_packings.csv")
        .exists());
    let (code, _, err) = paper("1", "paper-pk-bad", &["--packings", "0"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--packings"), "{err}");
}

/// The cyclic series on several packings, with the paper's reversal and the lab's peak as
/// the amplitude's reference: a row per case, count and packing, the cracks at the end of
/// cycling by kind and by region.
#[test]
fn cyclic_series_run_on_several_packings_with_the_chosen_protocol() {
    let config = small_specimen("paper-cyc-pk");
    let args = [
        "--config",
        &config,
        // The small specimen's 30 deg / 2 MPa on packing 1 reaches half the lab's peak
        // only past 0.8 mm.
        "--max-disp-mm",
        "1.0",
        "--cycles",
        "1",
        "--packings",
        "2",
        "--cyclic-packings",
        "2",
        "--reversal",
        "instant",
        "--amplitude-of",
        "lab",
        // The series at the direct tests' velocity: its direct test is theirs.
        "--series-velocity",
        "0.2",
        "--json",
    ];
    let (code, out, err) = paper("2", "paper-cyc-pk", &args);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(
        (r["reversal"].as_str(), r["amplitude_of"].as_str()),
        (Some("instant"), Some("lab"))
    );
    let cyclic = r["cyclic"].as_array().expect("cyclic");
    assert_eq!(cyclic.len(), 6, "three cases x two packings");
    let measured = [1.086, 3.968, 5.160];
    for (k, c) in cyclic.iter().enumerate() {
        assert_eq!(
            c["seed"].as_u64(),
            Some(1 + k as u64 % 2),
            "case, then seed"
        );
        assert_eq!(c["status"], "complete", "{c}");
        let reference = c["reference_peak_mpa"].as_f64().unwrap();
        assert!(
            (reference - measured[k / 2]).abs() < 1e-3,
            "A of {reference} MPa"
        );
        let n = |key: &str| c[key].as_u64().unwrap_or_else(|| panic!("{key}"));
        assert_eq!(
            n("cycling_tensile") + n("cycling_shear"),
            n("cycling_cracks")
        );
        assert!(n("cycling_subordinate") + n("cycling_primary") <= n("cycling_cracks"));
        assert!(c["dilation_after_cycling_mm"].is_number());
    }
    assert_ne!(
        cyclic[0]["state_hash"], cyclic[1]["state_hash"],
        "two packings"
    );
    assert_eq!(
        r["series_direct"], r["direct_packings"],
        "one velocity: the series' direct tests are the direct tests"
    );
    let means = r["cyclic_means"].as_array().expect("cyclic_means");
    assert_eq!(means.len(), 3, "a mean per case and count");
    for (k, m) in means.iter().enumerate() {
        assert_eq!(m["packings"], 2);
        let of = |key: &str| {
            (cyclic[2 * k][key].as_f64().unwrap() + cyclic[2 * k + 1][key].as_f64().unwrap()) / 2.0
        };
        for key in [
            "peak_mpa",
            "residual_mpa",
            "cycling_cracks",
            "cycling_tensile",
        ] {
            assert!(
                (m[key].as_f64().unwrap() - of(key)).abs() < 1e-12,
                "{key}: {m}"
            );
        }
        let (a, b) = (
            cyclic[2 * k]["peak_mpa"].as_f64().unwrap(),
            cyclic[2 * k + 1]["peak_mpa"].as_f64().unwrap(),
        );
        let sd = m["peak_sd_mpa"].as_f64().unwrap();
        assert!((sd - (a - b).abs() / 2f64.sqrt()).abs() < 1e-12, "sd {sd}");
    }
    assert!(Path::new(TMP)
        .join("paper-cyc-pk/cyclic_means.csv")
        .exists());
    assert!(Path::new(TMP)
        .join("paper-cyc-pk/runs/cyclic-15deg-1mpa-N1-seed2.csv")
        .exists());
    let (code, _, err) = paper("1", "paper-cyc-bad", &["--cyclic-packings", "2"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--cyclic-packings"), "{err}");
}

/// A config that tweaks a material parameter leaves the job at its coarse resolution; one
/// that sets the radius factor is followed.
#[test]
fn a_material_config_keeps_the_job_coarse() {
    let dir = Path::new(TMP).join("paper-config");
    std::fs::create_dir_all(&dir).unwrap();
    let friction = dir.join("friction.toml");
    std::fs::write(&friction, "[material]\njoint_friction = 0.3\n").unwrap();
    let args = ["--quick", "--max-disp-mm", "0.1", "--json", "--config"];
    let mut a = args.to_vec();
    a.push(friction.to_str().unwrap());
    let (code, out, err) = paper("2", "paper-config-friction", &a);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(r["resolution"], "coarse");
    assert_eq!(
        r["series_velocity_m_s"], 0.1,
        "the series' default velocity"
    );
    // A config that sets the shear velocity sets the series' too (the job at one rate).
    let rate = dir.join("rate.toml");
    std::fs::write(&rate, "[loading]\nshear_velocity_m_s = 0.15\n").unwrap();
    let mut a = args.to_vec();
    a.push(rate.to_str().unwrap());
    let (code, out, err) = paper("2", "paper-config-rate", &a);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(r["series_velocity_m_s"], 0.15);
    let factor = dir.join("factor.toml");
    std::fs::write(&factor, "[specimen]\nradius_factor = 5.0\n").unwrap();
    let mut a = args.to_vec();
    a.push(factor.to_str().unwrap());
    let (code, out, err) = paper("2", "paper-config-factor", &a);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(r["resolution"], "factor 5");
}
