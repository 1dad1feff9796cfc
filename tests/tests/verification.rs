//! Physics verification of the DEM against closed-form answers.

use rockjoint_tests::{direct_shear, ratios, slope, verification_params};

const TMP: &str = env!("CARGO_TARGET_TMPDIR");
/// Smooth-joint friction of Table 4.
const MU_J: f64 = 0.3;

/// Mean of the stress ratio over the rows past `from_mm`.
fn mean_ratio(rows: &[(f64, f64, f64)], from_mm: f64) -> f64 {
    let v: Vec<f64> = rows
        .iter()
        .filter(|r| r.0 >= from_mm)
        .map(|r| r.1)
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn planar_joint_slides_at_the_joint_friction_at_two_normal_stresses() {
    for sigma in [1.0, 3.0] {
        let p = verification_params(0.0, sigma, 1.0);
        let r = direct_shear(&p, TMP);
        let rows = ratios(&r, &p);
        let ratio = mean_ratio(&rows, 0.4);
        assert!(
            (ratio - MU_J).abs() / MU_J < 0.03,
            "sigma_n = {sigma} MPa: steady tau/sigma = {ratio:.4}, joint friction {MU_J}"
        );
        // A planar joint neither dilates nor compacts while sliding (no dilation angle).
        let dil: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.0 >= 0.4)
            .map(|r| (r.0, r.2))
            .collect();
        assert!(slope(&dil).abs() < 0.01, "dilation rate {}", slope(&dil));
        assert!(r.consolidation_converged);
        // Energy: the frame's work on the specimen, the integral of tau A over the shear
        // displacement, is what the sliding joint dissipates, less the bulk's elastic
        // energy and what damping takes (the bonds never break here).
        let area_m2 = p.specimen.width_m * p.specimen.thickness_m;
        let mut frame_work_j = 0.0;
        let mut last_mm = 0.0;
        for row in &rows {
            frame_work_j += row.1 * p.loading.normal_stress_pa * area_m2 * (row.0 - last_mm) * 1e-3;
            last_mm = row.0;
        }
        let share = r.joint_work_j / frame_work_j;
        println!(
            "sigma_n = {sigma} MPa: joint work {:.3} J of the frame's {frame_work_j:.3} J ({share:.3})",
            r.joint_work_j
        );
        assert!(
            (0.95..=1.0).contains(&share),
            "the joint dissipated {:.3} J of the frame's {frame_work_j:.3} J",
            r.joint_work_j
        );
    }
}

#[test]
fn sawtooth_follows_patton() {
    let phi_b = MU_J.atan();
    for i_deg in [10.0f64, 20.0] {
        // 2 mm of shear: at coarse resolution a disc is ~4 mm across, and the dilation
        // measured over half a millimetre wobbles by +-10 % as joint contacts change
        // partners (160 x 120 mm, 0.5-1.0 mm: 0.400 for tan 20 deg = 0.364; 0.5-2.0 mm:
        // 0.377).
        let mut p = verification_params(i_deg, 1.0, 2.0);
        // Three wavelengths (120 x 60 mm, 3/8 of the discs): Patton's law does not depend
        // on the number of teeth, and fewer teeth only make the means noisier (with two,
        // 80 x 60 mm, the 20 deg dilation rate is 4.5 % low).
        p.specimen.width_m = 0.120;
        p.specimen.height_m = 0.060;
        // At the paper's 0.2 m/s the onset of climbing overshoots by ~15 % at coarse
        // resolution (the upper block bounces on the joint before it settles into climbing):
        // not quasi-static. A quarter of the rate removes the overshoot.
        p.loading.shear_velocity_m_s = 0.05;
        let r = direct_shear(&p, TMP);
        let rows = ratios(&r, &p);
        let i = i_deg.to_radians();
        let patton = (phi_b + i).tan();
        let ratio = mean_ratio(&rows, 0.5);
        let peak = rows.iter().map(|r| r.1).fold(0.0, f64::max);
        assert!(
            (ratio - patton).abs() / patton < 0.05,
            "i = {i_deg}: tau/sigma = {ratio:.4}, Patton {patton:.4}"
        );
        assert!(
            (peak - patton).abs() / patton < 0.05,
            "i = {i_deg}: peak {peak:.4} vs Patton {patton:.4}"
        );
        let dil: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.0 >= 0.5)
            .map(|r| (r.0, r.2))
            .collect();
        let rate = slope(&dil);
        eprintln!(
            "i = {i_deg}: tau/sigma {ratio:.4}, peak {peak:.4}, Patton {patton:.4}; \
             dilation rate {rate:.4}, tan i {:.4}",
            i.tan()
        );
        assert!(
            (rate - i.tan()).abs() / i.tan() < 0.05,
            "i = {i_deg}: dilation rate {rate:.4}, tan i = {:.4}",
            i.tan()
        );
    }
}

/// docs/design.md: the shear rate is quasi-static when halving it moves the peak by
/// under 2 %. One specimen's peak moves by several per cent with any perturbation of its
/// history (measured with the paper's parameters at 15 deg / 1 MPa, 1.5 mm: coarse seeds
/// 1-3 +1.7, -1.4, -2.6 % on halving the rate; medium seed 1: 3.69, 3.39, 3.52 MPa at 0.2,
/// 0.1, 0.05 m/s, not a trend), so the check compares the mean over five packings, at the
/// paper's 0.2 m/s, with Table 3's material (`reference::material`, the former defaults:
/// 1.7 %). The calibrated defaults, half as stiff, are not quasi-static by this measure:
/// 2.369 MPa at 0.2 m/s against 2.297 at 0.1 (+3.1 %; docs/calibration.md, "Shear rate").
#[test]
fn the_paper_shear_rate_is_quasi_static_for_table_3_material() {
    let peak = |seed: u64, velocity: f64| {
        let mut p = rockjoint_core::RunParams {
            material: rockjoint_core::reference::material(),
            ..rockjoint_core::RunParams::at(rockjoint_core::params::Resolution::Coarse)
        };
        p.specimen.seed = seed;
        // 30 deg / 2 MPa peaks within the first millimetre (15 deg / 1 MPa, which climbs
        // its primary asperity, only after several: its 1.2 mm value is a pre-peak one).
        p.specimen.angle_deg = 30.0;
        p.loading.normal_stress_pa = 2.0e6;
        p.loading.max_disp_m = 1.2e-3;
        p.loading.shear_velocity_m_s = velocity;
        direct_shear(&p, TMP).peak_mpa
    };
    let default = rockjoint_core::RunParams::at(rockjoint_core::params::Resolution::Coarse)
        .loading
        .shear_velocity_m_s;
    let rates = [default, default / 2.0];
    // The ten runs on two threads, one run per thread at a time; the halved rate takes
    // twice the steps, so its runs go first and the two threads end together.
    let jobs: Vec<(u64, usize)> = [1, 0]
        .into_iter()
        .flat_map(|rate| (1..=5).map(move |seed| (seed, rate)))
        .collect();
    let peaks: Vec<(usize, f64)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2)
            .map(|k| {
                let (jobs, peak) = (&jobs, &peak);
                s.spawn(move || {
                    jobs.iter()
                        .skip(k)
                        .step_by(2)
                        .map(|&(seed, rate)| (rate, peak(seed, rates[rate])))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a run panicked"))
            .collect()
    });
    let mean = |rate: usize| {
        peaks
            .iter()
            .filter(|p| p.0 == rate)
            .map(|p| p.1)
            .sum::<f64>()
            / 5.0
    };
    let (fast, slow) = (mean(0), mean(1));
    println!("mean peak {fast:.3} MPa at {default} m/s, {slow:.3} MPa at half the rate");
    assert!(
        (fast - slow).abs() / slow < 0.02,
        "peak {fast:.3} vs {slow:.3} MPa: not quasi-static"
    );
}

#[test]
fn planar_joint_with_dilation_climbs_at_tan_psi() {
    // Micro-effect joint_dilation, psi = 10 deg, on a planar joint under CNL: the joint
    // opens by tan psi per unit of slip, so the upper block climbs at tan psi. As in PFC's
    // smooth joint, the dilation acts on the normal force only: under constant normal load
    // the joint force stays at the load and the shear stress at mu sigma (the strength
    // changes only where the rise is resisted: constant normal stiffness, interlocking).
    let mut p = verification_params(0.0, 1.0, 1.5);
    p.effects.joint_dilation.enabled = true;
    p.effects.joint_dilation.angle_deg = 10.0;
    let r = direct_shear(&p, TMP);
    let rows = ratios(&r, &p);
    let tan_psi = 10f64.to_radians().tan();
    let dil: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.0 >= 0.5)
        .map(|r| (r.0, r.2))
        .collect();
    let rate = slope(&dil);
    assert!(
        (rate - tan_psi).abs() / tan_psi < 0.1,
        "dilation rate {rate:.4} vs tan psi {tan_psi:.4}"
    );
    let ratio = mean_ratio(&rows, 0.5);
    assert!(
        (ratio - MU_J).abs() / MU_J < 0.03,
        "tau/sigma {ratio:.4} vs mu = {MU_J}"
    );
}
