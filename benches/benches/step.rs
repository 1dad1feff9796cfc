//! One DEM timestep (contact pass, crack collection, particle pass, frame) of a loaded
//! specimen, at coarse / medium / paper resolution, on one and two threads.
//! Report: median time per step / particle count = ns per particle-step. The steps run on
//! the pool's threads, as in the CLI.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rockjoint_benches::loaded_specimen;
use rockjoint_core::params::Resolution;
use rockjoint_run::exec::Rayon;

/// Resolutions to bench: `ROCKJOINT_BENCH_RESOLUTIONS=coarse,medium` (default: all three;
/// the paper-resolution packing takes a minute to generate the first time).
fn resolutions() -> Vec<Resolution> {
    let all = [Resolution::Coarse, Resolution::Medium, Resolution::Paper];
    match std::env::var("ROCKJOINT_BENCH_RESOLUTIONS") {
        Ok(list) => all
            .into_iter()
            .filter(|r| list.split(',').any(|n| n.trim() == r.name()))
            .collect(),
        Err(_) => all.to_vec(),
    }
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(20);
    for resolution in resolutions() {
        for threads in [1usize, 2] {
            let exec = Rayon::new(threads).expect("pool");
            let (mut spec, _) = loaded_specimen(resolution, &exec);
            let n = spec.world.state.particles as u64;
            group.throughput(Throughput::Elements(n));
            // The steps run inside the pool, as the CLI's runs do (`Rayon::install`): each
            // pass then forks from a worker instead of being injected from outside and
            // waking the pool twice per step.
            group.bench_function(format!("{}/{}t/{}p", resolution.name(), threads, n), |b| {
                b.iter_custom(|iters| {
                    exec.install(|| {
                        let start = std::time::Instant::now();
                        for _ in 0..iters {
                            spec.world.step(&exec).expect("step");
                        }
                        start.elapsed()
                    })
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
