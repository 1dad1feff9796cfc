//! The missing-effect workflow on data with a hidden effect.
//!
//! Tables come from `rockjoint_tests::ground_truth`, an independent model with other
//! functional forms and 3 % noise. For each hidden mechanism: `diagnose` ranks the matching
//! effect first, adding it at least halves the RMSE and brings it within 1.5x the noise.

use rockjoint_core::diagnose::{self, trend, VerdictKind};
use rockjoint_core::rom::effects::{index_of, CATALOGUE};
use rockjoint_core::rom::{ModelSpec, Observation};
use rockjoint_tests::ground_truth::{noise_rmse, table, Hidden, Row};

const ROWS: usize = 63;

fn observations(rows: &[Row]) -> Vec<Observation> {
    rows.iter().map(|r| r.observation).collect()
}

/// Residual trends of the fitted current model against the table's columns.
fn trends(rows: &[Row], d: &diagnose::Diagnosis) -> Vec<diagnose::Trend> {
    let m = &d.model;
    let e: Vec<f64> = rows
        .iter()
        .map(|r| {
            let p = rockjoint_core::rom::model::predict(
                &m.spec,
                &m.fit.params,
                &r.observation.condition,
            );
            r.observation.peak_mpa - p.peak_mpa
        })
        .collect();
    let cols: [fn(&Row) -> f64; 5] = [
        |r| r.observation.condition.angle_deg,
        |r| r.observation.condition.normal_stress_mpa,
        |r| r.observation.condition.amplitude,
        |r| r.observation.condition.cycles,
        |r| r.moisture,
    ];
    cols.iter()
        .map(|f| trend(rows.iter().zip(&e).map(|(r, &e)| (f(r), e))))
        .collect()
}

fn spec(names: &[&str]) -> ModelSpec {
    names.iter().fold(ModelSpec::BASELINE, |s, n| {
        s.with(index_of(n).expect("catalogue name")).expect("fits")
    })
}

fn check_hidden(hidden: Hidden, current: &[&str], expected: &str) {
    for seed in [1u64, 2] {
        let rows = table(hidden, seed, ROWS);
        let data = observations(&rows);
        let d = diagnose::diagnose(&spec(current), &data, None).expect("diagnose");
        let noise = noise_rmse(&rows);
        let names: Vec<String> = d
            .candidates
            .iter()
            .map(|c| {
                format!(
                    "{} {:.3} (cv {:.3}, dIC {:.1})",
                    CATALOGUE[c.effect].name(),
                    c.evaluated.rmse_mpa,
                    c.evaluated.cv_rmse_mpa,
                    c.delta_ic
                )
            })
            .collect();
        println!(
            "{hidden:?} seed {seed}: model rmse {:.3}, noise {noise:.3}; {names:?}",
            d.model.rmse_mpa
        );
        let best = &d.candidates[0];
        assert_eq!(
            CATALOGUE[best.effect].name(),
            expected,
            "{hidden:?}: {names:?}"
        );
        assert!(best.significant);
        assert!(
            best.evaluated.rmse_mpa <= d.model.rmse_mpa / 2.0,
            "{hidden:?}: RMSE {} -> {}, not halved",
            d.model.rmse_mpa,
            best.evaluated.rmse_mpa
        );
        assert!(
            best.evaluated.rmse_mpa <= 1.5 * noise,
            "{hidden:?}: RMSE {} vs noise {noise}",
            best.evaluated.rmse_mpa
        );
        let v = diagnose::verdict(&d, &trends(&rows, &d));
        assert_eq!(v.kind, VerdictKind::MissingEffect);
        assert_eq!(v.effect, Some(best.effect));
        // The command's verdict (peak and residual judged apart, noise floor, columns).
        let r = report_of(&rows, &format!("{hidden:?}-{seed}"), current);
        assert_eq!(
            r.verdict.kind, "missing_effect",
            "{}",
            r.verdict.explanation
        );
        assert_eq!(r.verdict.effect.as_deref(), Some(expected));
        assert_eq!(r.verdict.quantity.as_deref(), Some("peak"));
    }
}

/// The command's report on `rows` (written as CSV) with the model `current`.
fn report_of(rows: &[Row], name: &str, current: &[&str]) -> rockjoint_run::diagnosis::Report {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("hidden-report");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.csv"));
    std::fs::write(&file, rockjoint_tests::ground_truth::csv(rows)).unwrap();
    let args = rockjoint_cli::model_choice::ModelArgs {
        measurements: file,
        effects: (!current.is_empty()).then(|| current.join(",")),
        json: true,
        ..Default::default()
    };
    let table = args.table().unwrap();
    rockjoint_cli::diagnose::report(&args, &table).unwrap()
}

#[test]
fn hidden_asperity_degradation() {
    check_hidden(Hidden::Degradation, &[], "asperity_degradation");
}

#[test]
fn hidden_abrasion_hardening() {
    check_hidden(Hidden::Hardening, &[], "abrasion_hardening");
}

#[test]
fn hidden_amplitude_sensitivity() {
    check_hidden(
        Hidden::AmplitudeRate,
        &["asperity_degradation"],
        "amplitude_sensitivity",
    );
}

#[test]
fn hidden_normal_stress_sensitivity() {
    check_hidden(
        Hidden::StressRate,
        &["asperity_degradation"],
        "normal_stress_sensitivity",
    );
}

#[test]
fn hidden_shear_through() {
    check_hidden(Hidden::ShearThrough, &[], "shear_through");
}

#[test]
fn hidden_unevenness() {
    check_hidden(Hidden::Unevenness, &[], "unevenness");
}

#[test]
fn hidden_cohesion() {
    check_hidden(Hidden::Cohesion, &[], "cohesion");
}

#[test]
fn no_hidden_effect_no_wolf() {
    for seed in 1..=5u64 {
        let rows = table(Hidden::None, seed, ROWS);
        let d = diagnose::diagnose(&ModelSpec::BASELINE, &observations(&rows), None).unwrap();
        let v = diagnose::verdict(&d, &trends(&rows, &d));
        let best = &d.candidates[0];
        println!(
            "null seed {seed}: rmse {:.3} noise {:.3}, best {} dIC {:.1}",
            d.model.rmse_mpa,
            noise_rmse(&rows),
            CATALOGUE[best.effect].name(),
            best.delta_ic
        );
        assert_eq!(v.kind, VerdictKind::NoMissingEffect, "seed {seed}");
        let r = report_of(&rows, &format!("null-{seed}"), &[]);
        assert_eq!(
            r.verdict.kind, "no_missing_effect",
            "seed {seed}: {}",
            r.verdict.explanation
        );
    }
}

#[test]
fn structure_no_effect_explains_names_its_column() {
    for seed in [1u64, 2] {
        let rows = table(Hidden::Moisture, seed, ROWS);
        let d = diagnose::diagnose(&ModelSpec::BASELINE, &observations(&rows), None).unwrap();
        let v = diagnose::verdict(&d, &trends(&rows, &d));
        let best = &d.candidates[0];
        println!(
            "moisture seed {seed}: best {} dIC {:.1} significant {}",
            CATALOGUE[best.effect].name(),
            best.delta_ic,
            best.significant
        );
        assert_eq!(v.kind, VerdictKind::UnexplainedStructure, "seed {seed}");
        assert_eq!(v.covariate, Some(4), "moisture is column 4 of the trends");
        let r = report_of(&rows, &format!("moisture-{seed}"), &[]);
        assert_eq!(
            r.verdict.kind, "unexplained_structure",
            "{}",
            r.verdict.explanation
        );
        assert_eq!(r.verdict.covariate.as_deref(), Some("moisture"));
        assert_eq!(r.verdict.rule.as_deref(), Some("column_term"));
    }
}

/// The same through the CSV reader and the command's report: the verdict names the
/// effect, or the extra column by its header.
#[test]
fn diagnose_command_reads_the_table_and_names_effect_or_column() {
    use rockjoint_cli::model_choice::ModelArgs;
    use rockjoint_tests::ground_truth::csv;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("hidden-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let args = |file: &std::path::Path| ModelArgs {
        measurements: file.to_path_buf(),
        effects: None,
        model: None,
        calibrate: false,
        json: true,
        dem: Default::default(),
    };
    for (hidden, kind, effect, covariate) in [
        (
            Hidden::ShearThrough,
            "missing_effect",
            Some("shear_through"),
            None,
        ),
        (
            Hidden::Moisture,
            "unexplained_structure",
            None,
            Some("moisture"),
        ),
        (Hidden::None, "no_missing_effect", None, None),
    ] {
        let file = dir.join(format!("{hidden:?}.csv"));
        std::fs::write(&file, csv(&table(hidden, 3, ROWS))).unwrap();
        let a = args(&file);
        let t = a.table().unwrap();
        let r = rockjoint_cli::diagnose::report(&a, &t).unwrap();
        assert_eq!(
            r.verdict.kind, kind,
            "{hidden:?}: {}",
            r.verdict.explanation
        );
        assert_eq!(r.verdict.effect.as_deref(), effect);
        assert_eq!(r.verdict.covariate.as_deref(), covariate);
    }
}

/// `rockjoint fit` without `--effects` adds effects while diagnose finds one missing: on a
/// table with a hidden degradation it picks exactly that.
#[test]
fn forward_selection_picks_the_hidden_effect() {
    use rockjoint_tests::ground_truth::csv;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("hidden-fit");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("degradation.csv");
    std::fs::write(&file, csv(&table(Hidden::Degradation, 4, ROWS))).unwrap();
    let t = rockjoint_run::measurements::Table::read(&file).unwrap();
    let (spec, added) = rockjoint_run::rom_fit::select(&t).unwrap();
    let names: Vec<&str> = spec.effects().map(|i| CATALOGUE[i].name()).collect();
    assert_eq!(names, ["asperity_degradation"]);
    assert_eq!(added.len(), 1);
    assert!(added[0].explanation.contains("asperity_degradation"));
}
