//! The command line: bad arguments are refused with exit code 2 and a message naming the
//! argument, nothing is written; two identical runs give byte-identical results.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rockjoint");
const TMP: &str = env!("CARGO_TARGET_TMPDIR");

fn rockjoint(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .env("ROCKJOINT_CACHE", Path::new(TMP).join("cli-cache"))
        .output()
        .expect("run rockjoint")
}

fn fails_with(args: &[&str], needle: &str) {
    let out = rockjoint(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: exit {:?}, stderr {err}",
        out.status.code()
    );
    assert!(
        err.contains(needle),
        "{args:?}: stderr does not name `{needle}`: {err}"
    );
}

#[test]
fn bad_arguments_exit_2_naming_the_argument_and_write_nothing() {
    let out = Path::new(TMP).join("cli-bad");
    let o = out.to_str().unwrap();
    fails_with(&["shear", "--angle", "80", "--out", o], "--angle");
    fails_with(&["shear", "--angle", "-1", "--out", o], "--angle");
    fails_with(&["shear", "--angle", "nan", "--out", o], "--angle");
    fails_with(
        &["shear", "--normal-stress", "-1", "--out", o],
        "--normal-stress",
    );
    fails_with(
        &["shear", "--normal-stress", "0", "--out", o],
        "--normal-stress",
    );
    fails_with(
        &["shear", "--normal-stress", "abc", "--out", o],
        "--normal-stress",
    );
    fails_with(
        &["shear", "--resolution", "ultra", "--out", o],
        "--resolution",
    );
    fails_with(
        &["shear", "--max-disp-mm", "0", "--out", o],
        "--max-disp-mm",
    );
    fails_with(&["shear", "--threads", "0", "--out", o], "--threads");
    fails_with(&["shear", "--angle", "15"], "--out");
    fails_with(&["shear", "--bogus", "--out", o], "--bogus");
    fn cyclic<'a>(o: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut a = vec!["cyclic", "--out", o];
        a.extend_from_slice(extra);
        a
    }
    for amp in ["0", "1", "1.5", "-0.5", "nan"] {
        fails_with(
            &cyclic(o, &["--amplitude", amp, "--cycles", "5"]),
            "--amplitude",
        );
    }
    fails_with(
        &cyclic(o, &["--amplitude", "0.5", "--cycles", "-1"]),
        "--cycles",
    );
    fails_with(
        &cyclic(o, &["--amplitude", "0.5", "--cycles", "x"]),
        "--cycles",
    );
    fails_with(
        &cyclic(
            o,
            &["--amplitude", "0.5", "--cycles", "5", "--peak-mpa", "-2"],
        ),
        "--peak-mpa",
    );
    fails_with(
        &cyclic(
            o,
            &[
                "--amplitude",
                "0.5",
                "--cycles",
                "5",
                "--lower-bound",
                "half",
            ],
        ),
        "--lower-bound",
    );
    fails_with(
        &["shear", "--effects", "bond_fatigue,moonlight", "--out", o],
        "moonlight",
    );
    fails_with(
        &["shear", "--effects", "strength_scatter", "--out", o],
        "distribution",
    );
    let garbage = Path::new(TMP).join("cli-garbage.rjck");
    std::fs::write(&garbage, b"RJCKPT01 but not really").unwrap();
    let g = garbage.to_str().unwrap();
    fails_with(&cyclic(o, &["--resume", g]), "cli-garbage.rjck");
    fails_with(&cyclic(o, &["--resume", g, "--angle", "30"]), "--angle");
    fails_with(&cyclic(o, &["--resume", "/nonexistent/ck.rjck"]), "ck.rjck");
    assert!(!out.exists(), "nothing may be written on bad input");
}

#[test]
fn bad_config_files_are_located() {
    let dir = Path::new(TMP).join("cli-config");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, "[specimen]\nangle_deg = 30.0\nangel_deg = 2.0\n").unwrap();
    let out = dir.join("out");
    fails_with(
        &[
            "shear",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "line 3",
    );
    std::fs::write(&cfg, "[loading]\nnormal_stress_pa = -5.0\n").unwrap();
    fails_with(
        &[
            "shear",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "loading.normal_stress_pa",
    );
    fails_with(
        &[
            "shear",
            "--config",
            "/nonexistent/x.toml",
            "--out",
            out.to_str().unwrap(),
        ],
        "/nonexistent/x.toml",
    );
    assert!(!out.exists());
}

#[test]
fn refuses_a_non_empty_output_directory() {
    let out = Path::new(TMP).join("cli-nonempty");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("precious.csv"), "keep me").unwrap();
    fails_with(
        &[
            "shear",
            "--resolution",
            "coarse",
            "--out",
            out.to_str().unwrap(),
        ],
        "not empty",
    );
    assert_eq!(
        std::fs::read_to_string(out.join("precious.csv")).unwrap(),
        "keep me"
    );
}

#[test]
fn two_runs_give_identical_bytes_whatever_the_thread_count() {
    let run = |name: &str, threads: &str| {
        let out = Path::new(TMP).join(name);
        let _ = std::fs::remove_dir_all(&out);
        let o = rockjoint(&[
            "shear",
            "--angle",
            "30",
            "--normal-stress",
            "2",
            "--resolution",
            "coarse",
            "--max-disp-mm",
            "0.3",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let a = run("cli-run-a", "1");
    let b = run("cli-run-b", "2");
    for f in ["curve.csv", "cracks.csv"] {
        let (x, y) = (
            std::fs::read_to_string(a.join(f)).unwrap(),
            std::fs::read_to_string(b.join(f)).unwrap(),
        );
        assert!(!x.is_empty());
        assert_eq!(x, y, "{f} differs between runs");
    }
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(d.join("summary.json")).unwrap()).unwrap()
    };
    let (sa, sb) = (summary(&a), summary(&b));
    assert_eq!(sa["state_hash"], sb["state_hash"]);
    for key in [
        "peak_mpa",
        "residual_mpa",
        "cracks_tensile",
        "cracks_shear",
        "particles",
        "bonds",
        "joint_contacts",
        "steps",
        "timestep_s",
        "density_scale",
        "resolution",
        "elapsed_s",
    ] {
        assert!(!sa[key].is_null(), "summary.json lacks {key}");
    }
    let curve = std::fs::read_to_string(a.join("curve.csv")).unwrap();
    assert!(curve
        .starts_with("shear_disp_mm,shear_stress_mpa,normal_disp_mm,cracks_tensile,cracks_shear"));
    assert!(std::fs::read_to_string(a.join("curve.svg"))
        .unwrap()
        .contains("<svg"));
    // Re-running into the same directory without --force is refused and changes nothing.
    let o = rockjoint(&[
        "shear",
        "--resolution",
        "coarse",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read(a.join("curve.csv")).unwrap().len(),
        curve.len()
    );
}
