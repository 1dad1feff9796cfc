//! A bonded specimen in uniaxial compression: its elastic modulus does not
//! depend on the resolution (within 5 %), and it fails past a peak by bond breakage. In
//! direct tension it fails at a fraction of its UCS, by tensile cracks across the load.

use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::observe::stress_pa;
use rockjoint_core::protocol::uniaxial::{Event, Sense, Uniaxial};
use rockjoint_core::units::convert::length_m;
use rockjoint_run::exec::Rayon;
use rockjoint_tests::{cache, slope};

const TMP: &str = env!("CARGO_TARGET_TMPDIR");

/// `(strain, stress MPa, cracks tensile, cracks shear)` rows up to `max_strain`.
fn compress(radius_factor: f64, max_strain: f64, seed: u64) -> Vec<(f64, f64, u64, u64)> {
    load(Sense::Compression, radius_factor, max_strain, seed)
}

/// [`compress`] in either sense (strain and stress positive in the loading's sense).
fn load(sense: Sense, radius_factor: f64, max_strain: f64, seed: u64) -> Vec<(f64, f64, u64, u64)> {
    // The coarse set's material on discs of this size.
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.jointed = false;
    p.specimen.radius_factor = radius_factor;
    p.specimen.seed = seed;
    let exec = Rayon::new(1).expect("pool");
    let mut spec =
        rockjoint_run::specimen::build_specimen(&p, &exec, Some(&cache(TMP))).expect("specimen");
    let h = p.specimen.height_m;
    let mut proto = Uniaxial::new(
        sense,
        0.05,
        2e-5 * h,
        max_strain * h,
        2000,
        spec.assembly.timestep_s,
    )
    .expect("protocol");
    let mut rows = Vec::new();
    while let Event::Point(pt) = proto.advance(&mut spec.world, &exec).expect("step") {
        let stress = stress_pa(pt.force, p.specimen.width_m, p.specimen.thickness_m) * 1e-6;
        rows.push((
            length_m(pt.travel) / h,
            stress,
            pt.cracks_tensile,
            pt.cracks_shear,
        ));
    }
    rows
}

fn modulus_gpa(rows: &[(f64, f64, u64, u64)]) -> f64 {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.0 >= 2e-4 && r.0 <= 8e-4)
        .map(|r| (r.0, r.1))
        .collect();
    assert!(pts.len() > 10);
    slope(&pts) * 1e-3
}

#[test]
fn elastic_modulus_is_independent_of_resolution() {
    let coarse = modulus_gpa(&compress(Resolution::Coarse.radius_factor(), 1e-3, 1));
    // Twice the particles of coarse.
    let finer = modulus_gpa(&compress(
        Resolution::Coarse.radius_factor() / 2f64.sqrt(),
        1e-3,
        1,
    ));
    println!("E = {coarse:.2} GPa (coarse), {finer:.2} GPa (2x particles)");
    assert!(coarse > 1.0 && coarse < 100.0, "E = {coarse} GPa");
    assert!(
        (coarse - finer).abs() / finer < 0.05,
        "E {coarse:.2} vs {finer:.2} GPa"
    );
}

#[test]
fn fails_past_a_peak_by_bond_breakage() {
    let rows = compress(Resolution::Coarse.radius_factor(), 0.02, 1);
    let (ipk, peak) = rows
        .iter()
        .enumerate()
        .map(|(i, r)| (i, r.1))
        .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    let last = rows.last().expect("rows");
    println!(
        "UCS {peak:.1} MPa at strain {:.4}; end: {:.1} MPa, cracks {} tensile / {} shear",
        rows[ipk].0, last.1, last.2, last.3
    );
    assert!(ipk + 1 < rows.len(), "no post-peak branch");
    assert!(
        last.1 < 0.75 * peak,
        "stress must fall after the peak: {} vs {peak}",
        last.1
    );
    let cracks_at_peak = rows[ipk].2 + rows[ipk].3;
    let cracks_end = last.2 + last.3;
    assert!(
        cracks_end > cracks_at_peak + 10,
        "failure is bond breakage: {cracks_at_peak} -> {cracks_end}"
    );
    assert!(
        last.2 > 0 && last.3 > 0,
        "both tensile and shear cracks form"
    );
    // Few cracks in the elastic part: under a third of the stress, almost none.
    let early = rows
        .iter()
        .filter(|r| r.1 < peak / 3.0)
        .map(|r| r.2 + r.3)
        .max()
        .unwrap_or(0);
    assert!(
        early * 20 < cracks_end.max(1),
        "cracks before a third of the peak: {early} of {cracks_end}"
    );
}

#[test]
fn in_direct_tension_the_block_breaks_by_tensile_cracks_at_a_fraction_of_its_ucs() {
    let factor = Resolution::Coarse.radius_factor();
    let peak = |rows: &[(f64, f64, u64, u64)]| rows.iter().map(|r| r.1).fold(f64::MIN, f64::max);
    let tension = load(Sense::Tension, factor, 0.02, 1);
    let ucs = peak(&compress(factor, 0.02, 1));
    let sigma_t = peak(&tension);
    let last = tension.last().expect("rows");
    println!(
        "tensile strength {sigma_t:.2} MPa, UCS {ucs:.1} MPa: UCS / sigma_t = {:.2}; end {:.2} MPa, cracks {} tensile / {} shear",
        ucs / sigma_t,
        last.1,
        last.2,
        last.3
    );
    // It pulls (the stress in the loading's sense is positive) and fails: the stress falls
    // after the peak, by tensile cracks.
    assert!(sigma_t > 0.5, "tensile strength {sigma_t} MPa");
    assert!(
        last.1 < 0.7 * sigma_t,
        "no failure: {} of {sigma_t}",
        last.1
    );
    assert!(last.2 > 3 * last.3, "tensile cracks dominate: {last:?}");
    // Weaker in tension than in compression, as any rock (a sandstone by 10-14 times; a
    // parallel-bond material by less, Potyondy & Cundall 2004: docs/calibration.md).
    assert!(sigma_t < ucs / 2.0, "sigma_t {sigma_t} vs UCS {ucs}");
}

/// An unjointed specimen is one bonded block: no smooth joint anywhere. (Until 2026-12-14
/// the particles were still split by the profile, which left an unbonded smooth joint
/// across the "intact" specimen: E read 8 GPa instead of 30.)
#[test]
fn an_unjointed_specimen_has_no_joint() {
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.jointed = false;
    let exec = Rayon::new(1).expect("pool");
    let mut spec =
        rockjoint_run::specimen::build_specimen(&p, &exec, Some(&cache(TMP))).expect("specimen");
    assert_eq!(spec.assembly.joint_contacts, 0);
    assert_eq!(spec.world.joint_contacts(), 0);
    assert!(spec.world.profile.is_none());
    // Nearly every contact of the packing is bonded.
    let bonds = spec.world.intact_bonds() as f64;
    assert!(
        bonds > 1.5 * spec.assembly.particles as f64,
        "{bonds} bonds"
    );
}

/// `interaction_range` bonds near neighbours that do not touch: more bonds on the same
/// packing (the packing's genesis does not read it), none with a gap beyond the range.
#[test]
fn the_interaction_range_bonds_near_neighbours_on_the_same_packing() {
    use rockjoint_core::store::Store;
    let mut p = RunParams::at(Resolution::Coarse);
    p.specimen.jointed = false;
    let exec = Rayon::new(1).expect("pool");
    let build = |p: &RunParams| {
        rockjoint_run::specimen::build_specimen(p, &exec, Some(&cache(TMP))).expect("specimen")
    };
    let mut touching = build(&p);
    p.effects.interaction_range.enabled = true;
    let mut ranged = build(&p);
    assert_eq!(touching.packing, ranged.packing);
    let (a, b) = (touching.world.intact_bonds(), ranged.world.intact_bonds());
    assert!(
        b as f64 > 1.15 * a as f64,
        "{a} bonds touching, {b} within the range"
    );
    let g = p.effects.interaction_range.gap_ratio;
    let n = ranged.world.state.contacts as usize;
    let s = ranged.world.store.slices();
    for c in s.contacts[..n].iter().filter(|c| c.is_bonded()) {
        let (qa, qb) = (&s.particles[c.a as usize], &s.particles[c.b as usize]);
        let d = ((length_m(qb.pos[0] - qa.pos[0])).powi(2)
            + (length_m(qb.pos[1] - qa.pos[1])).powi(2))
        .sqrt();
        let (ra, rb) = (length_m(qa.radius), length_m(qb.radius));
        assert!(
            d - ra - rb <= g * ra.min(rb) * 1.0001,
            "a bond across a gap of {} m",
            d - ra - rb
        );
    }
}
