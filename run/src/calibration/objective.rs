//! What a calibration minimises: the weighted mean squared relative error of the
//! *packing means*,
//!
//! `J = sum_i w_i ((m_i - v_i) / v_i)^2 / sum_i w_i`,
//!
//! where `v_i` is target `i`'s laboratory value, `w_i` its weight and `m_i` the mean of the
//! simulated quantity over the packings. Fitting the mean (not each packing) is what a lab
//! value is: Table 2's peaks are means of five specimens. `sqrt(J)` is the RMS relative
//! error the report quotes. A simulation that failed, or a quantity it could not measure
//! (no modulus on a curve too short to fit), makes `J` [`FAILED_OBJECTIVE`], far above any
//! real set, so the search walks away from it.
//!
//! [`Stats`] are the per-target statistics over packings the report shows: mean, standard
//! deviation (n - 1), coefficient of variation, range, the packings that lock (over 1.5x
//! the laboratory value), and for a joint the failure mode of the mean dilation.

use super::simulation::{mode_of, Outcome, PeakStop, Simulation};
use super::targets::{Quantity, SearchSettings, Target, TestKind};
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::failure_mode;

/// `J` of a parameter set whose simulations failed or measured nothing.
pub const FAILED_OBJECTIVE: f64 = 1e3;
/// A packing "locks" above this multiple of the laboratory value (the joint rides its
/// secondary teeth instead of shearing or sliding over them).
pub const LOCKING_RATIO: f64 = 1.5;

/// The parameters of one test at a target's condition on packing `seed`.
pub fn test_params(base: &RunParams, t: &Target, seed: u64) -> RunParams {
    let mut p = *base;
    p.specimen.seed = seed;
    match t.test {
        TestKind::Uniaxial | TestKind::Tension => {
            p.specimen.jointed = false;
            p.specimen.intact = false;
        }
        TestKind::IntactShear => {
            p.specimen.jointed = true;
            p.specimen.intact = true;
            p.specimen.angle_deg = 0.0;
            p.loading.normal_stress_pa = t.normal_stress_mpa * 1e6;
        }
        TestKind::JointShear => {
            p.specimen.jointed = true;
            p.specimen.intact = false;
            p.specimen.angle_deg = t.angle_deg;
            p.loading.normal_stress_pa = t.normal_stress_mpa * 1e6;
        }
    }
    p
}

/// The simulations `targets` need on `seeds`: one per condition and packing, run to full
/// length when a residual is among its targets, or for a joint when `full_length`
/// (validation: its failure mode needs the whole test's dilation). In a fixed order (targets, then seeds);
/// targets sharing a condition share the entry.
pub fn simulations(
    base: &RunParams,
    targets: &[&Target],
    seeds: &[u64],
    s: &SearchSettings,
    full_length: bool,
) -> Vec<Simulation> {
    let mut out: Vec<Simulation> = Vec::new();
    for t in targets {
        // The whole run is wanted for a joint's mode (`full_length`), a residual, or a
        // target that may not stop past its peak.
        let full = (full_length && t.test == TestKind::JointShear)
            || targets.iter().any(|o| {
                same_condition(o, t) && (o.quantity == Quantity::ResidualMpa || !o.stop_past_peak)
            });
        for &seed in seeds {
            let sim = Simulation {
                test: t.test,
                full_length: full,
                params: test_params(base, t, seed),
                peak_stop: PeakStop::default(),
                platen_velocity_m_s: s.platen_velocity_m_s,
                max_strain: s.uniaxial_max_strain,
            };
            if !out.contains(&sim) {
                out.push(sim);
            }
        }
    }
    out
}

fn same_condition(a: &Target, b: &Target) -> bool {
    a.test == b.test && a.angle_deg == b.angle_deg && a.normal_stress_mpa == b.normal_stress_mpa
}

/// The quantity a target reads from an outcome.
pub fn measured(t: &Target, o: &Outcome) -> Option<f64> {
    if o.failed() {
        return None;
    }
    match t.quantity {
        Quantity::UcsMpa => o.ucs_mpa,
        Quantity::TensileStrengthMpa => o.tensile_strength_mpa,
        Quantity::YoungsModulusGpa => o.youngs_modulus_gpa,
        Quantity::PeakMpa => o.peak_mpa,
        Quantity::ResidualMpa => o.residual_mpa,
    }
}

/// A target's statistics over packings.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Stats {
    pub packings: usize,
    /// Packings whose simulation failed or measured nothing.
    pub missing: usize,
    pub mean: f64,
    pub sd: f64,
    /// `sd / mean`.
    pub cov: f64,
    pub min: f64,
    pub max: f64,
    /// `100 (mean - value) / value`.
    pub error_pct: f64,
    /// Packings over [`LOCKING_RATIO`] x the value (peak targets).
    pub locking: usize,
    /// The failure mode of the mean of the maximum dilations (joint shear).
    pub mode: Option<String>,
    /// Each packing's climbing index (`failure_mode::climbing_index`; joint shear run to
    /// full length, NaN for a missing one); empty otherwise.
    pub climbing_indices: Vec<f64>,
    /// The per-packing values, in seed order (NaN for a missing one).
    pub values: Vec<f64>,
}

/// Mean (NaN for no value) and sample standard deviation (n - 1; 0 for fewer than two).
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, 0.0);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = if v.len() < 2 {
        0.0
    } else {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    };
    (mean, sd)
}

/// Statistics of `t` over the outcomes of its simulations on each packing.
pub fn stats(t: &Target, outcomes: &[&Outcome], p: &RunParams) -> Stats {
    let values: Vec<f64> = outcomes
        .iter()
        .map(|o| measured(t, o).unwrap_or(f64::NAN))
        .collect();
    let ok: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let (mean, sd) = mean_sd(&ok);
    // The mode is of the whole test's dilation: not of runs cut past their peak.
    let whole = outcomes.iter().all(|o| o.status == "complete");
    let dilations: Vec<f64> = outcomes.iter().filter_map(|o| o.max_dilation_mm).collect();
    let mut q = *p;
    q.specimen.angle_deg = t.angle_deg;
    let joint_whole = whole && t.test == TestKind::JointShear;
    let mode = (joint_whole && !dilations.is_empty()).then(|| {
        let mean_dil = dilations.iter().sum::<f64>() / dilations.len() as f64;
        mode_of(mean_dil, &q).to_string()
    });
    let climbing_indices = if joint_whole {
        outcomes
            .iter()
            .map(|o| {
                o.max_dilation_mm
                    .and_then(|d| {
                        failure_mode::climbing_index(d * 1e-3, t.angle_deg, q.specimen.wavelength_m)
                    })
                    .unwrap_or(f64::NAN)
            })
            .collect()
    } else {
        vec![]
    };
    Stats {
        packings: values.len(),
        missing: values.len() - ok.len(),
        mean,
        sd,
        cov: sd / mean,
        min: ok.iter().copied().fold(f64::INFINITY, f64::min),
        max: ok.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        error_pct: 100.0 * (mean - t.value) / t.value,
        locking: if t.quantity == Quantity::PeakMpa {
            ok.iter().filter(|&&v| v > LOCKING_RATIO * t.value).count()
        } else {
            0
        },
        mode,
        climbing_indices,
        values,
    }
}

/// `J` of targets whose statistics are `stats` (module docs).
pub fn objective(targets: &[&Target], stats: &[Stats]) -> f64 {
    let mut sum = 0.0;
    let mut weights = 0.0;
    for (t, s) in targets.iter().zip(stats) {
        if t.weight == 0.0 {
            continue;
        }
        if s.missing > 0 || !s.mean.is_finite() {
            return FAILED_OBJECTIVE;
        }
        let e = (s.mean - t.value) / t.value;
        sum += t.weight * e * e;
        weights += t.weight;
    }
    if weights > 0.0 {
        sum / weights
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::targets::Quantity;

    fn target(value: f64, weight: f64) -> Target {
        Target {
            test: TestKind::JointShear,
            quantity: Quantity::PeakMpa,
            value,
            weight,
            angle_deg: 30.0,
            normal_stress_mpa: 2.0,
            mode: None,
            stop_past_peak: true,
            line: 1,
        }
    }

    fn outcome(peak: f64, dil: f64) -> Outcome {
        Outcome {
            peak_mpa: Some(peak),
            residual_mpa: None,
            ucs_mpa: None,
            youngs_modulus_gpa: None,
            tensile_strength_mpa: None,
            max_dilation_mm: Some(dil),
            peak_at_mm: Some(1.0),
            ended_at: 5.0,
            cracks_tensile: 0,
            cracks_shear: 0,
            state_hash: String::new(),
            status: "complete".into(),
            cost_s: 0.0,
        }
    }

    #[test]
    fn the_objective_is_the_weighted_error_of_the_mean() {
        let (a, b) = (target(2.0, 1.0), target(4.0, 3.0));
        let os = [outcome(1.0, 0.0), outcome(3.0, 0.0), outcome(7.0, 0.0)];
        let p = RunParams::default();
        let sa = stats(&a, &[&os[0], &os[1]], &p);
        assert_eq!((sa.mean, sa.error_pct), (2.0, 0.0));
        assert!((sa.sd - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(sa.locking, 0, "3.0 is not over 1.5 x 2.0");
        let sb = stats(&b, &[&os[1], &os[2]], &p);
        assert_eq!(sb.mean, 5.0);
        assert_eq!(sb.locking, 1, "7.0 > 1.5 x 4.0");
        // (0 * 1 + 0.25^2 * 3) / 4
        let j = objective(&[&a, &b], &[sa.clone(), sb]);
        assert!((j - 0.046875).abs() < 1e-15, "{j}");
        let mut failed = outcome(1.0, 0.0);
        failed.status = "failed: overflow".into();
        let sf = stats(&a, &[&failed, &os[1]], &p);
        assert_eq!(sf.missing, 1);
        assert_eq!(objective(&[&a], &[sf]), FAILED_OBJECTIVE);
    }

    #[test]
    fn the_mode_is_of_the_mean_dilation() {
        let t = target(2.0, 1.0);
        let p = RunParams::default();
        // Primary height of 30 deg over 40 mm: 20 tan 30 = 11.5 mm; 8 mm is ~0.7 of it.
        let climbing = stats(&t, &[&outcome(2.0, 7.0), &outcome(2.0, 9.0)], &p);
        assert_eq!(climbing.mode.as_deref(), Some("climbing"));
        let h_p_mm = 20.0 * 30f64.to_radians().tan();
        assert_eq!(climbing.climbing_indices.len(), 2);
        assert!((climbing.climbing_indices[1] - 9.0 / h_p_mm).abs() < 1e-12);
        let gnawing = stats(&t, &[&outcome(2.0, 0.1), &outcome(2.0, 0.3)], &p);
        assert_eq!(gnawing.mode.as_deref(), Some("gnawing"));
        let mut cut = outcome(2.0, 0.1);
        cut.status = "past its peak".into();
        assert_eq!(stats(&t, &[&cut], &p).mode, None, "a cut run has no mode");
        assert!(stats(&t, &[&cut], &p).climbing_indices.is_empty());
    }

    #[test]
    fn targets_at_one_condition_share_a_simulation_run_to_length_for_a_residual() {
        let peak = target(2.0, 1.0);
        let mut residual = target(1.5, 1.0);
        residual.quantity = Quantity::ResidualMpa;
        residual.stop_past_peak = false;
        let s = SearchSettings::default();
        let sims = simulations(
            &RunParams::default(),
            &[&peak, &residual],
            &[1, 2],
            &s,
            false,
        );
        assert_eq!(sims.len(), 2, "one per packing");
        assert!(sims.iter().all(|x| x.full_length));
        assert_eq!(sims[1].params.specimen.seed, 2);
        let sims = simulations(&RunParams::default(), &[&peak], &[1], &s, false);
        assert!(!sims[0].full_length);
        let sims = simulations(&RunParams::default(), &[&peak], &[1], &s, true);
        assert!(sims[0].full_length, "validation runs of a joint are whole");
        let mut intact = target(9.0, 1.0);
        intact.test = TestKind::IntactShear;
        let sims = simulations(&RunParams::default(), &[&intact], &[1], &s, true);
        assert!(!sims[0].full_length, "intact shear has no mode to wait for");
    }
}
