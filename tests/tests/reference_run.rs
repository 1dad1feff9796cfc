//! The reference run of `rockjoint_core::reference` (also run on a Cortex-M4F under qemu by
//! `firmware/cortex-m`, see .ci/run): its state hash is golden, and the same in a
//! fixed-array store (the firmware's) as in the host's `Vec` store.

use rockjoint_core::reference;
use rockjoint_core::specimen::{assembly::grid_cells, packing::particle_count};
use rockjoint_core::store::ArrayStore;
use rockjoint_run::store::VecStore;

/// The reference run's state hash after [`reference::STEPS`] steps. A change is a change of
/// the physics or of its integer arithmetic: explain it in the commit.
const GOLDEN: u64 = 0xe303_211c_6f6d_5198;

/// The firmware's capacities (firmware/cortex-m/src/main.rs keeps the same numbers).
type FirmwareStore = ArrayStore<256, 1024, 1024, 64>;

#[test]
fn reference_run_is_golden_in_both_stores() {
    let p = reference::params();
    let n = particle_count(&p);
    let from_vec = reference::run(VecStore::new(n + 1, grid_cells(&p)), reference::STEPS)
        .expect("reference run");
    // The array store is large for a stack: build it on a thread with room.
    let from_array = std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(|| {
            let mut store = Box::new(FirmwareStore::new());
            reference::run(&mut *store, reference::STEPS)
        })
        .expect("thread")
        .join()
        .expect("no panic")
        .expect("reference run in the firmware's store");
    eprintln!(
        "reference run: {n} particles, grid {} cells, hash {from_vec:016x}",
        grid_cells(&p)
    );
    assert_eq!(from_vec, from_array, "the store changed the bits");
    assert_eq!(
        from_vec, GOLDEN,
        "golden reference hash changed: {from_vec:#018x}"
    );
}

#[test]
fn a_store_too_small_is_an_error_not_a_panic() {
    let mut store = Box::new(ArrayStore::<40, 64, 1024, 8>::new());
    assert!(reference::run(&mut *store, 10).is_err());
}

#[test]
fn firmware_store_size_per_particle() {
    use rockjoint_core::contact::{Contact, ContactForce};
    use rockjoint_core::cracks::CrackEvent;
    use rockjoint_core::particle::Particle;
    use std::mem::size_of;
    // The formula of docs/design.md: P (particle + 2 index words + its wear damage) + C (2
    // contacts, a force, an adjacency pair) + 4 G + K crack events. (Host sizes equal the
    // Cortex-M's here: the fields are 64- and 32-bit integers, alignment 8 on both.)
    let formula = 256 * (size_of::<Particle>() + 8 + 8)
        + 1024 * (2 * size_of::<Contact>() + size_of::<ContactForce>() + 8)
        + 4 * 1024
        + 64 * size_of::<CrackEvent>();
    eprintln!(
        "particle {} B, contact {} B, force {} B, crack {} B; store {} B",
        size_of::<Particle>(),
        size_of::<Contact>(),
        size_of::<ContactForce>(),
        size_of::<CrackEvent>(),
        size_of::<FirmwareStore>()
    );
    assert_eq!(size_of::<FirmwareStore>(), formula);
}
