//! A fixed workload for instruction counting (`valgrind --tool=callgrind`), which is
//! repeatable where wall-clock benches on a shared machine are not:
//! `cargo build --release -p rockjoint-benches --example steps &&
//!  valgrind --tool=callgrind target/release/examples/steps 300`.
//! Optional arguments after the step count: resolution (`coarse`, `medium`, `paper`) and
//! thread count, for profiling with `perf record`.

use rockjoint::exec::Rayon;
use rockjoint_benches::loaded_specimen;
use rockjoint_core::params::Resolution;

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let resolution = match std::env::args().nth(2).as_deref() {
        None | Some("coarse") => Resolution::Coarse,
        Some("medium") => Resolution::Medium,
        Some("paper") => Resolution::Paper,
        Some(other) => panic!("unknown resolution {other}"),
    };
    let threads: usize = std::env::args()
        .nth(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let exec = Rayon::new(threads).expect("pool");
    let (mut spec, _) = loaded_specimen(resolution, &exec);
    let start = spec.world.state.step;
    spec.world.run(&exec, steps).expect("steps");
    let n = spec.world.state.particles as u64;
    let bonds = spec.world.intact_bonds();
    let hash = spec.world.state_hash();
    println!(
        "{} particle-steps, {} contact records, {} intact bonds, state {:016x}",
        n * (spec.world.state.step - start),
        spec.world.state.contacts,
        bonds,
        hash
    );
}
