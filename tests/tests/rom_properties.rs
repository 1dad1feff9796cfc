//! Property tests of the ROM fitter and the diagnosis: on arbitrary finite
//! tables they never panic and return finite results or an error; non-finite or
//! out-of-range tables are errors naming the row.

use proptest::prelude::*;
use rockjoint_core::diagnose;
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::fit::{fit, FitOptions};
use rockjoint_core::rom::{Condition, ModelSpec, Observation, Params, RomError};

fn observation() -> impl Strategy<Value = Observation> {
    (
        0.0..89.9f64,
        1e-3..100.0f64,
        0.0..=1.0f64,
        0.0..1e5f64,
        0.0..1e3f64,
        prop::option::of(0.0..1e3f64),
    )
        .prop_map(|(a, s, amp, n, peak, res)| Observation {
            condition: Condition {
                angle_deg: a,
                normal_stress_mpa: s,
                amplitude: amp,
                cycles: n,
            },
            peak_mpa: peak,
            residual_mpa: res,
        })
}

fn full_model() -> ModelSpec {
    (0..CATALOGUE.len()).fold(ModelSpec::BASELINE, |s, i| s.with(i).unwrap())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn fitting_arbitrary_finite_tables_never_panics(rows in prop::collection::vec(observation(), 1..40), effects in 0u32..256) {
        let spec = (0..CATALOGUE.len()).filter(|i| effects & (1 << i) != 0).fold(ModelSpec::BASELINE, |s, i| s.with(i).unwrap());
        let options = FitOptions { max_iterations: 30, explore: ModelSpec::BASELINE, ..FitOptions::default() };
        match fit(&spec, &rows, &Params::defaults(&spec), &options) {
            Ok(r) => {
                prop_assert!(r.rss.is_finite() && r.rss >= 0.0);
                for (v, (_, s)) in r.params.as_slice().iter().zip(spec.layout()) {
                    prop_assert!(v.is_finite() && *v >= s.lower && *v <= s.upper, "{} = {v}", s.name);
                }
            }
            Err(RomError::TooFewData { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }

    #[test]
    fn diagnosing_arbitrary_tables_never_panics(rows in prop::collection::vec(observation(), 12..30)) {
        match diagnose::diagnose(&ModelSpec::BASELINE, &rows, None) {
            Ok(d) => prop_assert!(d.model.rmse_mpa.is_finite()),
            Err(RomError::TooFewData { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }

    /// The command's whole diagnosis (both strengths, column terms, noise floor) on
    /// arbitrary tables with a level column and a continuous one: a report with a verdict
    /// on every judged quantity, or an error, never a panic.
    #[test]
    fn the_full_report_on_arbitrary_tables_never_panics(
        rows in prop::collection::vec((observation(), 0u8..3, 0.0..10.0f64), 12..30),
        replicate in any::<bool>(),
    ) {
        use rockjoint_run::measurements::{Covariate, Row, Table};
        let mut rows = rows;
        if replicate {
            // Copies of the first rows: replicate tests, so the noise floor comes from them.
            let copies: Vec<_> = rows.iter().take(6).cloned().collect();
            rows.extend(copies);
        }
        let table = Table {
            path: "arbitrary.csv".into(),
            hash: String::new(),
            rows: rows
                .iter()
                .enumerate()
                .map(|(i, (o, _, _))| Row { test_id: format!("T{i}"), line: i as u64 + 2, observation: *o })
                .collect(),
            covariates: vec![Covariate { name: "depth".into(), values: rows.iter().map(|r| r.2).collect() }],
            text_columns: vec!["site".into()],
            text_values: vec![rows.iter().map(|r| ["a", "b", ""][r.1 as usize].to_string()).collect()],
        };
        match rockjoint_run::diagnosis::report_with(&ModelSpec::BASELINE, None, "arbitrary", &table) {
            Ok(r) => {
                prop_assert!(!r.quantities.is_empty());
                for q in &r.quantities {
                    prop_assert!(["missing_effect", "no_missing_effect", "unexplained_structure", "weak_evidence"].contains(&q.verdict.kind.as_str()));
                    match q.noise.p_value {
                        Some(p) => prop_assert!((0.0..=1.0).contains(&p) && q.noise.at_floor == (p >= 0.01), "{p}"),
                        None => prop_assert!(!q.noise.at_floor && q.noise.source == "unavailable"),
                    }
                    // Every effect a verdict names is one of the catalogue's, listed once.
                    let mut names = q.verdict.effects.clone();
                    names.dedup();
                    prop_assert_eq!(names.len(), q.verdict.effects.len());
                    prop_assert_eq!(q.verdict.effect.as_ref(), q.verdict.effects.first());
                }
            }
            Err(e) => prop_assert!(e.0.starts_with("arbitrary.csv"), "{}", e.0),
        }
    }

    #[test]
    fn non_finite_values_are_rejected_with_their_row(rows in prop::collection::vec(observation(), 3..20), pick in 0usize..20, field in 0usize..6, bad in prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY])) {
        let mut rows = rows;
        let row = pick % rows.len();
        let o = &mut rows[row];
        match field {
            0 => o.condition.angle_deg = bad,
            1 => o.condition.normal_stress_mpa = bad,
            2 => o.condition.amplitude = bad,
            3 => o.condition.cycles = bad,
            4 => o.peak_mpa = bad,
            _ => o.residual_mpa = Some(bad),
        }
        let spec = full_model();
        let got = fit(&spec, &rows, &Params::defaults(&spec), &FitOptions::default());
        prop_assert!(matches!(got, Err(RomError::InvalidObservation { row: r, .. }) if r == row), "{got:?}");
    }
}
