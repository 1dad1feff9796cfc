//! Pre-peak cyclic shear (docs/design.md): the frame reverses at the bounds, the
//! cycles are counted and recorded, the monotonic stage follows, an unreachable bound is
//! an error, and the bits do not depend on the thread count.

use rockjoint_core::params::{MaterialParams, Resolution, Reversal, RunParams};
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_core::store::Store;
use rockjoint_run::checkpoint::Checkpoint;
use rockjoint_run::exec::Rayon;
use rockjoint_run::shear_test::cyclic::run_cyclic;
use rockjoint_run::shear_test::ShearTest;
use rockjoint_run::shear_test::{CyclicRun, Stop};
use rockjoint_run::specimen::build_specimen;
use rockjoint_tests::cache;

const TMP: &str = env!("CARGO_TARGET_TMPDIR");

/// 15 deg / 1 MPa at coarse resolution, with the paper's set (Tables 3 and 4; the smooth
/// joint's plane point-sampled, mu_j = 0.3): the protocol's mechanics are tested on a specimen whose direct peak
/// (3.4-4 MPa) the bounds below are set from.
fn params(max_disp_mm: f64) -> RunParams {
    let mut p = RunParams {
        material: MaterialParams::paper(),
        ..RunParams::at(Resolution::Coarse)
    };
    p.specimen.angle_deg = 15.0;
    p.loading.normal_stress_pa = 1.0e6;
    p.loading.max_disp_m = max_disp_mm * 1e-3;
    p
}

fn spec(peak_mpa: f64, cycles: u32, lower_bound: LowerBound) -> CyclicSpec {
    CyclicSpec {
        amplitude: 0.5,
        direct_peak_pa: peak_mpa * 1e6,
        cycles,
        lower_bound,
    }
}

fn run(p: &RunParams, s: &CyclicSpec, threads: usize) -> rockjoint_run::shear_test::CyclicResult {
    let exec = Rayon::new(threads).expect("pool");
    let mut specimen = build_specimen(p, &exec, Some(&cache(TMP))).expect("specimen");
    run_cyclic(&mut specimen, p, s, &exec, |_, _| {}).expect("cyclic run")
}

#[test]
fn cycles_reverse_at_their_bounds_then_shear_monotonically() {
    // Coarse direct peak at 15 deg / 1 MPa is ~3.4-4 MPa; the bounds are 1.7 and 0 MPa.
    let p = params(0.6);
    let s = spec(3.4, 4, LowerBound::Zero);
    let r = run(&p, &s, 2);
    assert!(r.run.error.is_none(), "{:?}", r.run.error);
    assert_eq!(r.cycles.len(), 4);
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    let upper_mpa = 0.5 * 3.4;
    for c in &r.cycles {
        let max = stress_pa(c.force_max, w, t) * 1e-6;
        let min = stress_pa(c.force_min, w, t) * 1e-6;
        // Reversal at the bound, with the small overshoot of a frame that cannot stop at
        // once (slowed approach, see protocol::cyclic).
        assert!(
            max >= upper_mpa && max < 1.03 * upper_mpa,
            "cycle {}: upper extreme {max} MPa for a bound of {upper_mpa}",
            c.cycle
        );
        assert!(
            min <= 0.0 && min > -0.1 * upper_mpa,
            "cycle {}: lower extreme {min}",
            c.cycle
        );
        // Pre-peak: the frame moves a fraction of a millimetre and comes back.
        let (lo, hi) = (mm(c.disp_min), mm(c.disp_max));
        assert!(hi > 0.02 && hi < 0.3, "cycle {}: max disp {hi} mm", c.cycle);
        assert!(
            lo < hi - 0.02,
            "cycle {}: no unloading ({lo}..{hi})",
            c.cycle
        );
    }
    assert!(r.cycles.windows(2).all(|w| w[0].step < w[1].step));
    // The monotonic stage starts after the last cycle and reaches max_disp.
    let first_mono = r.stages.iter().position(|&m| m).expect("monotonic rows");
    assert!(r.stages[first_mono..].iter().all(|&m| m));
    assert!(r.run.curve[first_mono].step > r.cycles[3].step);
    let last = r.run.curve.last().expect("rows");
    assert!(
        mm(last.shear_disp) > 0.55,
        "ends at {} mm",
        mm(last.shear_disp)
    );
    assert!(
        r.run.peak_mpa > upper_mpa,
        "post-cycling peak {}",
        r.run.peak_mpa
    );
    // Reversed cycles go below zero to -A x peak.
    let rev = run(&params(0.3), &spec(3.4, 2, LowerBound::Reverse), 2);
    assert!(rev.run.error.is_none(), "{:?}", rev.run.error);
    for c in &rev.cycles {
        let min = stress_pa(c.force_min, w, t) * 1e-6;
        assert!(min <= -upper_mpa, "reversed cycle {}: min {min}", c.cycle);
    }
}

#[test]
fn same_bits_on_one_and_two_threads() {
    let p = params(0.2);
    let s = spec(3.4, 2, LowerBound::Zero);
    let one = run(&p, &s, 1);
    let two = run(&p, &s, 2);
    assert_eq!(one.run.state_hash, two.run.state_hash);
    assert_eq!(one.hash_after_cycling, two.hash_after_cycling);
    assert_eq!(one.cycles, two.cycles);
}

#[test]
fn the_instant_reversal_turns_at_full_speed_and_keeps_the_bounds() {
    let mut p = params(0.2);
    let s = spec(3.4, 2, LowerBound::Zero);
    let smooth = run(&p, &s, 2);
    p.loading.reversal = Reversal::Instant;
    let instant = run(&p, &s, 2);
    assert!(instant.run.error.is_none(), "{:?}", instant.run.error);
    assert_eq!(instant.cycles.len(), 2);
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    for c in &instant.cycles {
        // Full speed up to the bound: it turns at or past it (the trigger is the same
        // smoothed force), the more so without the approach band.
        let max = stress_pa(c.force_max, w, t) * 1e-6;
        assert!(max >= 1.7, "cycle {}: upper extreme {max} MPa", c.cycle);
    }
    // No approach band and no swing: a cycle takes fewer steps (measured 2x fewer at
    // 30 deg / 2 MPa); the same cycles otherwise.
    let steps = |r: &rockjoint_run::shear_test::CyclicResult| r.cycles[1].step - r.cycles[0].step;
    assert!(
        (steps(&instant) as f64) < 0.85 * steps(&smooth) as f64,
        "steps per cycle: instant {}, smooth {}",
        steps(&instant),
        steps(&smooth)
    );
    assert_ne!(instant.run.state_hash, smooth.run.state_hash);
}

#[test]
fn an_upper_bound_above_the_strength_is_an_error_not_a_hang() {
    // A x peak = 10 MPa on a joint that fails near 3.5 MPa: the frame reaches max_disp.
    let r = run(&params(1.0), &spec(20.0, 3, LowerBound::Zero), 2);
    let err = r.run.error.expect("must stop with an error");
    // Typed, so a C caller gets RJ_STATUS_TARGET_NOT_REACHED rather than a string.
    assert!(
        matches!(
            err.error,
            rockjoint_core::error::Error::TargetNotReached { .. }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("upper bound"), "{err}");
    assert!(r.cycles.is_empty());
}

#[test]
fn bad_specs_are_refused() {
    let mut s = spec(3.4, 1, LowerBound::Zero);
    for a in [0.0, 1.0, -0.2, f64::NAN] {
        s.amplitude = a;
        assert!(s.validate().is_err(), "amplitude {a}");
    }
    s.amplitude = 0.5;
    for peak in [0.0, -1e6, f64::INFINITY] {
        s.direct_peak_pa = peak;
        assert!(s.validate().is_err(), "peak {peak}");
    }
}

/// A cyclic test to checkpoint.
fn saved(s: &CyclicSpec, run: &CyclicRun) -> ShearTest {
    ShearTest::Cyclic {
        spec: *s,
        peak_source: "--peak-mpa".into(),
        run: run.clone(),
    }
}

/// The cyclic run a checkpoint holds.
fn cyclic_run(ck: Checkpoint) -> CyclicRun {
    match ck.test {
        ShearTest::Cyclic { run, .. } => run,
        ShearTest::Direct(_) => panic!("a cyclic checkpoint was saved"),
    }
}

/// Runs `cycles` cycles on `threads` threads and stops where the checkpoint is taken.
fn to_cycling_done(
    p: &RunParams,
    s: &CyclicSpec,
    threads: usize,
) -> (
    rockjoint_run::specimen::Specimen,
    rockjoint_run::shear_test::CyclicRun,
) {
    let exec = Rayon::new(threads).expect("pool");
    let mut specimen = build_specimen(p, &exec, Some(&cache(TMP))).expect("specimen");
    let mut run = CyclicRun::new(p, s, specimen.assembly.timestep_s).expect("protocol");
    let stop = run.drive(&mut specimen.world, &exec, true, |_, _| {});
    assert_eq!(stop, Stop::CyclingDone);
    (specimen, run)
}

fn finish(
    specimen: &mut rockjoint_run::specimen::Specimen,
    mut run: rockjoint_run::shear_test::CyclicRun,
    p: &RunParams,
) -> u64 {
    let exec = Rayon::new(2).expect("pool");
    let stop = run.drive(&mut specimen.world, &exec, false, |_, _| {});
    assert_eq!(stop, Stop::Finished);
    run.finish(&mut specimen.world, p, stop).run.state_hash
}

#[test]
fn a_checkpoint_resumes_bit_for_bit_and_grows_into_more_cycles() {
    let p = params(0.2);
    let s2 = spec(3.4, 2, LowerBound::Zero);
    let s3 = spec(3.4, 3, LowerBound::Zero);
    let uninterrupted_2 = run(&p, &s2, 2).run.state_hash;
    let uninterrupted_3 = run(&p, &s3, 2).run.state_hash;

    let (mut specimen, cycled) = to_cycling_done(&p, &s2, 2);
    let bytes = Checkpoint::capture(&mut specimen, &p, "coarse", saved(&s2, &cycled))
        .encode()
        .expect("encode");
    // Resumed as saved: the monotonic stage gives the uninterrupted bits.
    let ck = Checkpoint::decode(&bytes).expect("decode");
    let mut restored = ck.restore().expect("restore");
    assert_eq!(finish(&mut restored, cyclic_run(ck), &p), uninterrupted_2);
    // Grown by one cycle: the bits of a run asked for three cycles from the start.
    let ck = Checkpoint::decode(&bytes).expect("decode");
    let mut restored = ck.restore().expect("restore");
    let mut grown = cyclic_run(ck);
    grown
        .protocol
        .extend_cycles(3, &restored.world)
        .expect("extend");
    let exec = Rayon::new(2).expect("pool");
    assert_eq!(
        grown.drive(&mut restored.world, &exec, true, |_, _| {}),
        Stop::CyclingDone
    );
    assert_eq!(finish(&mut restored, grown, &p), uninterrupted_3);
    assert_ne!(uninterrupted_2, uninterrupted_3);
    // Fewer cycles than done, or after the monotonic stage began: refused.
    let ck = Checkpoint::decode(&bytes).expect("decode");
    let restored = ck.restore().expect("restore");
    let mut r = cyclic_run(ck);
    assert!(r.protocol.extend_cycles(2, &restored.world).is_err());
}

#[test]
fn corrupt_checkpoints_are_refused_with_the_reason() {
    let p = params(0.2);
    let s = spec(3.4, 1, LowerBound::Zero);
    let (mut specimen, cycled) = to_cycling_done(&p, &s, 2);
    let bytes = Checkpoint::capture(&mut specimen, &p, "coarse", saved(&s, &cycled))
        .encode()
        .expect("encode");
    let refused = |b: &[u8], why: &str| {
        let err = format!(
            "{:#}",
            Checkpoint::decode(b).err().expect("must be refused")
        );
        assert!(err.contains(why), "expected `{why}`, got `{err}`");
    };
    refused(&bytes[..bytes.len() / 2], "truncated");
    refused(&bytes[..10], "not a rockjoint checkpoint");
    refused(
        b"RJPACK01 something else entirely",
        "not a rockjoint checkpoint",
    );
    let mut v = bytes.clone();
    v[8] = 99;
    refused(&v, "version 99");
    // A flipped bit anywhere in the payload or checksum.
    for k in 0..200 {
        let at = 20 + (k * 7919) % (bytes.len() - 20);
        let mut v = bytes.clone();
        v[at] ^= 1 << (k % 8);
        refused(&v, "corrupt");
    }
    assert!(Checkpoint::decode(&bytes).is_ok());
}

#[test]
fn bond_fatigue_makes_sub_critical_cycles_crack_the_joint() {
    // The base DEM: cycles at half the peak are elastic after the first and break nothing.
    let mut p = params(0.2);
    let s = spec(3.4, 5, LowerBound::Zero);
    let base = run(&p, &s, 2);
    assert!(base.run.error.is_none(), "{:?}", base.run.error);
    let base_cracks: Vec<u64> = base
        .cycles
        .iter()
        .map(|c| c.cracks_tensile + c.cracks_shear)
        .collect();
    assert_eq!(base_cracks, vec![0; 5]);
    // With fatigue (a fast law, so that five cycles show it) bonds fail cycle after cycle.
    p.effects.bond_fatigue.enabled = true;
    p.effects.bond_fatigue.threshold = 0.1;
    p.effects.bond_fatigue.rate = 4.0;
    let tired = run(&p, &s, 2);
    assert!(tired.run.error.is_none(), "{:?}", tired.run.error);
    let cracks: Vec<u64> = tired
        .cycles
        .iter()
        .map(|c| c.cracks_tensile + c.cracks_shear)
        .collect();
    assert!(cracks.windows(2).all(|w| w[1] >= w[0]), "{cracks:?}");
    assert!(cracks[4] >= 5 && cracks[4] > cracks[0], "{cracks:?}");
    assert!(
        tired.run.peak_mpa < base.run.peak_mpa,
        "weakened: {} vs {}",
        tired.run.peak_mpa,
        base.run.peak_mpa
    );
}

/// A coarse specimen's checkpoint after one cycle (built once for the property test).
fn checkpoint_bytes() -> &'static [u8] {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES.get_or_init(|| {
        let p = params(0.2);
        let s = spec(3.4, 1, LowerBound::Zero);
        let (mut specimen, cycled) = to_cycling_done(&p, &s, 2);
        Checkpoint::capture(&mut specimen, &p, "coarse", saved(&s, &cycled))
            .encode()
            .expect("encode")
    })
}

/// How a checkpoint file is damaged.
#[derive(Debug, Clone)]
enum Damage {
    /// One bit flipped at a fraction of the file.
    Flip { at: f64, bit: u8 },
    /// Cut to a fraction of its length.
    Truncate { at: f64 },
    /// Bytes appended.
    Pad { bytes: Vec<u8> },
    /// A run of bytes overwritten.
    Overwrite { at: f64, bytes: Vec<u8> },
}

fn damage() -> impl proptest::strategy::Strategy<Value = Damage> {
    use proptest::prelude::*;
    prop_oneof![
        (0.0..1.0f64, 0..8u8).prop_map(|(at, bit)| Damage::Flip { at, bit }),
        (0.0..1.0f64).prop_map(|at| Damage::Truncate { at }),
        proptest::collection::vec(any::<u8>(), 1..64).prop_map(|bytes| Damage::Pad { bytes }),
        (0.0..1.0f64, proptest::collection::vec(any::<u8>(), 1..64))
            .prop_map(|(at, bytes)| Damage::Overwrite { at, bytes }),
    ]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]

    /// Any damage to a checkpoint file is refused with an error (never a panic, never a
    /// silently different state): the header, the length and the checksum cover every byte.
    #[test]
    fn damaged_checkpoints_are_always_refused(d in damage()) {
        let good = checkpoint_bytes();
        let mut bad = good.to_vec();
        let pos = |at: f64| ((at * good.len() as f64) as usize).min(good.len() - 1);
        match &d {
            Damage::Flip { at, bit } => bad[pos(*at)] ^= 1 << bit,
            Damage::Truncate { at } => bad.truncate(pos(*at)),
            Damage::Pad { bytes } => bad.extend_from_slice(bytes),
            Damage::Overwrite { at, bytes } => {
                let start = pos(*at);
                for (k, b) in bytes.iter().enumerate() {
                    if let Some(slot) = bad.get_mut(start + k) {
                        *slot = *b;
                    }
                }
            }
        }
        proptest::prop_assume!(bad != good);
        let result = std::panic::catch_unwind(|| Checkpoint::decode(&bad).map(|_| ()));
        let refused = result.expect("decode panicked on a damaged file");
        proptest::prop_assert!(refused.is_err(), "damage {d:?} accepted");
    }
}

/// The cycle jump's specimen: calibrated, 30 deg / 2 MPa, the paper's reversal, two primary
/// wavelengths (80 x 60 mm: the jump's logic needs no bigger specimen), sheared 0.5 mm
/// after cycling.
fn jump_specimen() -> RunParams {
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.width_m = 0.08;
    p.specimen.height_m = 0.06;
    p.specimen.angle_deg = 30.0;
    p.loading.normal_stress_pa = 2.0e6;
    p.loading.max_disp_m = 0.5e-3;
    p.loading.reversal = Reversal::Instant;
    p
}

/// The cycle jump (`loading.cycle_jump = "auto"`) against every cycle simulated, on a
/// calibrated 30 deg / 2 MPa specimen with the paper's reversal and wear at the abrasive
/// end (k = 0.1, so that the discs' damage is large enough to compare): the same wear, the
/// same cracks and the same post-cycling peak, from a fraction of the cycles; the same
/// bits on one and two threads and across a checkpoint taken after the jump.
#[test]
fn the_cycle_jump_gives_the_wear_and_strength_of_every_cycle_simulated() {
    use rockjoint_core::params::CycleJump;
    let mut p = jump_specimen();
    p.effects.joint_wear.enabled = true;
    p.effects.joint_wear.coefficient = 0.1;
    let s = spec(2.0, 16, LowerBound::Zero);
    let full = run(&p, &s, 2);
    let mut pj = p;
    pj.loading.cycle_jump = CycleJump::Auto;
    let jumped = run(&pj, &s, 2);

    assert!(full.jumps.is_empty() && full.cycles.len() == 16);
    assert!(!jumped.jumps.is_empty(), "no jump");
    assert_eq!(jumped.cycles_completed(), 16);
    assert!(
        jumped.cycles.len() <= 8,
        "{} cycles simulated of 16",
        jumped.cycles.len()
    );
    let (wf, wj) = (full.run.wear.expect("wear"), jumped.run.wear.expect("wear"));
    println!(
        "jumps {:?}; largest damage {:.5} / {:.5}, mean {:.6} / {:.6}; peak {:.4} / {:.4} MPa",
        jumped.jumps,
        wf.largest_damage,
        wj.largest_damage,
        wf.mean_damage_of_worn,
        wj.mean_damage_of_worn,
        full.run.peak_mpa,
        jumped.run.peak_mpa
    );
    assert_eq!(wf.worn_discs, wj.worn_discs);
    let near = |a: f64, b: f64, tol: f64| (a / b - 1.0).abs() < tol;
    assert!(near(wj.largest_damage, wf.largest_damage, 0.01));
    assert!(near(wj.mean_damage_of_worn, wf.mean_damage_of_worn, 0.01));
    let cracks = |r: &rockjoint_run::shear_test::CyclicResult| {
        let c = r.cycles.last().expect("cycles");
        c.cracks_tensile + c.cracks_shear
    };
    assert_eq!(cracks(&full), cracks(&jumped));
    assert!(near(jumped.run.peak_mpa, full.run.peak_mpa, 0.03));

    // One thread; and a checkpoint in the cycle after the jump, resumed.
    assert_eq!(run(&pj, &s, 1).run.state_hash, jumped.run.state_hash);
    let exec = Rayon::new(2).expect("pool");
    let mut specimen = build_specimen(&pj, &exec, Some(&cache(TMP))).expect("specimen");
    let mut r = CyclicRun::new(&pj, &s, specimen.assembly.timestep_s).expect("protocol");
    let n = jumped.cycles.len();
    let pause = (jumped.cycles[n - 2].step + jumped.cycles[n - 1].step) / 2;
    assert_eq!(
        r.drive_until(&mut specimen.world, &exec, false, pause, |_, _| {}),
        Stop::Paused
    );
    let bytes = Checkpoint::capture(&mut specimen, &pj, "coarse", saved(&s, &r))
        .encode()
        .expect("encode");
    let ck = Checkpoint::decode(&bytes).expect("decode");
    let mut restored = ck.restore().expect("restore");
    assert_eq!(
        finish(&mut restored, cyclic_run(ck), &pj),
        jumped.run.state_hash
    );
}

/// Cycles to the end of the cyclic stage and returns the run there with the intact bonds'
/// total tensile strength (N, for the specimen's thickness).
fn bonds_after_cycling(
    p: &RunParams,
    s: &CyclicSpec,
    threads: usize,
) -> (rockjoint_run::shear_test::CyclicRun, f64, u64) {
    let (mut specimen, run) = to_cycling_done(p, s, threads);
    let w = &mut specimen.world;
    let n = w.state.contacts as usize;
    let strength: i64 = w.store.slices().contacts[..n]
        .iter()
        .filter_map(|c| match &c.model {
            rockjoint_core::contact::Model::Bonded(b) => Some(b.tensile_capacity),
            _ => None,
        })
        .sum();
    let hash = specimen.world.state_hash();
    (
        run,
        strength as f64 / (1u64 << rockjoint_core::units::FORCE_SHIFT) as f64,
        hash,
    )
}

/// The cycle jump with bond fatigue (a fast law: 40 cycles at A = 0.5 of 2 MPa take a
/// tenth of a per cent of the bonds' strength and break none) against every cycle
/// simulated: the bonds' loss of strength within 10 % (the jump extrapolates each bond's
/// rate of the two cycles before it; the rate grows as the strength falls, so it falls
/// short, 6 % here), from under a third of the cycles; the same bits on one and two threads
/// and across a checkpoint taken after a jump.
#[test]
fn the_cycle_jump_gives_the_fatigue_of_every_cycle_simulated() {
    use rockjoint_core::params::CycleJump;
    let mut p = jump_specimen();
    p.effects.bond_fatigue.enabled = true;
    p.effects.bond_fatigue.threshold = 0.3;
    p.effects.bond_fatigue.rate = 0.5;
    let s = spec(2.0, 40, LowerBound::Zero);
    let mut first = s;
    first.cycles = 1;
    let (_, after_first, _) = bonds_after_cycling(&p, &first, 2);
    let (full, strength_full, _) = bonds_after_cycling(&p, &s, 2);
    let mut pj = p;
    pj.loading.cycle_jump = CycleJump::Auto;
    let (jumped, strength_jumped, hash) = bonds_after_cycling(&pj, &s, 2);
    let cracks = |r: &CyclicRun| {
        let c = r.cycles.last().expect("cycles");
        c.cracks_tensile + c.cracks_shear
    };
    let jumps = jumped
        .jumper
        .as_ref()
        .map(|j| j.jumps.clone())
        .unwrap_or_default();
    let (lost_full, lost_jumped) = (after_first - strength_full, after_first - strength_jumped);
    println!(
        "strength lost after the first cycle: {lost_full:.0} N every cycle, {lost_jumped:.0} N \
         with {} of 40 cycles simulated (jumps {jumps:?}); cracks {} / {}",
        jumped.cycles.len(),
        cracks(&full),
        cracks(&jumped),
    );
    assert!(full.jumper.is_none() && full.cycles.len() == 40);
    assert!(jumps.len() >= 2, "jumps {jumps:?}");
    assert_eq!(jumped.protocol.completed_cycles(), 40);
    assert!(
        jumped.cycles.len() <= 13,
        "{} simulated",
        jumped.cycles.len()
    );
    // Fatigue acts (every cycle loses strength) and the jump extrapolates it.
    assert!(lost_full > 0.0 && lost_jumped > 0.0);
    assert!(
        (lost_jumped / lost_full - 1.0).abs() < 0.10,
        "{lost_jumped} vs {lost_full}"
    );
    assert_eq!(cracks(&full), cracks(&jumped));

    // One thread; and a checkpoint between the two cycles after the first jump, resumed.
    assert_eq!(bonds_after_cycling(&pj, &s, 1).2, hash);
    let exec = Rayon::new(2).expect("pool");
    let mut specimen = build_specimen(&pj, &exec, Some(&cache(TMP))).expect("specimen");
    let mut r = CyclicRun::new(&pj, &s, specimen.assembly.timestep_s).expect("protocol");
    let after_jump = jumped
        .cycles
        .iter()
        .position(|c| c.cycle > jumps[0].after_cycle + 1)
        .expect("a cycle after the jump");
    let pause = jumped.cycles[after_jump].step - 10;
    assert_eq!(
        r.drive_until(&mut specimen.world, &exec, true, pause, |_, _| {}),
        Stop::Paused
    );
    let bytes = Checkpoint::capture(&mut specimen, &pj, "coarse", saved(&s, &r))
        .encode()
        .expect("encode");
    let ck = Checkpoint::decode(&bytes).expect("decode");
    let mut restored = ck.restore().expect("restore");
    let mut resumed = cyclic_run(ck);
    assert_eq!(
        resumed.drive(&mut restored.world, &exec, true, |_, _| {}),
        Stop::CyclingDone
    );
    assert_eq!(resumed.cycles.len(), jumped.cycles.len());
    assert_eq!(restored.world.state_hash(), hash);
}
