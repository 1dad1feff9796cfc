//! The command line: bad arguments are refused with exit code 2 and a message naming the
//! argument, nothing is written; two identical runs give byte-identical results.

use rockjoint_run::checkpoint::Checkpoint;
use rockjoint_run::shear_test::ShearTest;
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rockjoint");
const TMP: &str = env!("CARGO_TARGET_TMPDIR");

fn rockjoint(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        // The packing cache of every test of the build (`rockjoint_tests::cache`'s): each
        // packing is made once.
        .env("ROCKJOINT_CACHE", Path::new(TMP).join("packings"))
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
    let five = ["--amplitude", "0.5", "--cycles", "5"];
    fails_with(
        &cyclic(o, &[&five[..], &["--reversal", "sudden"]].concat()),
        "--reversal",
    );
    // Table 2 has 15/1, 30/2 and 45/4 only.
    fails_with(
        &cyclic(
            o,
            &[&five[..], &["--amplitude-of", "lab", "--angle", "20"]].concat(),
        ),
        "Table 2 has no direct peak at 20 deg",
    );
    fails_with(
        &cyclic(
            o,
            &[&five[..], &["--amplitude-of", "lab", "--peak-mpa", "3"]].concat(),
        ),
        "--peak-mpa",
    );
    fails_with(
        &[
            "paper",
            "--packings",
            "2",
            "--cyclic-packings",
            "3",
            "--out",
            o,
        ],
        "--cyclic-packings",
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
    fails_with(
        &cyclic(o, &["--resume", g, "--reversal", "instant"]),
        "--reversal",
    );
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
        let args = [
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
        ];
        run_into(name, &args)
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
    for svg in ["curve.svg", "cracks.svg", "cracks-rose.svg"] {
        assert!(std::fs::read_to_string(a.join(svg))
            .unwrap()
            .contains("<svg"));
    }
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

/// Runs rockjoint into a fresh `TMP/name` and returns the directory.
fn run_into(name: &str, args: &[&str]) -> std::path::PathBuf {
    let out = Path::new(TMP).join(name);
    let _ = std::fs::remove_dir_all(&out);
    let mut all = args.to_vec();
    all.extend(["--out", out.to_str().unwrap()]);
    let o = rockjoint(&all);
    assert!(
        o.status.success(),
        "{all:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn summary_of(d: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(d.join("summary.json")).unwrap()).unwrap()
}

/// The result files of two runs are the same bytes (and the same final state).
fn same_results(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        if *f != "cracks.csv" {
            assert!(
                x.iter().filter(|&&b| b == b'\n').count() > 2,
                "{f} has no rows"
            );
        }
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    let (sa, sb) = (summary_of(a), summary_of(b));
    for key in [
        "state_hash",
        "steps",
        "peak_mpa",
        "cracks_tensile",
        "consolidation_steps",
    ] {
        assert_eq!(sa[key], sb[key], "{key}");
    }
}

#[test]
fn a_direct_run_resumed_from_a_periodic_checkpoint_gives_the_uninterrupted_bytes() {
    let case = [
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
        "2",
    ];
    let whole = run_into("ck-direct-whole", &case);
    let steps = summary_of(&whole)["steps"].as_u64().unwrap();
    // One checkpoint, at 80 % of the run's steps (consolidation takes about half of
    // them): the resumed run has part of its curve left to do.
    let every = (steps * 4 / 5).to_string();
    let mut with_ck = case.to_vec();
    with_ck.extend(["--checkpoint-every", &every]);
    let saved = run_into("ck-direct-saved", &with_ck);
    same_results(&whole, &saved, &["curve.csv", "cracks.csv"]);
    let ck = saved.join("checkpoint-latest.rjck");
    let rows = std::fs::read_to_string(whole.join("curve.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    match Checkpoint::load(&ck).expect("checkpoint").test {
        ShearTest::Direct(run) => assert!(
            run.curve.len() > rows / 3 && run.curve.len() < rows,
            "saved at row {} of {rows}",
            run.curve.len()
        ),
        ShearTest::Cyclic { .. } => panic!("a direct run saved a cyclic test"),
    }
    let ck = ck.to_str().unwrap();
    let resumed = run_into(
        "ck-direct-resumed",
        &["shear", "--resume", ck, "--threads", "1"],
    );
    same_results(&whole, &resumed, &["curve.csv", "cracks.csv"]);
    // The parameters are the checkpoint's; a direct checkpoint is not a cyclic test.
    let o = Path::new(TMP).join("ck-direct-bad");
    let o = o.to_str().unwrap();
    fails_with(
        &["shear", "--resume", ck, "--angle", "15", "--out", o],
        "--angle",
    );
    fails_with(
        &["shear", "--resume", ck, "--max-disp-mm", "1", "--out", o],
        "--max-disp-mm",
    );
    fails_with(&["cyclic", "--resume", ck, "--out", o], "direct test");
    fails_with(
        &[
            "shear",
            "--resume",
            ck,
            "--checkpoint-every",
            "0",
            "--out",
            o,
        ],
        "--checkpoint-every",
    );
    assert!(!Path::new(o).exists());
}

#[test]
fn a_cyclic_run_resumed_mid_cycle_gives_the_uninterrupted_bytes() {
    resumed_mid_cycle("smooth");
}

/// The paper's reversal, a velocity jump at each bound, resumes as exactly.
#[test]
fn a_cyclic_run_with_the_instant_reversal_resumed_mid_cycle_gives_the_uninterrupted_bytes() {
    resumed_mid_cycle("instant");
}

fn resumed_mid_cycle(reversal: &str) {
    let case = [
        "cyclic",
        "--angle",
        "30",
        "--normal-stress",
        "2",
        "--resolution",
        "coarse",
        "--peak-mpa",
        "3.4",
        "--amplitude",
        "0.5",
        "--cycles",
        "2",
        "--max-disp-mm",
        "0.2",
        "--threads",
        "2",
        "--reversal",
        reversal,
    ];
    let whole = run_into(&format!("ck-cyclic-whole-{reversal}"), &case);
    assert_eq!(summary_of(&whole)["cyclic"]["reversal"], reversal);
    let cycles = std::fs::read_to_string(whole.join("cycles.csv")).unwrap();
    assert_eq!(cycles.lines().count(), 3, "two cycles: {cycles}");
    // The step column: a single checkpoint, half way through the second cycle.
    let header: Vec<&str> = cycles.lines().next().unwrap().split(',').collect();
    let step = header
        .iter()
        .position(|c| *c == "step")
        .expect("a step column");
    let ends: Vec<u64> = cycles
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(step).unwrap().parse().unwrap())
        .collect();
    let every = ((ends[0] + ends[1]) / 2).to_string();
    let mut with_ck = case.to_vec();
    with_ck.extend(["--checkpoint-every", &every]);
    let saved = run_into(&format!("ck-cyclic-saved-{reversal}"), &with_ck);
    let files = ["curve.csv", "cracks.csv", "cycles.csv"];
    same_results(&whole, &saved, &files);
    for svg in ["cracks", "cracks-after-cycling"] {
        let map = std::fs::read_to_string(whole.join(format!("{svg}.svg"))).unwrap();
        assert!(map.contains("<svg") && map.contains("tensile ("), "{svg}");
        let rose = std::fs::read_to_string(whole.join(format!("{svg}-rose.svg"))).unwrap();
        assert!(rose.contains("tensile (green)"), "{svg}");
    }
    let latest = saved.join("checkpoint-latest.rjck");
    match Checkpoint::load(&latest).expect("checkpoint").test {
        ShearTest::Cyclic { run, .. } => {
            assert!(
                run.cycles.len() < 2,
                "saved after {} cycles",
                run.cycles.len()
            );
            assert!(run.curve.len() > 2, "saved before shearing");
        }
        ShearTest::Direct(_) => panic!("a cyclic run saved a direct test"),
    }
    let resumed = run_into(
        &format!("ck-cyclic-resumed-{reversal}"),
        &["cyclic", "--resume", latest.to_str().unwrap()],
    );
    same_results(&whole, &resumed, &files);
    assert_eq!(
        summary_of(&whole)["cyclic"]["state_hash_after_cycling"],
        summary_of(&resumed)["cyclic"]["state_hash_after_cycling"]
    );
    let o = Path::new(TMP).join(format!("ck-cyclic-bad-{reversal}"));
    let o = o.to_str().unwrap();
    fails_with(
        &["shear", "--resume", latest.to_str().unwrap(), "--out", o],
        "cyclic test",
    );
}

/// docs/cli.md is the reference of the command line: every subcommand and every option
/// that `--help` lists must be named there, so an option added without its documentation
/// fails here.
#[test]
fn the_cli_reference_names_every_command_and_option() {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/cli.md"))
        .expect("docs/cli.md");
    let help = |args: &[&str]| String::from_utf8_lossy(&rockjoint(args).stdout).into_owned();
    let top = help(&["--help"]);
    let commands: Vec<&str> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.len() >= 10, "commands: {commands:?}");
    for c in &commands {
        assert!(
            doc.contains(&format!("`{c}`")),
            "docs/cli.md does not name `{c}`"
        );
        let text = help(&[c, "--help"]);
        let options: Vec<&str> = text
            .split(|ch: char| ch.is_whitespace() || ch == ',')
            .filter_map(|w| {
                // The option name: `--` then letters, digits and dashes (`--model's` is
                // `--model`).
                let rest = w.strip_prefix("--")?;
                let n = rest
                    .find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '-'))
                    .unwrap_or(rest.len());
                let name = rest[..n].trim_end_matches('-');
                (!name.is_empty() && name != "help").then(|| &w[..2 + name.len()])
            })
            .collect();
        for o in options {
            assert!(doc.contains(o), "docs/cli.md does not name `{c} {o}`");
        }
    }
}
