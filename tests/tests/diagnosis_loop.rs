//! The loop a user runs: diagnose, add what it names, diagnose again, until it names
//! nothing. On tables with two effects missing at once and on small tables, from an
//! independent generator (`rockjoint_tests::ground_truth`: forms unlike the ROM's,
//! multiplicative noise), read back through the CSV as a user's table would be.

use rockjoint_core::rom::effects::index_of;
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
    (
        Hidden::Hardening,
        Hidden::StressRate,
        &["asperity_degradation"],
    ),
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

/// From the bare model and from each member alone (the truth's effects it needs first
/// included), every step lowers the error and the loop ends holding both and nothing else.
#[test]
fn from_each_member_the_loop_ends_at_the_truth_with_the_error_falling() {
    let mut failures = vec![];
    for (a, b, start) in PAIRS {
        for member in [a, b] {
            let begin: Vec<&str> = start.iter().chain(effects_of(member)).copied().collect();
            let truth = sorted(
                effects_of(a)
                    .iter()
                    .chain(effects_of(b))
                    .map(|s| s.to_string())
                    .collect(),
            );
            let (mut holds, mut extra) = (0, 0);
            for seed in 11..=15u64 {
                let setup = Setup {
                    also: b,
                    ..Setup::new(a, 60)
                };
                let steps = run_loop(&lab_table(&setup, seed), &begin);
                let end = &steps.last().unwrap().model;
                holds += truth.iter().all(|t| end.contains(t)) as usize;
                extra += end.iter().any(|e| !truth.contains(e)) as usize;
                for w in steps.windows(2) {
                    if w[1].rmse_mpa >= w[0].rmse_mpa {
                        failures.push(format!("seed {seed}: the error rose: {}", summary(&steps)));
                    }
                }
                println!(
                    "{a:?}+{b:?} from {begin:?} seed {seed}: {}",
                    summary(&steps)
                );
            }
            if holds < 5 || extra > 0 {
                failures.push(format!(
                    "{a:?}+{b:?} from {begin:?}: holds {holds}/5, extra {extra}/5"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The bare model with two effects missing: the first step names one of the two, or the
/// pair, never a third effect.
#[test]
fn the_first_step_names_a_member_or_the_pair() {
    for (a, b, start) in PAIRS {
        let truth: Vec<&str> = effects_of(a).iter().chain(effects_of(b)).copied().collect();
        for seed in 21..=25u64 {
            let setup = Setup {
                also: b,
                ..Setup::new(a, 60)
            };
            let table = lab_table(&setup, seed);
            let model: Vec<String> = start.iter().map(|s| s.to_string()).collect();
            let r = diagnose(&table, &model);
            assert_eq!(
                r.verdict.kind, "missing_effect",
                "{}",
                r.verdict.explanation
            );
            assert!(
                r.verdict
                    .effects
                    .iter()
                    .all(|e| truth.contains(&e.as_str())),
                "{a:?}+{b:?} seed {seed}: {}",
                r.verdict.explanation
            );
            if r.verdict.effects.len() > 1 {
                assert_eq!(r.verdict.rule.as_deref(), Some("combination"));
                assert!(r.verdict.explanation.contains("together"));
                // What each adds given the other is stated.
                assert!(
                    r.verdict.explanation.contains(" given "),
                    "{}",
                    r.verdict.explanation
                );
            }
        }
    }
}

/// Each catalogue effect hidden at 5 % noise in 30 rows: named, or pointed to as weak
/// evidence, in at least 8 of 10 seeds.
#[test]
fn small_tables_name_or_point_to_each_effect() {
    let mut failures = vec![];
    for (effect, hidden, residual, current) in POWER {
        let mut found = 0;
        for seed in 1..=10u64 {
            let setup = Setup {
                residual,
                noise: 0.05,
                ..Setup::new(hidden, 30)
            };
            let table = lab_table(&setup, seed);
            let model: Vec<String> = current.iter().map(|s| s.to_string()).collect();
            let r = diagnose(&table, &model);
            let q = if effect == "residual_friction" {
                "residual"
            } else {
                "peak"
            };
            let v = &r
                .quantities
                .iter()
                .find(|x| x.quantity == q)
                .unwrap()
                .verdict;
            let hit = matches!(v.kind.as_str(), "missing_effect" | "weak_evidence")
                && v.effects.iter().any(|e| e == effect);
            println!(
                "{effect} 30 rows 5 % seed {seed}: {hit} {} {}",
                v.kind, v.explanation
            );
            if v.kind == "weak_evidence" {
                assert!(
                    v.rows_to_settle.is_some() || v.explanation.contains("No count of rows"),
                    "{}",
                    v.explanation
                );
            }
            found += hit as usize;
        }
        println!("{effect}: named or pointed to in {found} of 10");
        if found < 8 {
            failures.push(format!("{effect}: {found} of 10"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Null tables of 30 rows (a degradation of another form than the model's, a residual law
/// of its own): a false `missing_effect` in at most 1 of 20.
#[test]
fn small_null_tables_do_not_cry_wolf() {
    let mut wolves = 0;
    let mut weak = 0;
    for seed in 1..=20u64 {
        let setup = Setup {
            known: Hidden::HyperbolicDegradation,
            residual: ResidualLaw::Shared,
            noise: 0.05,
            ..Setup::new(Hidden::None, 30)
        };
        let table = lab_table(&setup, seed);
        let r = diagnose(&table, &["asperity_degradation".to_string()]);
        let wolf = r
            .quantities
            .iter()
            .any(|q| q.verdict.kind == "missing_effect");
        println!("null 30 rows seed {seed}: {wolf} {}", r.verdict.explanation);
        wolves += wolf as usize;
        weak += r
            .quantities
            .iter()
            .any(|q| q.verdict.kind == "weak_evidence") as usize;
    }
    println!("null 30 rows: false missing_effect in {wolves} of 20, weak evidence in {weak}");
    assert!(wolves <= 1, "false missing_effect in {wolves} of 20");
}

/// The loop through the commands a user types, `compare` (which appends to the ledger)
/// and `diagnose`, on a table with two effects missing: the ledger holds the path, the
/// error falling line by line, and `ledger` draws it.
#[test]
fn the_ledger_shows_the_path() {
    use rockjoint_cli::compare::CompareArgs;
    use rockjoint_cli::ledger::LedgerArgs;
    use rockjoint_cli::model_choice::ModelArgs;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("diagnosis-loop-ledger");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("two-missing.csv");
    let setup = Setup {
        also: Hidden::Degradation,
        ..Setup::new(Hidden::ShearThrough, 60)
    };
    std::fs::write(&file, csv_with(&table_of(&setup, 3), None)).unwrap();
    let ledger = dir.join("ledger.csv");
    let mut model: Vec<String> = vec![];
    for _ in 0..4 {
        let args = ModelArgs {
            measurements: file.clone(),
            effects: (!model.is_empty()).then(|| model.join(",")),
            json: true,
            ..Default::default()
        };
        rockjoint_cli::compare::run(&CompareArgs {
            model: args.clone(),
            out: None,
            force: false,
            ledger: Some(ledger.clone()),
        })
        .unwrap();
        let table = args.table().unwrap();
        let r = rockjoint_cli::diagnose::report(&args, &table).unwrap();
        if r.verdict.kind != "missing_effect" {
            break;
        }
        model = sorted(model.into_iter().chain(r.verdict.effects.clone()).collect());
    }
    let lines = rockjoint_run::ledger::read(&ledger).unwrap();
    let path: Vec<String> = lines
        .iter()
        .map(|l| format!("{} {:.3}", l.effects, l.rmse_mpa))
        .collect();
    println!("{path:?}");
    assert!(lines.len() >= 2, "{path:?}");
    assert!(
        lines.windows(2).all(|w| w[1].rmse_mpa < w[0].rmse_mpa),
        "{path:?}"
    );
    let last = &lines.last().unwrap().effects;
    assert!(
        last.contains("asperity_degradation") && last.contains("shear_through"),
        "{path:?}"
    );
    assert_eq!(last.split('+').count(), 2, "{path:?}");
    rockjoint_cli::ledger::run(&LedgerArgs {
        ledger: Some(ledger.clone()),
        plot: None,
    })
    .unwrap();
    assert!(ledger.with_extension("svg").is_file());
}

/// Each catalogue effect, hidden in the generator's own form, with the model it needs.
const POWER: [(&str, Hidden, ResidualLaw, &[&str]); 8] = [
    (
        "asperity_degradation",
        Hidden::Degradation,
        ResidualLaw::None,
        &[],
    ),
    (
        "abrasion_hardening",
        Hidden::Hardening,
        ResidualLaw::None,
        &[],
    ),
    (
        "amplitude_sensitivity",
        Hidden::AmplitudeRate,
        ResidualLaw::None,
        &["asperity_degradation"],
    ),
    (
        "normal_stress_sensitivity",
        Hidden::StressRate,
        ResidualLaw::None,
        &["asperity_degradation"],
    ),
    (
        "shear_through",
        Hidden::ShearThrough,
        ResidualLaw::None,
        &[],
    ),
    ("unevenness", Hidden::Unevenness, ResidualLaw::None, &[]),
    ("cohesion", Hidden::Cohesion, ResidualLaw::None, &[]),
    (
        "residual_friction",
        Hidden::None,
        ResidualLaw::FrictionBelow(6.0),
        &[],
    ),
];

/// Structure along a column the model reads, that no effect takes (the strength 10 %
/// lower above 2.5 MPa, a step no catalogue law has), with the scatter known: the verdict
/// names the column and says, effect by effect, why none of those acting along it passed.
#[test]
fn structure_along_a_model_column_says_why_no_effect_along_it_passed() {
    let mut csv = String::from("test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa\n");
    for k in 0..60usize {
        let a = [15.0, 30.0, 45.0][k % 3];
        let s = 1.0 + 3.0 * ((k * 37) % 60) as f64 / 59.0;
        let wobble = 1.0 + 0.02 * (((k * 7) % 5) as f64 - 2.0);
        let step = if s > 2.5 { 0.9 } else { 1.0 };
        let y = s * (26.0f64 + a).to_radians().tan() * step * wobble;
        csv.push_str(&format!("T{k},{a},{s:.4},0,0,{y:.5}\n"));
    }
    let table = Table::parse(std::path::Path::new("step.csv"), csv.as_bytes()).unwrap();
    let spec = spec_from_names([], "--effects").unwrap();
    let r = report_full(&spec, None, "calibrated", &table, Some(2.0)).unwrap();
    println!("{} | {:?}", r.verdict.explanation, r.decision);
    assert_eq!(
        r.verdict.rule.as_deref(),
        Some("trend"),
        "{}",
        r.verdict.explanation
    );
    assert_eq!(r.verdict.covariate.as_deref(), Some("normal_stress_mpa"));
    for e in ["shear_through", "unevenness", "normal_stress_sensitivity"] {
        assert!(
            r.verdict.explanation.contains(&format!("`{e}`")),
            "{e}: {}",
            r.verdict.explanation
        );
    }
    assert!(r
        .verdict
        .explanation
        .contains("needs `asperity_degradation` first"));
    // Each reason is a criterion with its number.
    assert!(r.verdict.explanation.contains("cuts the RMSE by"));
}
