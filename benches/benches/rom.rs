//! The reduced-order model: one prediction (every effect on), the fit of a 63-row table,
//! a diagnosis over the whole catalogue, and the command's whole diagnosis (peak and
//! residual judged apart, column terms for `amplitude`, `cycles`, `moisture` and a
//! hidden `saturated` column, pairs and triples of effects, the reference fit of the noise
//! floor) of a 60-row table with residual strengths, and of a 60-row table with two effects
//! missing at once (the bare model: the pair is what is named).
//! Tables from the tests' independent ground truth (`rockjoint_tests::ground_truth`).

use criterion::{criterion_group, criterion_main, Criterion};
use rockjoint_core::diagnose;
use rockjoint_core::rom::fit::{fit, FitOptions};
use rockjoint_core::rom::model::predict;
use rockjoint_core::rom::{Condition, ModelSpec, Observation, Params};
use rockjoint_tests::ground_truth::{
    csv_with, table, table_of, Hidden, HiddenColumn, ResidualLaw, Setup,
};
use std::hint::black_box;

fn data() -> Vec<Observation> {
    table(Hidden::ShearThrough, 1, 63)
        .iter()
        .map(|r| r.observation)
        .collect()
}

fn bench(c: &mut Criterion) {
    let full = (0..rockjoint_core::rom::effects::CATALOGUE.len())
        .fold(ModelSpec::BASELINE, |s, i| s.with(i).unwrap());
    let params = Params::defaults(&full);
    let cond = Condition {
        angle_deg: 30.0,
        normal_stress_mpa: 2.0,
        amplitude: 0.5,
        cycles: 50.0,
    };
    c.bench_function("rom/predict_all_effects", |b| {
        b.iter(|| predict(black_box(&full), black_box(&params), black_box(&cond)))
    });
    let rows = data();
    let shear = ModelSpec::BASELINE
        .with(rockjoint_core::rom::effects::index_of("shear_through").unwrap())
        .unwrap();
    let options = FitOptions {
        explore: shear,
        ..FitOptions::default()
    };
    c.bench_function("rom/fit_63_rows_shear_through", |b| {
        b.iter(|| {
            fit(
                &shear,
                black_box(&rows),
                &Params::defaults(&shear),
                &options,
            )
            .unwrap()
        })
    });
    let mut g = c.benchmark_group("rom/diagnose");
    g.sample_size(10);
    g.bench_function("catalogue_63_rows", |b| {
        b.iter(|| diagnose::diagnose(&ModelSpec::BASELINE, black_box(&rows), None).unwrap())
    });
    let setup = Setup {
        residual: ResidualLaw::Shared,
        column: HiddenColumn::Saturated(0.88),
        ..Setup::new(Hidden::None, 60)
    };
    let text = csv_with(&table_of(&setup, 1), Some("saturated"));
    let lab = rockjoint_run::measurements::Table::parse(
        std::path::Path::new("bench.csv"),
        text.as_bytes(),
    )
    .unwrap();
    g.bench_function("report_with_columns_60_rows", |b| {
        b.iter(|| {
            rockjoint_run::diagnosis::report_with(
                &ModelSpec::BASELINE,
                None,
                "bench",
                black_box(&lab),
            )
            .unwrap()
        })
    });
    let two = Setup {
        also: Hidden::Degradation,
        ..Setup::new(Hidden::ShearThrough, 60)
    };
    let text = csv_with(&table_of(&two, 1), None);
    let lab = rockjoint_run::measurements::Table::parse(
        std::path::Path::new("bench-two.csv"),
        text.as_bytes(),
    )
    .unwrap();
    g.bench_function("report_two_missing_60_rows", |b| {
        b.iter(|| {
            rockjoint_run::diagnosis::report_with(
                &ModelSpec::BASELINE,
                None,
                "bench",
                black_box(&lab),
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
