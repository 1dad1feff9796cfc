//! Determinism: the same inputs give the same bits, whatever executes the passes.
//!
//! The golden hash below identifies the integer state after packing genesis, assembly,
//! consolidation and the start of a direct shear of a breakable coarse specimen. It is
//! checked in the dev profile and in release by `.ci/run`, with one and two threads and
//! an odd chunking. A change of this hash must be a conscious, explained change (physics
//! or integer scales changed): update it in the same commit and say why.

use rockjoint::exec::Rayon;
use rockjoint_core::exec::{Chunked, Executor, Serial};
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::direct::{DirectShear, Event};
use rockjoint_core::specimen::{assembly, packing};
use rockjoint_core::world::World;

/// Golden state hash (see module docs).
const GOLDEN: u64 = 0xa367_f45c_e55f_7664;

fn params() -> RunParams {
    let mut p = RunParams::default();
    p.specimen.radius_factor = Resolution::Coarse.radius_factor();
    p.specimen.angle_deg = 30.0;
    p.loading.normal_stress_pa = 2.0e6;
    p.loading.max_disp_m = 0.15e-3;
    p.loading.max_consolidation_steps = 2000;
    p
}

fn run<E: Executor>(exec: &E) -> (u64, u64, u64) {
    let p = params();
    let n = packing::particle_count(&p);
    let store = rockjoint::store::VecStore::new(n + 1, assembly::grid_cells(&p));
    let mut world = World::new(store, packing::packing_constants(&p).expect("constants"));
    packing::generate(&mut world, &p, exec).expect("packing");
    let report = assembly::assemble(&mut world, &p).expect("assembly");
    let mut proto = DirectShear::new(&p, report.timestep_s).expect("protocol");
    while proto.advance(&mut world, exec).expect("step") != Event::Finished {}
    let cracks = world.state.cracks.tensile + world.state.cracks.shear;
    (world.state_hash(), world.state.step, cracks)
}

#[test]
fn same_bits_for_every_executor_and_the_golden_hash() {
    let serial = run(&Serial);
    let one = run(&Rayon::new(1).expect("pool"));
    let two = run(&Rayon::new(2).expect("pool"));
    let odd = run(&Chunked(97));
    println!(
        "state hash {:016x} after {} steps, {} cracks",
        serial.0, serial.1, serial.2
    );
    assert_eq!(serial, one);
    assert_eq!(serial, two, "two threads");
    assert_eq!(serial, odd, "chunks of 97 in reverse order");
    assert_eq!(serial.0, GOLDEN, "golden hash changed: {:016x}", serial.0);
}
