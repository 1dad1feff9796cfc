//! A fixed workload for instruction counting (`valgrind --tool=callgrind`), which is
//! repeatable where wall-clock benches on a shared machine are not:
//! `cargo build --release -p rockjoint-benches --example steps &&
//!  valgrind --tool=callgrind target/release/examples/steps 300`.

use rockjoint::exec::Rayon;
use rockjoint_benches::loaded_specimen;
use rockjoint_core::params::Resolution;

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let exec = Rayon::new(1).expect("pool");
    let (mut spec, _) = loaded_specimen(Resolution::Coarse, &exec);
    let start = spec.world.state.step;
    spec.world.run(&exec, steps).expect("steps");
    let n = spec.world.state.particles as u64;
    println!(
        "{} particle-steps, state {:016x}",
        n * (spec.world.state.step - start),
        spec.world.state_hash()
    );
}
