//! Crack trends of the pre-peak cyclic tests against the paper (sections 5.1-5.2), at the
//! coarse resolution's calibrated set on 30 deg joints, the paper's case for both.
//!
//! Cracks are counted at the end of the cyclic stage (consolidation, the first loading to
//! A x peak and N cycles; no monotonic shear), as the paper's Figs. 14-17 show them.
//! Counts are summed over two packings: at coarse resolution a joint breaks a handful of
//! bonds in that stage and one packing's count moves by one or two.
//!
//! What the base DEM reproduces: more cracks at higher amplitude (Fig. 15) and more cracks
//! at higher normal stress (Fig. 17). What it does not: the cracks multiplying with the
//! number of cycles (Figs. 11-13): its bonds are elastic-brittle, so once the first loading
//! has broken the bonds it can, identical cycles break no more (shakedown). The
//! `bond_fatigue` micro-effect supplies that growth (tested below). Nor does it reproduce
//! the shift from tensile to shear cracks with normal stress (Fig. 16): shear breaks stay a
//! few per cent of all breaks at every stress. The crack record's loads say why: the bonds
//! that break in tension carry a median tenth of their shear strength (see docs/verification.md,
//! "What is verified").

use rockjoint_core::cracks::CrackTally;
use rockjoint_core::exec::Serial;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_run::exec::Rayon;
use rockjoint_run::shear_test::direct::run_direct;
use rockjoint_run::shear_test::{CyclicRun, Stop};
use rockjoint_run::specimen::build_specimen;
use rockjoint_tests::cache;

const TMP: &str = env!("CARGO_TARGET_TMPDIR");
/// Packings each count is summed over.
const SEEDS: [u64; 2] = [1, 2];

fn params(normal_stress_mpa: f64, seed: u64) -> RunParams {
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.angle_deg = 30.0;
    p.specimen.seed = seed;
    p.loading.normal_stress_pa = normal_stress_mpa * 1e6;
    // The cycles' bounds come from the highest stress of a direct test to 2 mm (a 30 deg
    // joint's first peak; some packings climb higher later, seed 1 at 2 MPa from 3.38 to
    // 3.56 MPa by 3 mm); the cyclic stage moves the frame a fraction of a millimetre.
    p.loading.max_disp_m = 2.0e-3;
    p
}

/// Crack tallies at the end of cycling, `[amplitude][cycle count]`, for one specimen: its
/// direct peak (a direct test of a copy), then one chain of cycles per amplitude (grown `counts[0]` -> `counts[1]` ...).
fn cracks_after_cycling(p: &RunParams, amplitudes: &[f64], counts: &[u32]) -> Vec<Vec<CrackTally>> {
    let exec = Rayon::new(1).expect("a one-thread pool can always be built");
    let specimen = build_specimen(p, &exec, Some(&cache(TMP))).expect("specimen");
    let peak_mpa = {
        let mut direct = specimen.clone();
        let r = run_direct(&mut direct, p, &exec, |_| {}).expect("direct shear");
        assert!(r.error.is_none(), "{:?}", r.error);
        r.peak_mpa
    };
    amplitudes
        .iter()
        .map(|&amplitude| {
            let spec = CyclicSpec {
                amplitude,
                direct_peak_pa: peak_mpa * 1e6,
                cycles: counts[0],
                lower_bound: LowerBound::Zero,
            };
            let mut chain = specimen.clone();
            let mut run = CyclicRun::new(p, &spec, chain.assembly.timestep_s).expect("protocol");
            counts
                .iter()
                .enumerate()
                .map(|(k, &n)| {
                    if k > 0 {
                        run.protocol.extend_cycles(n, &chain.world).expect("extend");
                    }
                    let stop = run.drive(&mut chain.world, &Serial, true, |_, _| {});
                    assert_eq!(stop, Stop::CyclingDone, "A = {amplitude}, N = {n}");
                    chain.world.state.cracks
                })
                .collect()
        })
        .collect()
}

/// [`cracks_after_cycling`] summed over packings, one thread each.
fn summed(
    seeds: &[u64],
    p: impl Fn(u64) -> RunParams + Sync,
    amplitudes: &[f64],
    counts: &[u32],
) -> Vec<Vec<u64>> {
    let per_seed: Vec<Vec<Vec<CrackTally>>> = std::thread::scope(|s| {
        let handles: Vec<_> = seeds
            .iter()
            .map(|&seed| {
                let p = &p;
                s.spawn(move || cracks_after_cycling(&p(seed), amplitudes, counts))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a packing's run panicked"))
            .collect()
    });
    (0..amplitudes.len())
        .map(|a| {
            (0..counts.len())
                .map(|n| {
                    per_seed
                        .iter()
                        .map(|t| t[a][n].tensile + t[a][n].shear)
                        .sum()
                })
                .collect()
        })
        .collect()
}

#[test]
fn more_cracks_at_higher_amplitude_and_none_from_repeated_base_cycles() {
    // Fig. 15 (30 deg / 2 MPa, A = 30, 50, 80 %): the crack count grows with the amplitude.
    let amplitudes = [0.3, 0.5, 0.8];
    let counts = [5, 10];
    let c = summed(&SEEDS, |seed| params(2.0, seed), &amplitudes, &counts);
    eprintln!("base DEM, cracks after N = {counts:?} at A = {amplitudes:?}: {c:?}");
    let first: Vec<u64> = c.iter().map(|row| row[0]).collect();
    // Non-strict between neighbours: at coarse resolution the first loading to 30 or 50 %
    // may break no bond at all.
    assert!(
        first[0] <= first[1] && first[1] <= first[2],
        "cracks {first:?} at A = {amplitudes:?}"
    );
    assert!(
        first[2] >= 3 * first[0].max(1),
        "80 % should break several times the bonds of 30 %: {first:?}"
    );
    // The base bonds are elastic-brittle: what the first loading leaves intact, identical
    // cycles leave intact (shakedown). The paper's cracks multiplying with N (Figs. 11-13)
    // need bond_fatigue (next test).
    for (a, row) in amplitudes.iter().zip(&c) {
        assert_eq!(
            row[0], row[1],
            "A = {a}: base bonds broke in repeated cycles"
        );
    }
}

#[test]
fn more_cracks_at_higher_normal_stress() {
    // Fig. 17 (30 deg, A = 50 %, 1-4 MPa): the crack count grows with the normal stress.
    let c: Vec<u64> = [1.0, 4.0]
        .iter()
        .map(|&sigma| summed(&SEEDS, |seed| params(sigma, seed), &[0.5], &[5])[0][0])
        .collect();
    eprintln!("cracks after 5 cycles at A = 0.5, 1 and 4 MPa: {c:?}");
    assert!(c[1] >= 2 * c[0].max(1), "cracks {c:?} at 1 and 4 MPa");
}

#[test]
fn bond_fatigue_makes_cracks_multiply_with_cycles() {
    // Figs. 11-13: cracks keep forming from cycle to cycle. At 80 %, where the first loading
    // leaves bonds loaded near their strength; one packing (the growth is not subtle).
    let counts = [2, 6];
    let fatigued = summed(
        &SEEDS[..1],
        |seed| {
            let mut p = params(2.0, seed);
            // The material the fatigue parameters were chosen on: with the calibrated
            // defaults (teeth smoothed over ~4 contact radii) the same fatigue breaks no
            // more bonds from 5 to 15 cycles (3 and 3 at 80 %).
            p.material = rockjoint_core::reference::material();
            p.effects.bond_fatigue.enabled = true;
            p.effects.bond_fatigue.threshold = FATIGUE_THRESHOLD;
            p.effects.bond_fatigue.rate = FATIGUE_RATE;
            p
        },
        &[0.8],
        &counts,
    )[0]
    .clone();
    eprintln!("with bond_fatigue, cracks after N = {counts:?}: {fatigued:?}");
    assert!(
        fatigued[1] >= fatigued[0] + 3,
        "fatigue should keep breaking bonds: {fatigued:?}"
    );
}

/// bond_fatigue parameters of the growth test (not fitted to anything; a rate at which a
/// bond at full over-stress loses half its strength a cycle, so the growth shows within
/// a few cycles: each cycle at 80 % costs ~35,000 steps).
const FATIGUE_THRESHOLD: f64 = 0.3;
const FATIGUE_RATE: f64 = 1.0;
