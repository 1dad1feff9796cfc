//! Determinism: the same inputs give the same bits, whatever executes the passes.
//!
//! The golden hash below identifies the integer state after packing genesis, assembly,
//! consolidation and the start of a direct shear of a breakable coarse specimen. It is
//! checked in the dev profile and in release by `.ci/run`, with one and two threads and
//! an odd chunking. A change of this hash must be a conscious, explained change (physics
//! or integer scales changed): update it in the same commit and say why.

use rockjoint_core::exec::{Chunked, Executor, Serial};
use rockjoint_core::params::{MaterialParams, Resolution, Reversal, RunParams};
use rockjoint_core::protocol::cyclic::{CyclicShear, CyclicSpec, Event as CyclicEvent, LowerBound};
use rockjoint_core::protocol::direct::{DirectShear, Event};
use rockjoint_core::reference;
use rockjoint_core::specimen::{assembly, packing};
use rockjoint_core::store::Store;
use rockjoint_core::world::World;
use rockjoint_run::exec::Rayon;

/// Golden state hash (see module docs). History: `cf618d0682d2cda4` until the hand-calibrated
/// smooth joint became the default (2026-12-15: joint planes averaged over two contact
/// radii, mu_j = 0.27); `a6f22a71ec388821` until the defaults became the set
/// `rockjoint calibrate` fitted over packings (2026-12-17: moduli, bond strengths, joint
/// friction and window; docs/calibration.md). Each former set keeps its hash (tests below).
const GOLDEN: u64 = 0x0467_8fdd_6db5_b855;
/// The paper's set (`data/paper-parameters.toml`).
const PAPER_SET: u64 = 0xcf61_8d06_82d2_cda4;
/// The hand-calibrated set (`rockjoint_core::reference::material`).
const HAND_CALIBRATED_SET: u64 = 0xa6f2_2a71_ec38_8821;

fn params() -> RunParams {
    // The coarse calibrated set, uniform discs: the golden hash names it.
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.angle_deg = 30.0;
    p.loading.normal_stress_pa = 2.0e6;
    p.loading.max_disp_m = 0.15e-3;
    p.loading.max_consolidation_steps = 2000;
    p
}

fn run<E: Executor>(exec: &E) -> (u64, u64, u64) {
    run_with(&params(), exec)
}

fn run_with<E: Executor>(p: &RunParams, exec: &E) -> (u64, u64, u64) {
    let mut world = sheared(p, exec, |_| {});
    let cracks = world.state.cracks.tensile + world.state.cracks.shear;
    (world.state_hash(), world.state.step, cracks)
}

type TestWorld = World<rockjoint_run::store::VecStore>;

/// Packing genesis and assembly of `p`; the world and its timestep (s).
fn assembled<E: Executor>(p: &RunParams, exec: &E) -> (TestWorld, f64) {
    let n = packing::particle_count(p);
    let store = rockjoint_run::store::VecStore::new(n + 1, assembly::grid_cells(p));
    let mut world = World::new(store, packing::packing_constants(p).expect("constants"));
    let valid = p.checked().expect("valid parameters");
    packing::generate(&mut world, &valid, exec).expect("packing");
    let report = assembly::assemble(&mut world, &valid).expect("assembly");
    (world, report.timestep_s)
}

/// Packing genesis, assembly, then `before_shear` (a test's change to the assembled world)
/// and the direct shear of `p` to its end.
fn sheared<E: Executor>(
    p: &RunParams,
    exec: &E,
    before_shear: impl FnOnce(&mut TestWorld),
) -> TestWorld {
    let (mut world, timestep_s) = assembled(p, exec);
    before_shear(&mut world);
    let mut proto = DirectShear::new(p, timestep_s).expect("protocol");
    while proto.advance(&mut world, exec).expect("step") != Event::Finished {}
    world
}

#[test]
fn same_bits_for_every_executor_and_the_golden_hash() {
    let serial = run(&Serial);
    let one = run(&Rayon::new(1).expect("pool"));
    let two = run(&Rayon::new(2).expect("pool"));
    // As the CLI runs: the loop on a pool thread, the other worker polling for the halves.
    let pool = Rayon::new(2).expect("pool");
    let installed = pool.install(|| run(&pool));
    let odd = run(&Chunked(97));
    println!(
        "state hash {:016x} after {} steps, {} cracks",
        serial.0, serial.1, serial.2
    );
    assert_eq!(serial, one);
    assert_eq!(serial, two, "two threads");
    assert_eq!(serial, installed, "two threads, installed");
    assert_eq!(serial, odd, "chunks of 97 in reverse order");
    assert_eq!(serial.0, GOLDEN, "golden hash changed: {:016x}", serial.0);
}

/// The former defaults keep the bits they had: the paper's set (the bundled
/// `data/paper-parameters.toml`) and the hand-calibrated one. A recalibration changes
/// values, not the physics.
#[test]
fn the_former_parameter_sets_keep_their_golden_hashes() {
    for (material, golden, name) in [
        (MaterialParams::paper(), PAPER_SET, "paper"),
        (
            reference::material(),
            HAND_CALIBRATED_SET,
            "hand-calibrated",
        ),
    ] {
        let mut p = params();
        p.material = material;
        let (hash, ..) = run_with(&p, &Rayon::new(2).expect("pool"));
        assert_eq!(hash, golden, "{name} set hash: {hash:016x}");
    }
}

/// Positions, velocities, rotations and roles of every particle, the frame and the crack
/// tally: the physical state, without the neighbour-search bookkeeping.
fn motion(world: &mut TestWorld) -> Vec<i64> {
    let n = world.state.particles as usize;
    let mut out = vec![
        world.state.cracks.tensile as i64,
        world.state.cracks.shear as i64,
    ];
    out.extend(world.state.frame.offset);
    for p in &world.store.slices().particles[..n] {
        out.extend([p.pos[0], p.pos[1], p.vel[0], p.vel[1], p.angle, p.spin]);
        out.push(p.role as i64);
    }
    out
}

/// The Verlet skin only decides how often the neighbour search runs; the physics must not
/// depend on it. A skin a quarter of the default (searches often, records made and dropped
/// all the time) and one twice the default (few searches) must give the same bits in
/// every particle. This fails if a search came too late (a missed contact), or if a
/// contact's state depended on when its record was made.
#[test]
fn physics_does_not_depend_on_the_verlet_skin() {
    let run_with = |skin_num: i64, skin_den: i64| {
        let mut p = params();
        p.loading.max_disp_m = 0.5e-3;
        let mut searches = 0;
        let mut world = sheared(&p, &Serial, |world| {
            world.constants.skin = world.constants.skin * skin_num / skin_den;
            world.state.needs_rebuild = true;
            searches = world.state.rebuilds;
        });
        (motion(&mut world), world.state.rebuilds - searches)
    };
    let (base, base_searches) = run_with(1, 4);
    let (wide, wide_searches) = run_with(2, 1);
    println!("searches: {base_searches} with a quarter skin, {wide_searches} with twice the skin");
    assert!(
        wide_searches * 4 < base_searches,
        "a wider skin must search less often: {wide_searches} vs {base_searches}"
    );
    assert_eq!(base.len(), wide.len());
    let first = base.iter().zip(&wide).position(|(a, b)| a != b);
    assert_eq!(first, None, "state differs at index {first:?}");
}

/// `material.joint_contact_moment` is wired through to the stepping loop: with it, the
/// smooth joints' force records carry moments (the force acts at the contact point) and
/// the run leaves the golden bits; without it, no joint turns a disc. Same bits on one and
/// two threads either way.
#[test]
fn joint_contact_moment_turns_the_discs_on_the_joint() {
    use rockjoint_core::contact::Model;
    // Hash and the moments of every loaded joint at the end of the run.
    let run = |on: bool, threads: usize| {
        let mut p = params();
        p.material.joint_contact_moment = on;
        let mut world = sheared(&p, &Rayon::new(threads).expect("pool"), |_| {});
        let k = world.state.contacts as usize;
        let s = world.store.slices();
        let moments: Vec<[i64; 2]> = s.contacts[..k]
            .iter()
            .zip(s.forces.iter())
            .filter(|(c, f)| matches!(c.model, Model::Joint(_)) && f.force != [0, 0])
            .map(|(_, f)| f.moment)
            .collect();
        (world.state_hash(), moments)
    };
    let (off_hash, off) = run(false, 1);
    let (on_hash, on) = run(true, 1);
    assert_eq!(off_hash, GOLDEN);
    assert!(!off.is_empty() && off.iter().all(|m| *m == [0, 0]));
    let turning = on.iter().filter(|m| **m != [0, 0]).count();
    assert!(
        turning * 2 > on.len(),
        "{turning} of {} loaded joints turn their discs",
        on.len()
    );
    assert_ne!(on_hash, GOLDEN);
    assert_eq!(run(true, 2).0, on_hash, "two threads");
}

/// `material.joint_installed_only` is PFC's assignment of the smooth joint: the pairs
/// touching across the profile at assembly are joints while they touch, every other
/// contact across it is a grain contact. Checked on the contact list at the end of the
/// run; without the option records out of touch stay joints. Same bits on one and two
/// threads.
#[test]
// Not a golden hash: run in release only (the dev-profile stage checks the golden ones).
#[cfg_attr(debug_assertions, ignore = "release only")]
fn joint_installed_only_keeps_the_joint_on_the_contacts_of_its_installation() {
    use rockjoint_core::contact::Model;
    use std::collections::BTreeSet;
    let touching = |w: &mut TestWorld, a: u32, b: u32| {
        let s = w.store.slices();
        let (pa, pb) = (&s.particles[a as usize], &s.particles[b as usize]);
        let d = [
            (pb.pos[0] - pa.pos[0]) as i128,
            (pb.pos[1] - pa.pos[1]) as i128,
        ];
        let r = (pa.radius + pb.radius) as i128;
        d[0] * d[0] + d[1] * d[1] < r * r
    };
    let run = |on: bool, threads: usize| {
        let mut p = params();
        p.material.joint_installed_only = on;
        let mut installed = BTreeSet::new();
        let mut world = sheared(&p, &Rayon::new(threads).expect("pool"), |w| {
            let k = w.state.contacts as usize;
            let pairs: Vec<(u32, u32)> = w.store.slices().contacts[..k]
                .iter()
                .filter(|c| matches!(c.model, Model::Joint(_)))
                .map(|c| (c.a, c.b))
                .collect();
            for (a, b) in pairs {
                if touching(w, a, b) {
                    installed.insert((a, b));
                }
            }
        });
        let k = world.state.contacts as usize;
        let records: Vec<(u32, u32, bool, bool)> = {
            let s = world.store.slices();
            s.contacts[..k]
                .iter()
                .map(|c| {
                    let across = s.particles[c.a as usize].side != s.particles[c.b as usize].side;
                    (c.a, c.b, across, matches!(c.model, Model::Joint(_)))
                })
                .collect()
        };
        let mut apart_joints = 0;
        let mut grain_across = 0;
        for &(a, b, across, joint) in &records {
            if joint {
                assert!(across);
                if on {
                    assert!(
                        installed.contains(&(a, b)),
                        "joint ({a}, {b}) not installed"
                    );
                }
                if !touching(&mut world, a, b) {
                    apart_joints += 1;
                }
            } else if across {
                grain_across += 1;
            }
        }
        (
            world.state_hash(),
            apart_joints,
            grain_across,
            installed.len(),
        )
    };
    let (off_hash, off_apart, off_grain, installed) = run(false, 1);
    let (on_hash, on_apart, on_grain, _) = run(true, 1);
    println!(
        "{installed} joints installed; off: {off_apart} joint records apart, {off_grain} \
         grain contacts across; on: {on_apart}, {on_grain}"
    );
    assert_eq!(off_hash, GOLDEN);
    assert!(installed > 0);
    assert!(off_apart > 0 && off_grain == 0);
    assert!(on_apart == 0 && on_grain > 0);
    assert_ne!(on_hash, GOLDEN);
    assert_eq!(run(true, 2).0, on_hash, "two threads");
}

/// `material.damping_absolute` reaches the particle pass: the run leaves the golden bits,
/// with the same bits on one and two threads.
#[test]
// Not a golden hash: run in release only (the dev-profile stage checks the golden ones).
#[cfg_attr(debug_assertions, ignore = "release only")]
fn damping_absolute_changes_the_run_and_keeps_its_bits_across_threads() {
    let run = |threads: usize| {
        let mut p = params();
        p.material.damping_absolute = true;
        run_with(&p, &Rayon::new(threads).expect("pool")).0
    };
    let one = run(1);
    assert_ne!(one, GOLDEN);
    assert_eq!(run(2), one, "two threads");
}

/// `effects.rolling_resistance` reaches the contact pass: with every tenth bond cut before
/// the shear (in 0.15 mm of shear no bond breaks and no new contact closes), the grain
/// contacts carry rolling moments, and the run has the same bits on one and two threads.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only")]
fn rolling_resistance_loads_the_grain_contacts_and_keeps_its_bits_across_threads() {
    use rockjoint_core::contact::Model;
    use rockjoint_core::store::Store;
    let run = |threads: usize| {
        let mut p = params();
        p.effects.rolling_resistance.enabled = true;
        let cut = |w: &mut TestWorld| {
            let n = w.state.contacts as usize;
            for c in w.store.slices().contacts[..n]
                .iter_mut()
                .filter(|c| c.is_bonded())
                .step_by(10)
            {
                c.model = Model::LINEAR;
            }
        };
        let mut world = sheared(&p, &Rayon::new(threads).expect("pool"), cut);
        let n = world.state.contacts as usize;
        let rolling = world.store.slices().contacts[..n]
            .iter()
            .filter(|c| matches!(c.model, Model::Linear(l) if l.rolling_moment != 0))
            .count();
        (world.state_hash(), rolling)
    };
    let (one, rolling) = run(1);
    println!("{rolling} grain contacts carry a rolling moment");
    assert!(rolling > 0);
    assert_eq!(run(2), (one, rolling), "two threads");
}

/// Golden hash of two pre-peak cycles with the paper's instant reversal
/// ([`Reversal::Instant`]): its velocity jumps are as reproducible as the smooth swing.
const INSTANT_REVERSAL: u64 = 0x6b47_1294_2908_d3c6;

/// Two cycles of `params()` at A = 0.5 of 2 MPa, then monotonic shear to 0.3 mm.
fn cycled<E: Executor>(p: &RunParams, exec: &E) -> (u64, u64) {
    let (mut world, timestep_s) = assembled(p, exec);
    let spec = CyclicSpec {
        amplitude: 0.5,
        direct_peak_pa: 2.0e6,
        cycles: 2,
        lower_bound: LowerBound::Zero,
    };
    let mut proto = CyclicShear::new(p, &spec, timestep_s).expect("protocol");
    let mut cycles = 0;
    loop {
        match proto.advance(&mut world, exec).expect("step") {
            CyclicEvent::Finished => break,
            CyclicEvent::Cycle(_) => cycles += 1,
            _ => {}
        }
    }
    (world.state_hash(), cycles)
}

/// `effects.joint_wear`: two cycles with the instant reversal wear the discs the joint
/// slides on, more in the second cycle than after the first (the damage is the discs',
/// it accumulates), and the worn volume is Archard's for the joint's frictional work:
/// `sum_i D_i pi R_i^2 t = k W / (mu_j H)`. Same bits on one and two threads.
#[test]
// Not a golden hash: run in release only (the dev-profile stage checks the golden ones).
#[cfg_attr(debug_assertions, ignore = "release only")]
fn joint_wear_accumulates_archards_volume_on_the_joints_discs() {
    use rockjoint_core::units::convert::{energy_j, length_m};
    let mut p = params();
    p.loading.max_disp_m = 0.3e-3;
    p.loading.reversal = Reversal::Instant;
    p.effects.joint_wear.enabled = true;
    let run = |threads: usize| {
        let exec = Rayon::new(threads).expect("pool");
        let (mut world, timestep_s) = assembled(&p, &exec);
        let spec = CyclicSpec {
            amplitude: 0.5,
            direct_peak_pa: 2.0e6,
            cycles: 2,
            lower_bound: LowerBound::Zero,
        };
        let mut proto = CyclicShear::new(&p, &spec, timestep_s).expect("protocol");
        let total = |w: &mut TestWorld| -> u128 {
            let n = w.state.particles as usize;
            w.store.slices().wear[..n].iter().map(|&d| d as u128).sum()
        };
        let mut after_cycle = Vec::new();
        loop {
            match proto.advance(&mut world, &exec).expect("step") {
                CyclicEvent::Finished => break,
                CyclicEvent::Cycle(_) => after_cycle.push(total(&mut world)),
                _ => {}
            }
        }
        (world.state_hash(), after_cycle, world)
    };
    let (hash, after_cycle, mut world) = run(1);
    assert_eq!(after_cycle.len(), 2);
    assert!(
        after_cycle[0] > 0 && after_cycle[1] > after_cycle[0],
        "damage after cycles 1, 2: {after_cycle:?}"
    );
    assert_ne!(hash, INSTANT_REVERSAL);
    assert_eq!(run(2).0, hash, "two threads");

    let n = world.state.particles as usize;
    let s = world.store.slices();
    let one = rockjoint_core::contact::joint_wear::DAMAGE_ONE as f64;
    let t = p.specimen.thickness_m;
    let mut worn = 0;
    let mut volume_m3 = 0.0;
    let mut largest: f64 = 0.0;
    for (q, &d) in s.particles[..n].iter().zip(s.wear.iter()) {
        if d > 0 {
            worn += 1;
            let r = length_m(q.radius);
            volume_m3 += d as f64 / one * core::f64::consts::PI * r * r * t;
            largest = largest.max(d as f64 / one);
        }
    }
    let w = &p.effects.joint_wear;
    let archard_m3 = w.coefficient * energy_j(world.state.joint_work)
        / (p.material.joint_friction * w.hardness_pa);
    println!(
        "{worn} of {n} discs worn, largest D = {largest:.3e}; worn {volume_m3:.4e} m3, Archard {archard_m3:.4e} m3"
    );
    assert!(
        worn > 0 && worn * 5 < n,
        "the wear is the joint's: {worn} of {n} discs"
    );
    assert!(
        (volume_m3 / archard_m3 - 1.0).abs() < 1e-3,
        "{volume_m3} vs {archard_m3} m3"
    );
}

#[test]
fn the_instant_reversal_has_the_same_bits_on_every_executor() {
    let mut p = params();
    p.loading.max_disp_m = 0.3e-3;
    let smooth = cycled(&p, &Serial);
    p.loading.reversal = Reversal::Instant;
    let serial = cycled(&p, &Serial);
    println!("instant reversal: state hash {:016x}", serial.0);
    assert_eq!(serial.1, 2, "both cycles ran");
    assert_eq!(
        serial,
        cycled(&p, &Rayon::new(2).expect("pool")),
        "two threads"
    );
    assert_eq!(serial, cycled(&p, &Chunked(97)), "chunks of 97");
    assert_ne!(serial.0, smooth.0, "the reversal changed nothing");
    assert_eq!(
        serial.0, INSTANT_REVERSAL,
        "golden hash changed: {:016x}",
        serial.0
    );
}
