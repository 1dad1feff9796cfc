//! Direct shear of the intact material (`specimen.intact`): the shear box of the jointed
//! specimen, with the contacts across the profile bonded like any other. It measures the
//! strength envelope of the bonded rock, to set against the sandstone's (paper section 2:
//! c = 6.25 MPa, phi = 41.29 deg).

use rockjoint_core::contact::{BreakKind, Model};
use rockjoint_core::cracks::CrackEvent;
use rockjoint_core::params::{MaterialParams, Resolution, RunParams};
use rockjoint_core::store::Store;
use rockjoint_run::exec::Rayon;
use rockjoint_run::shear_test::direct::run_direct;
use rockjoint_run::specimen::build_specimen;
use rockjoint_tests::cache;

const TMP: &str = env!("CARGO_TARGET_TMPDIR");

/// Flat profile, coarse, 1 mm of shear (the intact peak comes at about 0.5 mm), the
/// paper's set (Tables 3 and 4): with it both bond criteria break bonds here (with the
/// calibrated defaults, weaker in tension, every break at 1 and 4 MPa is tensile; the
/// calibration measures their envelope, docs/calibration.md).
fn params(intact: bool, normal_stress_mpa: f64) -> RunParams {
    let mut p = RunParams {
        material: MaterialParams::paper(),
        ..RunParams::at(Resolution::Coarse)
    };
    p.specimen.angle_deg = 0.0;
    p.specimen.intact = intact;
    p.loading.normal_stress_pa = normal_stress_mpa * 1e6;
    p.loading.max_disp_m = 1.0e-3;
    p
}

/// What a run gives.
struct Outcome {
    peak_mpa: f64,
    /// Tensile and shear cracks, each checked against its recorded loads.
    cracks: [usize; 2],
    /// Smooth-joint contacts at assembly and at the end of the run.
    joints_at_assembly: u32,
    joints_at_end: usize,
}

fn run(p: &RunParams) -> Outcome {
    let exec = Rayon::new(1).expect("a one-thread pool can always be built");
    let mut spec = build_specimen(p, &exec, Some(&cache(TMP))).expect("specimen");
    let joints_at_assembly = spec.assembly.joint_contacts;
    let r = run_direct(&mut spec, p, &exec, |_| {}).expect("direct shear");
    assert!(r.error.is_none(), "{:?}", r.error);
    let w = &mut spec.world;
    let cracks = loads_explain_kinds(&r.cracks);
    assert_eq!(
        cracks.map(|n| n as u64),
        [w.state.cracks.tensile, w.state.cracks.shear],
        "every break has its event"
    );
    let n = w.state.contacts as usize;
    let joints_at_end = w.store.slices().contacts[..n]
        .iter()
        .filter(|c| matches!(c.model, Model::Joint(_)))
        .count();
    Outcome {
        peak_mpa: r.peak_mpa,
        cracks,
        joints_at_assembly,
        joints_at_end,
    }
}

/// Each crack's recorded loads meet the criterion of its kind: a tensile break has
/// `pull + bending >= sigma_c A`; a shear break `|F_s| >= tau_c A` with the tensile
/// criterion unmet (it is checked first). Returns the breaks of each kind.
fn loads_explain_kinds(cracks: &[CrackEvent]) -> [usize; 2] {
    let mut kinds = [0; 2];
    for e in cracks {
        let l = e.loads;
        let tension = l.pull + l.bending;
        match e.kind {
            BreakKind::Tensile => {
                assert!(tension >= l.tensile_capacity, "tensile break {e:?}");
                kinds[0] += 1;
            }
            BreakKind::Shear => {
                assert!(l.shear >= l.shear_capacity, "shear break {e:?}");
                assert!(tension < l.tensile_capacity, "shear break {e:?}");
                kinds[1] += 1;
            }
        }
        assert!(l.tensile_capacity > 0 && l.shear_capacity > 0, "{e:?}");
    }
    kinds
}

#[test]
fn the_intact_rock_is_far_stronger_than_its_joint_and_gains_strength_with_normal_stress() {
    let joint = run(&params(false, 1.0));
    assert!(
        joint.joints_at_assembly > 0,
        "the jointed specimen has its smooth joint"
    );
    let (intact_1, intact_4) = (run(&params(true, 1.0)), run(&params(true, 4.0)));
    println!(
        "flat joint at 1 MPa: {:.3} MPa; intact: {:.3} MPa at 1 MPa ({:?} tensile/shear \
         cracks), {:.3} MPa at 4 MPa ({:?} cracks)",
        joint.peak_mpa, intact_1.peak_mpa, intact_1.cracks, intact_4.peak_mpa, intact_4.cracks
    );
    assert_eq!(
        (
            intact_1.joints_at_assembly,
            intact_1.joints_at_end,
            intact_4.joints_at_end
        ),
        (0, 0, 0),
        "no smooth joint"
    );
    // A planar joint slides at its friction (0.3 x 1 MPa); the intact material must be
    // broken through: bond strengths of 22.5 and 36.5 MPa give several MPa even unconfined.
    assert!(intact_1.peak_mpa > 5.0 * joint.peak_mpa);
    let total = |o: &Outcome| o.cracks[0] + o.cracks[1];
    assert!(
        total(&intact_1) > 0 && total(&intact_4) > 0,
        "the peak is a fracture"
    );
    // The load check of `run` saw both kinds of break, so it checked both criteria. Shear
    // breaks are rare in the bonded rock (230 tensile / 1 shear at 1 MPa, 269 / 0 at 4 MPa:
    // bending reaches sigma_c first; see docs/verification.md on Fig. 16).
    assert!(intact_1.cracks[0] + intact_4.cracks[0] > 0);
    assert!(intact_1.cracks[1] + intact_4.cracks[1] > 0);
    // Friction of the fractured material: the strength grows with the normal stress, at a
    // slope tan(phi) of order one (measured 1.01, phi = 45 deg, over 1-8 MPa to 3 mm).
    let tan_phi = (intact_4.peak_mpa - intact_1.peak_mpa) / 3.0;
    assert!((0.3..2.0).contains(&tan_phi), "tan phi = {tan_phi:.3}");
}
