//! One pre-peak cycle (A = 0.5, zero lower bound) of a consolidated 15 deg / 1 MPa
//! specimen, at coarse and medium resolution, one thread (serial executor, as the paper
//! job and sweeps run their simulations). Each iteration grows a copy of the state after
//! one cycle by one more cycle (`CyclicShear::extend_cycles`).
//! Report: median time per cycle; steps per cycle and particle count are printed.

use criterion::{criterion_group, criterion_main, Criterion};
use rockjoint_cli::paper::table2_cases;
use rockjoint_core::exec::Serial;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_run::exec::Rayon;
use rockjoint_run::packing_cache::PackingCache;
use rockjoint_run::shear_test::{CyclicRun, Stop};
use rockjoint_run::specimen::build_specimen;

fn cycle(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycle");
    group.sample_size(10);
    for resolution in [Resolution::Coarse, Resolution::Medium] {
        let mut p = RunParams::at(resolution);
        p.specimen.angle_deg = 15.0;
        p.loading.normal_stress_pa = 1.0e6;
        let cache = PackingCache::new(
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/bench-cache"),
        );
        let exec = Rayon::new(0).expect("pool");
        let mut spec = build_specimen(&p, &exec, Some(&cache)).expect("specimen");
        // The cycle's upper bound from the measured 15/1 mean of the bundled Table 2
        // (1.086 MPa) rather than a simulated peak: the bench then needs no direct run, and
        // A x 1.086 MPa stays below the simulated peak (coarse: 1.106 MPa).
        let measured = table2_cases()
            .into_iter()
            .find(|c| c.angle_deg == 15.0 && c.normal_stress_mpa == 1.0)
            .expect("the bundled Table 2 has the 15 deg / 1 MPa case (unit-tested in paper.rs)");
        let cyclic = CyclicSpec {
            amplitude: 0.5,
            direct_peak_pa: measured.measured_mpa * 1.0e6,
            cycles: 1,
            lower_bound: LowerBound::Zero,
        };
        let mut run = CyclicRun::new(&p, &cyclic, spec.assembly.timestep_s).expect("protocol");
        let stop = run.drive(&mut spec.world, &Serial, true, |_, _| {});
        assert_eq!(stop, Stop::CyclingDone);
        let n = spec.world.state.particles;
        let probe_steps = {
            let (mut s, mut r) = (spec.clone(), run.clone());
            let before = s.world.state.step;
            r.protocol.extend_cycles(2, &s.world).expect("extend");
            r.drive(&mut s.world, &Serial, true, |_, _| {});
            s.world.state.step - before
        };
        eprintln!(
            "cycle/{}: {n} particles, {probe_steps} steps per cycle",
            resolution.name()
        );
        group.bench_function(format!("{}/{}p", resolution.name(), n), |b| {
            b.iter_batched(
                || (spec.clone(), run.clone()),
                |(mut s, mut r)| {
                    r.protocol.extend_cycles(2, &s.world).expect("extend");
                    r.drive(&mut s.world, &Serial, true, |_, _| {})
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, cycle);
criterion_main!(benches);
