//! The model-vs-measurement commands end to end: effects, compare, diagnose, ledger, fit,
//! predict, on the bundled Table 2 and on generated tables; bad input exits 2 naming the
//! file, line and column.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rockjoint");
const TMP: &str = env!("CARGO_TARGET_TMPDIR");
const TABLE2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/paper_table2.csv");

fn rockjoint(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("run rockjoint")
}

fn ok(args: &[&str]) -> String {
    let out = rockjoint(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

fn fails_with(args: &[&str], needle: &str) {
    let out = rockjoint(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: `{needle}` not in: {err}");
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(TMP).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).expect("valid JSON")
}

#[test]
fn effects_lists_the_catalogue() {
    let out = ok(&["effects"]);
    for name in [
        "asperity_degradation",
        "abrasion_hardening",
        "amplitude_sensitivity",
        "normal_stress_sensitivity",
        "shear_through",
        "unevenness",
        "cohesion",
    ] {
        assert!(out.contains(&format!("\n{name}\n")), "{name} missing");
    }
    assert!(out.contains("mechanism:") && out.contains("signature:"));
}

#[test]
fn table2_shear_through_is_found_and_the_ledger_shows_the_error_falling() {
    let dir = scratch("wf-table2");
    let data = dir.join("table2.csv");
    std::fs::copy(TABLE2, &data).unwrap();
    let d = data.to_str().unwrap();

    let base = json(&ok(&["compare", "--measurements", d, "--json"]));
    assert_eq!(base["rows"], 15);
    assert_eq!(base["model_source"], "calibrated");
    assert_eq!(base["worst"].as_array().unwrap().len(), 5);
    assert_eq!(base["text_columns"][0], "mode");

    let diag = json(&ok(&["diagnose", "--measurements", d, "--json"]));
    assert_eq!(diag["verdict"]["kind"], "missing_effect");
    assert_eq!(diag["verdict"]["effect"], "shear_through");
    assert_eq!(diag["candidates"][0]["effect"], "shear_through");
    assert_eq!(diag["model"]["effects"].as_array().unwrap().len(), 0);
    // The JSON shape of `diagnose --json`: model, candidates (sorted by delta_ic), verdict.
    assert!(diag["model"]["rmse_mpa"].as_f64().unwrap() > 0.0);
    assert!(diag["verdict"]["covariate"].is_null());
    let cands = diag["candidates"].as_array().unwrap();
    assert!(cands.len() >= 4);
    for pair in cands.windows(2) {
        assert!(pair[0]["delta_ic"].as_f64() <= pair[1]["delta_ic"].as_f64());
    }
    for c in cands {
        for key in [
            "effect",
            "rmse_mpa",
            "cv_rmse_mpa",
            "delta_ic",
            "significant",
        ] {
            assert!(!c[key].is_null(), "candidate without {key}: {c}");
        }
    }
    let c0 = &diag["candidates"][0];
    assert!(c0["significant"].as_bool().unwrap());
    assert!(c0["delta_ic"].as_f64().unwrap() < -10.0);
    // Table 2 has five specimens per condition: the replicates set the noise floor
    // (Table 2's own scatter, 4-7 % of the mean), and its peaks are far above it.
    let peak = &diag["quantities"][0];
    assert_eq!(peak["quantity"], "peak");
    assert_eq!(peak["noise"]["source"], "replicates");
    let scatter = peak["noise"]["scatter_pct"].as_f64().unwrap();
    assert!((3.0..8.0).contains(&scatter), "{scatter}");
    assert_eq!(peak["noise"]["at_floor"], false);
    assert_eq!(diag["verdict"]["quantity"], "peak");
    assert_eq!(diag["verdict"]["rule"], "effect");
    assert_eq!(
        diag["quantities"].as_array().unwrap().len(),
        1,
        "no residual data"
    );
    // `mode` labels the three conditions: no column term, said so.
    assert!(diag["columns_skipped"][0]
        .as_str()
        .unwrap()
        .contains("`mode`"));
    assert!(diag["decision"].as_array().unwrap().len() >= 3);
    // A scatter the user gives is used as given; a wild one puts the misfit at the floor.
    let given = json(&ok(&[
        "diagnose",
        "--measurements",
        d,
        "--noise-pct",
        "6",
        "--json",
    ]));
    assert_eq!(given["quantities"][0]["noise"]["source"], "given");
    assert_eq!(given["quantities"][0]["noise"]["scatter_pct"], 6.0);
    let wild = json(&ok(&[
        "diagnose",
        "--measurements",
        d,
        "--noise-pct",
        "90",
        "--json",
    ]));
    // The text output ends with the command to type next; weak evidence adds nothing.
    let text = ok(&["diagnose", "--measurements", d]);
    assert!(
        text.contains(&format!(
            "next: rockjoint compare --measurements {d} --effects shear_through"
        )),
        "{text}"
    );
    let text = ok(&["diagnose", "--measurements", d, "--noise-pct", "90"]);
    assert!(!text.contains("next: "), "{text}");
    // The effect that passes is only pointed to; with a scatter above the misfit no
    // number of rows like these would settle it, and the verdict says so.
    assert_eq!(wild["verdict"]["kind"], "weak_evidence");
    assert_eq!(wild["verdict"]["rule"], "noise_floor");
    assert_eq!(wild["verdict"]["effect"], "shear_through");
    assert!(wild["verdict"]["rows_to_settle"].is_null());
    assert!(wild["verdict"]["explanation"]
        .as_str()
        .unwrap()
        .contains("No count of rows"));
    // A scatter a little below the misfit: the rows that would settle it are counted.
    let near = json(&ok(&[
        "diagnose",
        "--measurements",
        d,
        "--noise-pct",
        "40",
        "--json",
    ]));
    assert_eq!(
        near["verdict"]["kind"], "weak_evidence",
        "{}",
        near["verdict"]
    );
    let settle = near["verdict"]["rows_to_settle"].as_u64().unwrap();
    assert!(settle > 15, "{settle} rows would settle it");

    let out = dir.join("cmp");
    let with = json(&ok(&[
        "compare",
        "--measurements",
        d,
        "--effects",
        "shear_through",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]));
    let (before, after) = (
        base["rmse_mpa"].as_f64().unwrap(),
        with["rmse_mpa"].as_f64().unwrap(),
    );
    assert!(after < 0.6 * before, "RMSE {before} -> {after}");
    for f in [
        "parity.svg",
        "residual_normal_stress_mpa.svg",
        "compare.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let in_model = |report: &serde_json::Value, column: &str| {
        report["trends"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["covariate"] == column)
            .map(|t| t["in_model"].as_bool().unwrap())
    };
    assert_eq!(in_model(&with, "normal_stress_mpa"), Some(true));
    assert_eq!(in_model(&with, "cycles"), Some(false));
    let other_ledger = dir.join("other").join("ledger.csv");
    let degrading = json(&ok(&[
        "compare",
        "--measurements",
        d,
        "--effects",
        "asperity_degradation",
        "--json",
        "--ledger",
        other_ledger.to_str().unwrap(),
    ]));
    assert_eq!(
        in_model(&degrading, "cycles"),
        Some(true),
        "the effect declares it"
    );
    assert_eq!(in_model(&degrading, "amplitude"), Some(false));
    // The ledger sits beside the measurements, one line per compare.
    let ledger = dir.join("rockjoint-ledger.csv");
    let text = ok(&["ledger", "--ledger", ledger.to_str().unwrap()]);
    assert!(
        text.contains("baseline") && text.contains("shear_through"),
        "{text}"
    );
    assert_eq!(std::fs::read_to_string(&ledger).unwrap().lines().count(), 3);
    assert!(ledger.with_extension("svg").is_file());
    // An existing --out directory is not overwritten.
    fails_with(
        &[
            "compare",
            "--measurements",
            d,
            "--out",
            out.to_str().unwrap(),
        ],
        "not empty",
    );
}

#[test]
fn fit_then_predict_and_bad_model_files_are_refused() {
    let dir = scratch("wf-fit");
    let rom = dir.join("rom.json");
    let r = rom.to_str().unwrap();
    let out = ok(&[
        "fit",
        "--runs",
        TABLE2,
        "--out",
        r,
        "--effects",
        "shear_through",
    ]);
    assert!(out.contains("shear_through.transition_stress_mpa"), "{out}");
    fails_with(&["fit", "--runs", TABLE2, "--out", r], "exists");
    let p = json(&ok(&[
        "predict",
        "--rom",
        r,
        "--angle",
        "30",
        "--normal-stress",
        "2",
        "--json",
    ]));
    let peak = p["peak_mpa"].as_f64().unwrap();
    assert!(peak > 1.0 && peak < 8.0, "{peak}");
    // The saved model scores the data as it is, or recalibrated.
    let asis = json(&ok(&[
        "compare",
        "--measurements",
        TABLE2,
        "--model",
        r,
        "--json",
        "--ledger",
        dir.join("l.csv").to_str().unwrap(),
    ]));
    assert!(asis["model_source"].as_str().unwrap().starts_with("rom:"));

    let saved = std::fs::read_to_string(&rom).unwrap();
    let bad = dir.join("bad.json");
    let b = bad.to_str().unwrap();
    let predict_fails = |rom: &str, angle: &str, stress: &str, needle: &str| {
        let args = [
            "predict",
            "--rom",
            rom,
            "--angle",
            angle,
            "--normal-stress",
            stress,
        ];
        fails_with(&args, needle)
    };
    std::fs::write(&bad, saved.replace("\"version\": 1", "\"version\": 7")).unwrap();
    predict_fails(b, "30", "2", "version 7");
    std::fs::write(&bad, &saved[..saved.len() / 2]).unwrap();
    predict_fails(b, "30", "2", "not a valid ROM");
    std::fs::write(&bad, saved.replace("shear_through\"", "telepathy\"")).unwrap();
    predict_fails(b, "30", "2", "unknown effect `telepathy`");
    predict_fails(r, "95", "2", "--angle");
    predict_fails(r, "30", "-2", "--normal-stress");
    fails_with(
        &[
            "compare",
            "--measurements",
            TABLE2,
            "--model",
            r,
            "--effects",
            "cohesion",
        ],
        "--calibrate",
    );
}

#[test]
fn a_held_out_condition_is_left_out_of_the_fit_and_scored() {
    let dir = scratch("wf-holdout");
    let rom = dir.join("rom.json");
    let r = rom.to_str().unwrap();
    let out = ok(&[
        "fit",
        "--runs",
        TABLE2,
        "--out",
        r,
        "--hold-out",
        "angle_deg=45",
    ]);
    assert!(
        out.contains("held out (angle_deg in [45.0]): 5 rows"),
        "{out}"
    );
    let saved = json(&std::fs::read_to_string(&rom).unwrap());
    let h = &saved["held_out"];
    assert_eq!(h["rows"], 5);
    // Its error, recomputed from `predict` on the five 45-degree rows of Table 2.
    let table = std::fs::read_to_string(TABLE2).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect())
        .filter(|c: &Vec<&str>| c[1] == "45")
        .collect();
    assert_eq!(rows.len(), 5);
    let (mut sq, mut worst) = (0.0, 0.0f64);
    for c in &rows {
        let p = json(&ok(&[
            "predict",
            "--rom",
            r,
            "--angle",
            "45",
            "--normal-stress",
            c[2],
            "--json",
        ]));
        let measured: f64 = c[5].parse().unwrap();
        let e = p["peak_mpa"].as_f64().unwrap() - measured;
        sq += e * e;
        worst = worst.max((100.0 * e / measured).abs());
    }
    let rmse = (sq / 5.0f64).sqrt();
    assert!(
        (h["peak_rmse_mpa"].as_f64().unwrap() - rmse).abs() < 1e-9,
        "{h} vs {rmse}"
    );
    assert!((h["peak_max_abs_error_pct"].as_f64().unwrap() - worst).abs() < 1e-9);
    // The fit saw the 15 and 30 degree rows only.
    assert_eq!(saved["fitted_on"]["rows"], 10);
    // Refused, naming why: an unknown column, nothing left to fit or hold out, a non-number.
    let other = dir.join("b.json");
    let fit_holding = |h: &str, needle: &str| {
        let args = [
            "fit",
            "--runs",
            TABLE2,
            "--out",
            other.to_str().unwrap(),
            "--hold-out",
            h,
        ];
        fails_with(&args, needle)
    };
    fit_holding("colour=3", "must be one of");
    fit_holding("cycles=20", "both need some");
    fit_holding("cycles=x", "not a number");
}

#[test]
fn bad_tables_name_file_line_and_column() {
    let dir = scratch("wf-bad");
    let head = "test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa,residual_mpa\n";
    let cases: [(&str, String, &str); 9] = [
        (
            "missing.csv",
            "test_id,angle_deg\nA,15\n".into(),
            "missing column `normal_stress_mpa`",
        ),
        (
            "text.csv",
            format!("# c\n{head}A,15,1,0,0,1.1,\nB,15,one,0,0,1.1,\n"),
            "text.csv:4: column `normal_stress_mpa`",
        ),
        (
            "nan.csv",
            format!("{head}A,15,1,0,0,NaN,\n"),
            "nan.csv:2: column `peak_mpa`",
        ),
        (
            "inf.csv",
            format!("{head}A,15,1,0,0,1,inf\n"),
            "inf.csv:2: column `residual_mpa`",
        ),
        (
            "neg.csv",
            format!("{head}A,15,-1,0,0,1,\n"),
            "neg.csv:2: column `normal_stress_mpa`: must be positive",
        ),
        (
            "amp.csv",
            format!("{head}A,15,1,1.2,0,1,\n"),
            "amp.csv:2: column `amplitude`",
        ),
        ("empty.csv", head.to_string(), "no rows"),
        (
            "dup.csv",
            format!("{head}A,15,1,0,0,1,\nA,30,1,0,0,2,\n"),
            "dup.csv:3: column `test_id`: `A` appears twice",
        ),
        (
            "angle.csv",
            format!("{head}A,95,1,0,0,1,\n"),
            "angle.csv:2: column `angle_deg`",
        ),
    ];
    for (name, text, needle) in &cases {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        let f = f.to_str().unwrap();
        fails_with(&["compare", "--measurements", f], needle);
        fails_with(&["diagnose", "--measurements", f], needle);
    }
    fails_with(
        &[
            "compare",
            "--measurements",
            TABLE2,
            "--effects",
            "shear_through,gremlins",
        ],
        "unknown effect `gremlins`",
    );
    fails_with(
        &[
            "diagnose",
            "--measurements",
            TABLE2,
            "--effects",
            "amplitude_sensitivity",
        ],
        "needs asperity_degradation",
    );
    for bad in [
        "--noise-pct=-3",
        "--noise-pct=0",
        "--noise-pct=100",
        "--noise-pct=nan",
    ] {
        fails_with(&["diagnose", "--measurements", TABLE2, bad], "--noise-pct");
    }
    fails_with(
        &["diagnose", "--measurements", TABLE2, "--noise-pct", "abc"],
        "--noise-pct",
    );
    fails_with(
        &[
            "compare",
            "--measurements",
            dir.join("absent.csv").to_str().unwrap(),
        ],
        "cannot read",
    );
    // Nothing was written next to the bad tables: no ledger line for a refused compare.
    assert!(!dir.join("rockjoint-ledger.csv").exists());
}

#[test]
fn dem_model_runs_the_table_and_refuses_rows_it_cannot_run() {
    let dir = scratch("dem-model");
    let header = "test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa\n";
    let write = |name: &str, body: &str| {
        let f = dir.join(name);
        std::fs::write(&f, format!("{header}{body}")).unwrap();
        f.display().to_string()
    };
    let half = write("half.csv", "a,30,2,0,0,4\nb,30,2,0.5,2.5,4\n");
    fails_with(
        &["compare", "--measurements", &half, "--model", "dem"],
        "half.csv:3: cycles: a whole number",
    );
    let no_amp = write("noamp.csv", "a,30,2,0,3,4\n");
    fails_with(
        &["diagnose", "--measurements", &no_amp, "--model", "dem"],
        "noamp.csv:2: amplitude",
    );
    let good = write(
        "good.csv",
        "a,30,2,0,0,4.5\nb,30,2,0.5,1,4.2\nc,30,2,0.3,1,4.3\n",
    );
    fails_with(
        &["compare", "--measurements", &good, "--resolution", "coarse"],
        "--resolution: an option of --model dem",
    );
    fails_with(
        &[
            "compare",
            "--measurements",
            &good,
            "--model",
            "dem",
            "--effects",
            "moisture",
        ],
        "--effects: unknown DEM effect `moisture`",
    );
    fails_with(
        &[
            "compare",
            "--measurements",
            &good,
            "--model",
            "dem",
            "--max-disp-mm",
            "-1",
        ],
        "--max-disp-mm",
    );

    // A direct and two one-cycle tests (two chains of one specimen), sheared 0.3 mm: the
    // DEM's own numbers, in the ledger.
    let ledger = dir.join("ledger.csv");
    let cache = Path::new(TMP).join("packings").display().to_string();
    let run = |threads: &str| {
        json(&ok(&[
            "compare",
            "--measurements",
            &good,
            "--model",
            "dem",
            "--max-disp-mm",
            "0.3",
            "--threads",
            threads,
            "--cache-dir",
            &cache,
            "--json",
            "--ledger",
            ledger.to_str().unwrap(),
        ]))
    };
    let r = run("2");
    assert_eq!(r["model"]["kind"], "dem");
    assert_eq!(r["model_source"], "dem");
    let sims = r["model"]["simulations"].as_array().expect("simulations");
    assert_eq!(sims.len(), 3);
    for (t, s) in r["tests"].as_array().unwrap().iter().zip(sims) {
        let p = s["peak_mpa"].as_f64().unwrap();
        assert!(p > 0.5 && p < 20.0, "{s}");
        assert_eq!(t["predicted_mpa"].as_f64(), Some(p));
    }
    // The cyclic tests are bounded by the direct peak (cycled at half and at 30 % of it),
    // then sheared on: three different simulations.
    assert_ne!(sims[0]["state_hash"], sims[1]["state_hash"]);
    assert_ne!(sims[1]["state_hash"], sims[2]["state_hash"]);
    // Deterministic whatever the thread count.
    assert_eq!(run("1")["model"]["simulations"], r["model"]["simulations"]);
    let lines = std::fs::read_to_string(&ledger).unwrap();
    assert_eq!(
        lines.lines().filter(|l| l.contains(",dem,")).count(),
        2,
        "{lines}"
    );
}
