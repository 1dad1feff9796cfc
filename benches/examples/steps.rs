//! A fixed workload for instruction counting (`valgrind --tool=callgrind`), which is
//! repeatable where wall-clock benches on a shared machine are not:
//! `cargo build --release -p rockjoint-benches --example steps &&
//!  valgrind --tool=callgrind target/release/examples/steps 300`
//! (add `--collect-atstart=no --toggle-collect='steps::measured*'` to count the measured
//! steps without the set-up).
//! Optional arguments after the step count: resolution (`coarse`, `graded`, `medium`,
//! `paper`) and thread count, for profiling with `perf record`. It prints the wall time of the measured
//! steps (ns per particle-step), the contact and bond counts and the state hash.

use rockjoint_benches::loaded_specimen;
use rockjoint_core::params::Resolution;
use rockjoint_run::exec::Rayon;

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let resolution = match std::env::args().nth(2).as_deref() {
        None => Resolution::Coarse,
        Some(name) => Resolution::from_name(name)
            .unwrap_or_else(|| panic!("unknown resolution {name}: coarse, graded, medium, paper")),
    };
    let threads: usize = std::env::args()
        .nth(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let exec = Rayon::new(threads).expect("pool");
    let (mut spec, _) = loaded_specimen(resolution, &exec);
    let start = spec.world.state.step;
    let clock = std::time::Instant::now();
    // On the pool's threads, as the CLI runs (see `Rayon::install`).
    exec.install(|| measured(&mut spec, &exec, steps));
    let elapsed = clock.elapsed().as_secs_f64();
    let n = spec.world.state.particles as u64;
    let bonds = spec.world.intact_bonds();
    let hash = spec.world.state_hash();
    println!(
        "{} particle-steps in {:.3} s ({:.1} ns each), {} contact records, {} intact bonds, state {:016x}",
        n * (spec.world.state.step - start),
        elapsed,
        elapsed * 1e9 / (n * (spec.world.state.step - start)).max(1) as f64,
        spec.world.state.contacts,
        bonds,
        hash
    );
}

/// The measured steps, apart from the set-up, so that callgrind can count them alone:
/// `--collect-atstart=no --toggle-collect='steps::measured*'`.
#[inline(never)]
fn measured(spec: &mut rockjoint_run::specimen::Specimen, exec: &Rayon, steps: u64) {
    spec.world.run(exec, steps).expect("steps");
}
