//! The graded specimen (`rockjoint_core::specimen::grading`): fine discs where the band
//! is, coarse beyond, bonded across the transition, the porosity of a uniform packing, and
//! the same bits on one and two threads (a golden hash of its own).

use rockjoint_core::exec::Serial;
use rockjoint_core::geometry::JointProfile;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::specimen::grading::Grading;
use rockjoint_core::store::Store;
use rockjoint_core::units::convert::length_m;
use rockjoint_run::exec::Rayon;
use rockjoint_run::specimen::{build_specimen, Specimen};

/// The assembled graded specimen of [`params`] (packing, bonds, smooth joint). A changed
/// hash must be a conscious change of the genesis or the assembly, explained where it is
/// changed.
const GOLDEN_GRADED: &str = "c54986266df4930f";

/// Coarse discs with a medium band, at the steepest of Table 2's joints.
fn params() -> RunParams {
    // The coarse calibrated set with a band: the golden hash names it.
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.band_radius_factor = Resolution::Medium.radius_factor();
    p.specimen.angle_deg = 45.0;
    p
}

const TMP: &str = env!("CARGO_TARGET_TMPDIR");

/// The specimen of `p`, its packing generated afresh.
fn specimen(p: &RunParams, threads: usize) -> Specimen {
    build_specimen(p, &Rayon::new(threads).expect("pool"), None).expect("specimen")
}

/// The specimen of `p`, its packing from the tests' cache when there.
fn cached(p: &RunParams) -> Specimen {
    let cache = rockjoint_tests::cache(TMP);
    build_specimen(p, &Rayon::new(2).expect("pool"), Some(&cache)).expect("specimen")
}

#[test]
fn a_graded_specimen_is_fine_in_its_band_coarse_beyond_and_bonded_across() {
    let p = params();
    let mut spec = cached(&p);
    let grading = Grading::new(&p).unwrap();
    let strips = grading.strips();
    let band = strips[strips.len() / 2];
    let (m, f_band, f_coarse) = (
        &p.material,
        p.specimen.band_radius_factor,
        p.specimen.radius_factor,
    );
    // The discs that stayed well inside a zone (a coarse diameter from its border; they
    // move a little while the packing relaxes) have that zone's sizes: none larger than
    // the band's largest in the band (the stress installation shrinks them a little, to
    // no less than half the smallest), all larger than it beyond the transition.
    let margin = 2.0 * m.radius_max_m * f_coarse;
    let top_coarse = strips[strips.len() - 1];
    let n = spec.world.state.particles as usize;
    let s = spec.world.store.slices();
    let (mut fine, mut coarse) = (0, 0);
    for q in &s.particles[..n] {
        let (y, r) = (length_m(q.pos[1]), length_m(q.radius));
        if y > band.y0_m + margin && y < band.y1_m - margin {
            assert!(
                r <= m.radius_max_m * f_band * 1.0001 && r >= 0.5 * m.radius_min_m * f_band,
                "a disc of radius {r} m in the band at y = {y}"
            );
            fine += 1;
        } else if y > top_coarse.y0_m + margin && y < p.specimen.height_m - margin {
            assert!(
                r > m.radius_max_m * f_band,
                "a disc of radius {r} m in the coarse zone at y = {y}"
            );
            coarse += 1;
        }
    }
    assert!(fine > 300 && coarse > 50, "{fine} fine, {coarse} coarse");
    // The band holds the teeth with the margin.
    let profile = JointProfile::new(&p.specimen).unwrap();
    let top_of_teeth = length_m(profile.mean_y)
        + 0.5 * length_m(profile.primary_height)
        + length_m(profile.secondary_height);
    assert!(band.y1_m >= top_of_teeth + p.specimen.band_margin_m - 1e-9);
    // Bonds join discs of different sizes (the transition): some bond a coarse disc to a
    // disc under half its size.
    let nc = spec.world.state.contacts as usize;
    let s = spec.world.store.slices();
    let mixed = s.contacts[..nc]
        .iter()
        .filter(|c| c.is_bonded())
        .filter(|c| {
            let (ra, rb) = (
                s.particles[c.a as usize].radius,
                s.particles[c.b as usize].radius,
            );
            2 * ra.min(rb) < ra.max(rb)
        })
        .count();
    assert!(mixed > 0, "no bond across the transition");
    // The porosity is the uniform packing's (the strips each hold their share; the
    // stress installation opens it a little, as in a uniform packing).
    let mut uniform = p;
    uniform.specimen.band_radius_factor = 0.0;
    let uniform = cached(&uniform);
    assert!(
        (spec.packing.porosity - uniform.packing.porosity).abs() < 0.01,
        "graded {} vs uniform {}",
        spec.packing.porosity,
        uniform.packing.porosity
    );
    assert_eq!(spec.packing.particles as usize, grading.particle_count());
    assert!(spec.world.intact_bonds() > 2 * spec.packing.particles / 2);
}

#[test]
fn a_graded_specimen_has_the_same_bits_on_any_thread_count_and_its_golden_hash() {
    let p = params();
    let one = specimen(&p, 1).world.state_hash();
    let two = specimen(&p, 2).world.state_hash();
    assert_eq!(one, two);
    // The packing itself by the serial executor, without the worker pool.
    let mut serial = p;
    serial.specimen.seed = 1;
    let valid = serial.checked().unwrap();
    let n = rockjoint_core::specimen::packing::particle_count(&serial);
    let store = rockjoint_run::store::VecStore::new(
        n + 1,
        rockjoint_core::specimen::assembly::grid_cells(&serial),
    );
    let mut world = rockjoint_core::world::World::new(
        store,
        rockjoint_core::specimen::packing::packing_constants(&serial).unwrap(),
    );
    rockjoint_core::specimen::packing::generate(&mut world, &valid, &Serial).unwrap();
    rockjoint_core::specimen::assembly::assemble(&mut world, &valid).unwrap();
    assert_eq!(world.state_hash(), one);
    assert_eq!(format!("{one:016x}"), GOLDEN_GRADED);
}

#[test]
fn graded_density_scaling_gives_the_coarse_timestep_and_weighs_no_disc_below_a_coarse_one() {
    let mut p = params();
    p.specimen.angle_deg = 15.0;
    let plain = cached(&p);
    p.loading.graded_density_scaling = true;
    let mut scaled = cached(&p);
    let mut uniform = p;
    uniform.specimen.band_radius_factor = 0.0;
    let uniform = cached(&uniform);
    let (dt_plain, dt_scaled, dt_uniform) = (
        plain.assembly.timestep_s,
        scaled.assembly.timestep_s,
        uniform.assembly.timestep_s,
    );
    // Without scaling the band's smallest disc sets the step (the radius factors' ratio,
    // 2, less the shrink of the stress installation); with it, the coarse discs do.
    assert!(dt_scaled > 1.8 * dt_plain, "{dt_scaled} vs {dt_plain}");
    assert!(
        (dt_scaled / dt_uniform - 1.0).abs() < 0.05,
        "{dt_scaled} vs uniform coarse {dt_uniform}"
    );
    // No disc is lighter than a disc of the coarse smallest radius: the largest dt^2/m is
    // that disc's.
    let r_ref = p.material.radius_min_m * p.specimen.radius_factor;
    let (im, _) = rockjoint_core::dynamics::timestep::coefficients(&p, r_ref, dt_scaled);
    let expected =
        rockjoint_core::units::convert::scaled(im, rockjoint_core::units::INV_MASS_SHIFT).unwrap();
    let n = scaled.world.state.particles as usize;
    let s = scaled.world.store.slices();
    let largest = s.particles[..n].iter().map(|q| q.inv_mass).max().unwrap();
    assert_eq!(largest, expected);
    // The packing is the same; only the masses (and so the bits after assembly) differ.
    assert_eq!(plain.packing, scaled.packing);
}
