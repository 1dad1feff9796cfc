//! `rockjoint sweep`: a plan into one table; sharded and unsharded sweeps give the same
//! bytes; an interrupted sweep resumes without redoing finished runs; a directory of a
//! different plan, an unknown key or an incomplete merge is refused.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rockjoint");
const TMP: &str = env!("CARGO_TARGET_TMPDIR");

const PLAN: &str = "[defaults]\nresolution = \"coarse\"\nmax_disp_mm = 0.3\namplitude = 0.5\n\
[grid]\nangle_deg = [15.0, 30.0]\nnormal_stress_mpa = [1.0]\ncycles = [0, 1]\n\
[[run]]\nangle_deg = 30.0\nnormal_stress_mpa = 2.0\n";

fn dir(name: &str) -> PathBuf {
    let d = Path::new(TMP).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn rockjoint(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        // The packing cache of every test of the build (`rockjoint_tests::cache`'s): each
        // packing is made once.
        .env("ROCKJOINT_CACHE", Path::new(TMP).join("packings"))
        .output()
        .expect("run rockjoint")
}

fn ok(args: &[&str]) -> String {
    let o = rockjoint(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
    err
}

fn plan_file(name: &str, text: &str) -> String {
    let p = Path::new(TMP).join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn sharded_sweeps_merge_into_the_unsharded_table_and_resume() {
    let plan = plan_file("sweep-plan.toml", PLAN);
    let (all, s1, s2, merged) = (dir("sw-all"), dir("sw-s1"), dir("sw-s2"), dir("sw-merged"));
    let p = |d: &PathBuf| d.to_str().unwrap().to_string();
    ok(&[
        "sweep",
        "--plan",
        &plan,
        "--out",
        &p(&all),
        "--threads",
        "2",
    ]);
    let table = std::fs::read_to_string(all.join("table.csv")).unwrap();
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows.len(), 1 + 5, "header + 4 grid + 1 run: {table}");
    assert!(rows[0].starts_with("test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa"));
    assert!(rows[2].starts_with("S0002,15,1,0.5,1,"), "{}", rows[2]);
    assert!(rows[5].starts_with("S0005,30,2,0,0,"), "{}", rows[5]);

    ok(&[
        "sweep",
        "--plan",
        &plan,
        "--out",
        &p(&s1),
        "--shard",
        "1/2",
        "--threads",
        "1",
    ]);
    ok(&[
        "sweep",
        "--plan",
        &plan,
        "--out",
        &p(&s2),
        "--shard",
        "2/2",
        "--threads",
        "2",
    ]);
    let o = rockjoint(&["sweep", "merge", "--out", &p(&merged), &p(&s1)]);
    assert_eq!(o.status.code(), Some(2), "one shard of two must not merge");
    ok(&["sweep", "merge", "--out", &p(&merged), &p(&s1), &p(&s2)]);
    assert_eq!(
        std::fs::read(merged.join("table.csv")).unwrap(),
        table.as_bytes(),
        "sharded + merged == unsharded, byte for byte"
    );

    // Interrupted: one result lost. Only that run is redone, and the table is the same.
    std::fs::remove_file(all.join("results").join("S0002.json")).unwrap();
    let err = ok(&["sweep", "--plan", &plan, "--out", &p(&all)]);
    assert!(
        err.contains("4 done, 1 to run (0 direct peaks, 1 chains of cycles)"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(all.join("table.csv")).unwrap(),
        table
    );

    // The same directory with a different plan is refused; nothing is changed.
    let other = plan_file("sweep-other.toml", &PLAN.replace("30.0]", "45.0]"));
    let o = rockjoint(&["sweep", "--plan", &other, "--out", &p(&all)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not of this plan"));
    assert_eq!(
        std::fs::read_to_string(all.join("table.csv")).unwrap(),
        table
    );
}

#[test]
fn the_cycle_counts_of_one_specimen_grow_one_chain_with_the_bits_of_separate_runs() {
    let chained = plan_file(
        "sweep-chain.toml",
        "[defaults]\nresolution = \"coarse\"\nmax_disp_mm = 0.3\namplitude = 0.5\n\
         [grid]\nangle_deg = [15.0]\nnormal_stress_mpa = [1.0]\ncycles = [2, 1]\n",
    );
    let alone = plan_file(
        "sweep-alone.toml",
        "[defaults]\nresolution = \"coarse\"\nmax_disp_mm = 0.3\namplitude = 0.5\n\
         [[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\ncycles = 2\n",
    );
    let (a, b) = (dir("sw-chain"), dir("sw-alone"));
    let p = |d: &PathBuf| d.to_str().unwrap().to_string();
    let err = ok(&["sweep", "--plan", &chained, "--out", &p(&a)]);
    assert!(
        err.contains("(1 direct peaks, 1 chains of cycles)"),
        "{err}"
    );
    ok(&["sweep", "--plan", &alone, "--out", &p(&b)]);
    let hash = |path: PathBuf| -> String {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        v["state_hash"].as_str().unwrap().to_string()
    };
    // S0001 is the 2-cycle member, grown from the 1-cycle one (S0002).
    let (chain2, chain1) = (
        hash(a.join("results/S0001.json")),
        hash(a.join("results/S0002.json")),
    );
    assert_eq!(
        chain2,
        hash(b.join("results/S0001.json")),
        "chained == alone"
    );
    assert_ne!(chain1, chain2, "one more cycle changes the state");
}

#[test]
fn the_table_counts_the_cracks_made_while_cycling_as_the_cyclic_command_does() {
    // A cycle at 0.9 of the peak under 4 MPa breaks bonds, and the post-cycling shear more.
    let plan = plan_file(
        "sweep-cycling-cracks.toml",
        "[defaults]\nresolution = \"coarse\"\nmax_disp_mm = 0.6\namplitude = 0.9\n\
         reversal = \"instant\"\n[grid]\nangle_deg = [45.0]\nnormal_stress_mpa = [4.0]\n\
         cycles = [0, 1]\n",
    );
    let (sw, cy) = (dir("sw-cycling-cracks"), dir("cy-cycling-cracks"));
    let p = |d: &PathBuf| d.to_str().unwrap().to_string();
    ok(&["sweep", "--plan", &plan, "--out", &p(&sw)]);
    ok(&[
        "cyclic",
        "--angle",
        "45",
        "--normal-stress",
        "4",
        "--resolution",
        "coarse",
        "--max-disp-mm",
        "0.6",
        "--amplitude",
        "0.9",
        "--cycles",
        "1",
        "--reversal",
        "instant",
        "--out",
        &p(&cy),
    ]);
    let table = std::fs::read_to_string(sw.join("table.csv")).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let cell = |row: usize, name: &str| -> u64 { rows[row][col(name)].parse().unwrap() };
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cy.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        rows[1][col("test_id")],
        "S0002",
        "the cyclic condition: {table}"
    );
    let after = &summary["cyclic"];
    assert_eq!(
        cell(1, "cycling_cracks_tensile"),
        after["cracks_tensile_after_cycling"].as_u64().unwrap()
    );
    assert_eq!(
        cell(1, "cycling_cracks_shear"),
        after["cracks_shear_after_cycling"].as_u64().unwrap()
    );
    // Where they are: the rows of the cyclic run's cracks.csv up to its last cycle's end
    // (cycles.csv), and its summary's counts.
    let column_of = |text: &str, name: &str| -> Vec<String> {
        let mut lines = text.lines();
        let at = lines
            .next()
            .unwrap()
            .split(',')
            .position(|h| h == name)
            .unwrap();
        lines
            .map(|l| l.split(',').nth(at).unwrap().to_string())
            .collect()
    };
    let cycles_csv = std::fs::read_to_string(cy.join("cycles.csv")).unwrap();
    let end: u64 = column_of(&cycles_csv, "step")
        .last()
        .unwrap()
        .parse()
        .unwrap();
    let cracks_csv = std::fs::read_to_string(cy.join("cracks.csv")).unwrap();
    let steps = column_of(&cracks_csv, "step");
    let regions = column_of(&cracks_csv, "region");
    for (column, key, region) in [
        (
            "cycling_cracks_subordinate",
            "cracks_subordinate_after_cycling",
            "subordinate",
        ),
        (
            "cycling_cracks_primary",
            "cracks_primary_after_cycling",
            "primary",
        ),
    ] {
        let listed = steps
            .iter()
            .zip(&regions)
            .filter(|(s, r)| s.parse::<u64>().unwrap() <= end && *r == region)
            .count() as u64;
        assert_eq!(cell(1, column), listed, "{column}: {table}");
        assert_eq!(cell(1, column), after[key].as_u64().unwrap(), "{column}");
    }
    assert!(
        cell(1, "cycling_cracks_subordinate") + cell(1, "cycling_cracks_primary")
            <= cell(1, "cycling_cracks_tensile") + cell(1, "cycling_cracks_shear"),
        "{table}"
    );
    assert!(cell(1, "cycling_cracks_tensile") > 0, "{table}");
    assert!(
        cell(1, "cracks_tensile") > cell(1, "cycling_cracks_tensile"),
        "the post-cycling shear breaks more: {table}"
    );
    // A direct test makes none while cycling.
    assert_eq!(
        (
            cell(0, "cycling_cracks_tensile"),
            cell(0, "cycling_cracks_shear"),
            cell(0, "cycling_cracks_subordinate"),
            cell(0, "cycling_cracks_primary")
        ),
        (0, 0, 0, 0)
    );
}

#[test]
fn bad_plans_exit_2_naming_the_place() {
    let out = dir("sw-bad");
    let o = out.to_str().unwrap();
    for (text, needle) in [
        (
            "[grid]\nangle_deg = [15.0]\nnormal_stres_mpa = [1.0]\n",
            "line 3",
        ),
        (
            "[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\ncycles = 3\n",
            "amplitude",
        ),
        (
            "[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\ncycles = 3\namplitude = 2.0\n",
            "amplitude",
        ),
    ] {
        let plan = plan_file("sweep-bad.toml", text);
        let r = rockjoint(&["sweep", "--plan", &plan, "--out", o]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{text:?}: {err}");
        assert!(
            err.contains(needle) && err.contains("sweep-bad.toml"),
            "{text:?}: {err}"
        );
        assert!(!out.exists(), "nothing written for a bad plan");
    }
    let plan = plan_file("sweep-ok.toml", PLAN);
    for shard in ["0/2", "3/2", "x"] {
        let r = rockjoint(&["sweep", "--plan", &plan, "--out", o, "--shard", shard]);
        assert_eq!(r.status.code(), Some(2), "--shard {shard}");
    }
}
