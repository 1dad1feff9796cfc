//! The diagnosis on tables it has not seen: columns compete with effects, peak and
//! residual strength are judged apart, a noise floor keeps it from crying wolf.
//!
//! Every table comes from `rockjoint_tests::ground_truth` (forms unlike the ROM's,
//! multiplicative noise), written as CSV and read back through the command's report, as a
//! user's table would be. Rates are over seeds; the thresholds are those the diagnosis
//! promises (docs/diagnosis.md).

use rockjoint_cli::model_choice::ModelArgs;
use rockjoint_run::diagnosis::Report;
use rockjoint_tests::ground_truth::{csv_with, table_of, Hidden, HiddenColumn, ResidualLaw, Setup};

/// Diagnoses the table of `setup` (seed `seed`) with the model `effects`, through the CSV.
fn diagnose(setup: &Setup, seed: u64, column: Option<&str>, effects: &[&str]) -> Report {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("diagnosis-rules");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!(
        "{:?}-{:?}-{:?}-{}-{}-{seed}.csv",
        setup.hidden, setup.residual, setup.column, setup.noise, setup.rows
    ));
    std::fs::write(&file, csv_with(&table_of(setup, seed), column)).unwrap();
    let args = ModelArgs {
        measurements: file,
        effects: (!effects.is_empty()).then(|| effects.join(",")),
        json: true,
        ..Default::default()
    };
    let table = args.table().unwrap();
    rockjoint_cli::diagnose::report(&args, &table).unwrap()
}

/// The verdict on quantity `q` (`peak`, `residual`).
fn on<'a>(r: &'a Report, q: &str) -> &'a rockjoint_run::diagnosis::QuantityOut {
    r.quantities
        .iter()
        .find(|x| x.quantity == q)
        .expect("quantity judged")
}

fn summary(r: &Report) -> String {
    format!("{} | {}", r.verdict.explanation, r.decision.join(" | "))
}

/// Seeds 1-10 with the column `column(seed)` hidden under `name`: how many verdicts name
/// it (`unexplained_structure`); `check` looks further into each that does.
fn column_named(
    name: &str,
    column: impl Fn(u64) -> HiddenColumn,
    check: impl Fn(&Report),
) -> usize {
    let mut named = 0;
    for seed in 1..=10u64 {
        let setup = Setup {
            column: column(seed),
            ..Setup::new(Hidden::None, 60)
        };
        let r = diagnose(&setup, seed, Some(name), &[]);
        let ok = r.verdict.kind == "unexplained_structure"
            && r.verdict.covariate.as_deref() == Some(name);
        println!("{:?} seed {seed}: {ok} {}", setup.column, summary(&r));
        if ok {
            check(&r);
        }
        named += ok as usize;
    }
    named
}

#[test]
fn a_hidden_level_column_is_named_not_an_effect() {
    let factor = |seed: u64| 0.85 + 0.07 * ((seed * 3) % 10) as f64 / 9.0;
    let named = column_named(
        "saturated",
        |seed| HiddenColumn::Saturated(factor(seed)),
        |r| {
            assert!(
                r.verdict.explanation.contains("where `saturated` = 1"),
                "{}",
                summary(r)
            );
            let c = r.column_terms.iter().find(|c| c.column == "saturated");
            assert_eq!(c.unwrap().form, "levels");
            // `mode` is named for the angle, which the model reads: not a column term.
            assert!(r.column_terms.iter().all(|c| c.column != "mode"));
            assert!(r.columns_skipped.iter().any(|n| n.contains("`mode`")));
        },
    );
    assert!(named >= 9, "named in {named} of 10");
}

#[test]
fn a_hidden_continuous_column_is_named_not_an_effect() {
    let drop = |seed: u64| 0.10 + 0.10 * ((seed * 7) % 10) as f64 / 9.0;
    let named = column_named(
        "weathering",
        |seed| HiddenColumn::Weathering(drop(seed)),
        |r| {
            let c = r.column_terms.iter().find(|c| c.column == "weathering");
            assert_ne!(c.unwrap().form, "levels");
        },
    );
    assert!(named >= 9, "named in {named} of 10");
}

#[test]
fn null_tables_with_other_forms_do_not_cry_wolf_for_the_peak() {
    let mut wolves = 0;
    for seed in 1..=20u64 {
        let setup = Setup {
            known: Hidden::HyperbolicDegradation,
            residual: ResidualLaw::Shared,
            ..Setup::new(Hidden::None, 60)
        };
        let r = diagnose(&setup, seed, None, &["asperity_degradation"]);
        let peak = on(&r, "peak");
        let wolf = peak.verdict.kind == "missing_effect";
        println!("null seed {seed}: {wolf} {}", summary(&r));
        wolves += wolf as usize;
    }
    assert!(
        wolves <= 1,
        "false missing_effect for the peak in {wolves} of 20"
    );
}

/// Each catalogue effect, hidden in the generator's own form.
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

fn power(noise: f64, rows: usize) {
    let mut failures = vec![];
    for (effect, hidden, residual, current) in POWER {
        let mut named = 0;
        for seed in 1..=10u64 {
            let setup = Setup {
                residual,
                noise,
                ..Setup::new(hidden, rows)
            };
            let r = diagnose(&setup, seed, None, current);
            let q = if effect == "residual_friction" {
                "residual"
            } else {
                "peak"
            };
            let judged = on(&r, q);
            // Named as missing: weak evidence pointing to it is no hit here.
            let hit = judged.verdict.kind == "missing_effect"
                && judged.verdict.effect.as_deref() == Some(effect);
            let cut = judged
                .candidates
                .iter()
                .find(|c| c.effect == effect)
                .map_or(0.0, |c| 1.0 - c.rmse_mpa / judged.rmse_mpa);
            println!(
                "{effect} {noise} {rows} seed {seed}: {hit} cut {cut:.2} {}",
                summary(&r)
            );
            if hit && cut < 0.25 {
                failures.push(format!("{effect} seed {seed}: {q} error cut by {cut:.2}"));
            }
            named += hit as usize;
        }
        if named < 8 {
            failures.push(format!("{effect}: {named} of 10"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn every_effect_is_found_at_3_pct_noise_60_rows() {
    power(0.03, 60);
}

#[test]
fn every_effect_is_found_at_5_pct_noise_40_rows() {
    power(0.05, 40);
}

#[test]
fn a_residual_friction_truth_is_named_for_the_residual_strength() {
    for seed in [1u64, 2, 3] {
        let setup = Setup {
            residual: ResidualLaw::FrictionBelow(5.0),
            ..Setup::new(Hidden::None, 60)
        };
        let r = diagnose(&setup, seed, None, &[]);
        let res = on(&r, "residual");
        assert_eq!(
            res.verdict.effect.as_deref(),
            Some("residual_friction"),
            "{}",
            summary(&r)
        );
        assert_eq!(
            on(&r, "peak").verdict.kind,
            "no_missing_effect",
            "{}",
            summary(&r)
        );
        assert_eq!(r.verdict.quantity.as_deref(), Some("residual"));
        assert_eq!(r.verdict.effect.as_deref(), Some("residual_friction"));
        // Unevenness lowers the combined AICc too (it frees the peak), but it acts on
        // the peak only: never credited for the residual strength.
        let u = res
            .candidates
            .iter()
            .find(|c| c.effect == "unevenness")
            .unwrap();
        assert!(!u.acts_on_quantity && !u.significant);
    }
}

/// The same with a degradation the model knows in another form (hyperbolic in the truth,
/// exponential in the ROM): the residual strength's missing friction angle is still what
/// is named, and never a peak effect.
#[test]
fn a_residual_friction_truth_beside_a_known_degradation() {
    for seed in [4u64, 5, 6] {
        let setup = Setup {
            known: Hidden::HyperbolicDegradation,
            residual: ResidualLaw::FrictionBelow(5.0),
            ..Setup::new(Hidden::None, 60)
        };
        let r = diagnose(&setup, seed, None, &["asperity_degradation"]);
        println!("seed {seed}: {}", summary(&r));
        let res = on(&r, "residual");
        assert_eq!(
            res.verdict.effect.as_deref(),
            Some("residual_friction"),
            "{}",
            summary(&r)
        );
        assert_ne!(
            on(&r, "peak").verdict.kind,
            "missing_effect",
            "{}",
            summary(&r)
        );
    }
}

/// A column that weakens both strengths is named for both, each judged on its own points.
#[test]
fn a_column_in_both_strengths_is_named_for_both() {
    for seed in 1..=5u64 {
        let setup = Setup {
            column: HiddenColumn::Saturated(0.88),
            residual: ResidualLaw::Shared,
            ..Setup::new(Hidden::None, 60)
        };
        let r = diagnose(&setup, seed, Some("saturated"), &[]);
        for q in ["peak", "residual"] {
            let v = &on(&r, q).verdict;
            assert_eq!(
                v.kind,
                "unexplained_structure",
                "{q} seed {seed}: {}",
                summary(&r)
            );
            assert_eq!(v.covariate.as_deref(), Some("saturated"), "{q} seed {seed}");
        }
    }
}
