//! The loop a user runs: diagnose, add what it names, diagnose again, until it names
//! nothing. On tables with two effects missing at once and on small tables, from an
//! independent generator (`rockjoint_tests::ground_truth`: forms unlike the ROM's,
//! multiplicative noise), read back through the CSV as a user's table would be.

use rockjoint_core::rom::effects::{index_of, CATALOGUE};
use rockjoint_run::diagnosis::{report_full, Report};
use rockjoint_run::measurements::Table;
use rockjoint_run::rom_file::spec_from_names;
use rockjoint_tests::ground_truth::{csv_with, table_of, Hidden, ResidualLaw, Setup};

/// The table of `setup` and `seed`, as a user's CSV.
fn lab_table(setup: &Setup, seed: u64) -> Table {
    let text = csv_with(&table_of(setup, seed), None);
    let name = format!(
        "{:?}+{:?}-{:?}-{}-{}-{seed}.csv",
        setup.hidden, setup.also, setup.residual, setup.noise, setup.rows
    );
    Table::parse(std::path::Path::new(&name), text.as_bytes()).expect("a valid table")
}

fn diagnose(table: &Table, model: &[String]) -> Report {
    let spec = spec_from_names(model.iter().map(String::as_str), "--effects").expect("a model");
    report_full(&spec, None, "calibrated", table, None).expect("diagnose")
}

/// Catalogue order, so that a required effect comes before the one that needs it.
fn sorted(mut names: Vec<String>) -> Vec<String> {
    names.sort_by_key(|n| index_of(n).unwrap_or(usize::MAX));
    names.dedup();
    names
}

/// One step of the loop: the model diagnosed, what the verdict said, the RMSE of the
/// quantity it was about.
#[derive(Debug)]
struct Step {
    model: Vec<String>,
    kind: String,
    named: Vec<String>,
    rmse_mpa: f64,
    explanation: String,
}

/// Runs the loop from `start`: at most 6 diagnoses. Ends when the verdict names no effect
/// to add (nothing missing, weak evidence, structure no effect explains).
fn run_loop(table: &Table, start: &[&str]) -> Vec<Step> {
    let mut model: Vec<String> = sorted(start.iter().map(|s| s.to_string()).collect());
    let mut steps = Vec::new();
    for _ in 0..6 {
        let r = diagnose(table, &model);
        let q = r.verdict.quantity.clone().unwrap_or("peak".into());
        let judged = r.quantities.iter().find(|x| x.quantity == q).unwrap();
        let named: Vec<String> = if r.verdict.kind == "missing_effect" {
            r.verdict.effects.clone()
        } else {
            vec![]
        };
        steps.push(Step {
            model: model.clone(),
            kind: r.verdict.kind.clone(),
            named: named.clone(),
            rmse_mpa: judged.rmse_mpa,
            explanation: r.verdict.explanation.clone(),
        });
        if named.is_empty() || named.iter().all(|n| model.contains(n)) {
            break;
        }
        model = sorted(model.into_iter().chain(named).collect());
    }
    steps
}

/// The catalogue effects a generator mechanism stands for.
fn effects_of(h: Hidden) -> &'static [&'static str] {
    match h {
        Hidden::None | Hidden::Moisture => &[],
        Hidden::Degradation | Hidden::HyperbolicDegradation => &["asperity_degradation"],
        Hidden::Hardening => &["abrasion_hardening"],
        Hidden::AmplitudeRate => &["asperity_degradation", "amplitude_sensitivity"],
        Hidden::StressRate => &["asperity_degradation", "normal_stress_sensitivity"],
        Hidden::ShearThrough => &["shear_through"],
        Hidden::Unevenness => &["unevenness"],
        Hidden::Cohesion => &["cohesion"],
    }
}

/// Pairs hidden together (the truth's mechanisms), and the model the loop starts from.
const PAIRS: [(Hidden, Hidden, &[&str]); 5] = [
    (Hidden::ShearThrough, Hidden::Degradation, &[]),
    (Hidden::Hardening, Hidden::StressRate, &["asperity_degradation"]),
    (Hidden::Cohesion, Hidden::Unevenness, &[]),
    (Hidden::Degradation, Hidden::Cohesion, &[]),
    (Hidden::Hardening, Hidden::ShearThrough, &[]),
];

fn summary(steps: &[Step]) -> String {
    steps
        .iter()
        .map(|s| {
            format!(
                "[{}] {} {:?} rmse {:.3}",
                s.model.join("+"),
                s.kind,
                s.named,
                s.rmse_mpa
            )
        })
        .collect::<Vec<_>>()
        .join(" -> ")
}

#[test]
fn two_missing_effects_the_loop_ends_at_the_truth() {
    let mut failures = vec![];
    for (a, b, start) in PAIRS {
        let truth = sorted(
            effects_of(a)
                .iter()
                .chain(effects_of(b))
                .map(|s| s.to_string())
                .collect(),
        );
        let (mut holds, mut extra) = (0, 0);
        for seed in 1..=10u64 {
            let setup = Setup {
                also: b,
                ..Setup::new(a, 60)
            };
            let table = lab_table(&setup, seed);
            let steps = run_loop(&table, start);
            let end = &steps.last().unwrap().model;
            let ok = truth.iter().all(|t| end.contains(t));
            let wrong = end.iter().any(|e| !truth.contains(e));
            println!(
                "{a:?}+{b:?} seed {seed}: holds {ok} extra {wrong}: {} | {}",
                summary(&steps),
                steps.last().unwrap().explanation
            );
            holds += ok as usize;
            extra += wrong as usize;
        }
        println!("{a:?}+{b:?}: holds both in {holds} of 10, an extra effect in {extra}");
        if holds < 9 || extra > 1 {
            failures.push(format!("{a:?}+{b:?}: holds {holds}/10, extra {extra}/10"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[allow(dead_code)]
fn unused() {
    let _ = (CATALOGUE.len(), ResidualLaw::None);
}
