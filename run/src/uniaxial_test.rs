//! Unconfined loading of the intact bonded block: in compression its uniaxial compressive
//! strength and Young's modulus, the two values a bonded-particle material is first
//! calibrated to (Potyondy & Cundall 2004; the paper's sandstone: UCS 60.34 MPa, E 13.63
//! GPa, section 2); in direct tension its tensile strength, whose ratio to the UCS a
//! sandstone holds at about 10-14 and a parallel-bond material falls well short of. The
//! core's [`Uniaxial`] protocol on an unjointed specimen (`specimen.jointed = false`), run to
//! failure (a 30 % drop after the peak,
//! [`rockjoint_core::protocol::uniaxial::POST_PEAK_DROP`]) or to a maximum strain.
//!
//! Young's modulus is the ISRM "average modulus": the least-squares slope of stress
//! against strain over the points between 10 % and 50 % of the peak stress before the
//! peak, the straight part of the curve (below it the platens seat, above it cracks
//! soften the block).

use crate::error::{RunError, TestFailure};
use crate::exec::Rayon;
use crate::packing_cache::PackingCache;
use crate::shear_test::at_step;
use crate::specimen::build_specimen;
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::observe::stress_pa;
pub use rockjoint_core::protocol::uniaxial::Sense;
use rockjoint_core::protocol::uniaxial::{Event, Uniaxial};
use rockjoint_core::units::convert::length_m;

/// Axial strain between two recorded points, as a fraction of the block's height: 100
/// points to 0.2 % strain, enough for the modulus's fit.
const RECORD_STRAIN: f64 = 2e-5;
/// Steps over which the platen velocity ramps up (as the shear tests).
const RAMP_STEPS: u32 = 2000;
/// Band of the peak stress the modulus is fitted over (ISRM average modulus).
const MODULUS_BAND: (f64, f64) = (0.1, 0.5);

/// What a uniaxial test produced (stress and strain positive in the loading's sense).
#[derive(Clone, Debug)]
pub struct UniaxialResult {
    /// `(axial strain, axial stress in MPa)` rows.
    pub curve: Vec<(f64, f64)>,
    /// The peak stress: the UCS in compression, the tensile strength in tension.
    pub strength_mpa: f64,
    /// NaN when fewer than three points fall in the fitted band.
    pub youngs_modulus_gpa: f64,
    pub strain_at_peak: f64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    pub state_hash: u64,
    pub steps: u64,
    pub error: Option<TestFailure>,
}

/// Loads the unjointed block of `p` (its `jointed` is set to false) in `sense` at
/// `platen_velocity_m_s` until it fails or reaches `max_strain`, on one thread.
pub fn run_uniaxial(
    p: &RunParams,
    sense: Sense,
    platen_velocity_m_s: f64,
    max_strain: f64,
    cache: Option<&PackingCache>,
) -> Result<UniaxialResult, RunError> {
    let mut p = *p;
    p.specimen.jointed = false;
    p.specimen.intact = false;
    let pool = Rayon::new(1)?;
    let mut spec = build_specimen(&p, &pool, cache)?;
    let h = p.specimen.height_m;
    let mut proto = Uniaxial::new(
        sense,
        platen_velocity_m_s,
        RECORD_STRAIN * h,
        max_strain * h,
        RAMP_STEPS,
        spec.assembly.timestep_s,
    )?;
    let mut curve = Vec::new();
    let mut last = (0, 0);
    let mut error = None;
    loop {
        match at_step(proto.advance(&mut spec.world, &Serial), &spec.world) {
            Ok(Event::Point(pt)) => {
                let stress = stress_pa(pt.force, p.specimen.width_m, p.specimen.thickness_m);
                curve.push((length_m(pt.travel) / h, stress * 1e-6));
                last = (pt.cracks_tensile, pt.cracks_shear);
            }
            Ok(Event::Finished) => break,
            Err(e) => {
                error = Some(e);
                break;
            }
        }
    }
    let (strength_mpa, strain_at_peak, youngs_modulus_gpa) = strength_and_modulus(&curve);
    Ok(UniaxialResult {
        curve,
        strength_mpa,
        youngs_modulus_gpa,
        strain_at_peak,
        cracks_tensile: last.0,
        cracks_shear: last.1,
        state_hash: spec.world.state_hash(),
        steps: spec.world.state.step,
        error,
    })
}

/// `(peak stress MPa, strain at the peak, average modulus GPa)` of a stress-strain curve.
pub fn strength_and_modulus(curve: &[(f64, f64)]) -> (f64, f64, f64) {
    let Some((ipk, &(strain_pk, peak))) = curve
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
    else {
        return (f64::NAN, f64::NAN, f64::NAN);
    };
    let (lo, hi) = (MODULUS_BAND.0 * peak, MODULUS_BAND.1 * peak);
    let band: Vec<(f64, f64)> = curve[..=ipk]
        .iter()
        .copied()
        .filter(|&(_, s)| s >= lo && s <= hi)
        .collect();
    let modulus = if band.len() < 3 {
        f64::NAN
    } else {
        let n = band.len() as f64;
        let (mx, my) = band
            .iter()
            .fold((0.0, 0.0), |a, &(x, y)| (a.0 + x / n, a.1 + y / n));
        let (sxy, sxx) = band.iter().fold((0.0, 0.0), |a, &(x, y)| {
            (a.0 + (x - mx) * (y - my), a.1 + (x - mx) * (x - mx))
        });
        // MPa per unit strain to GPa.
        if sxx > 0.0 {
            sxy / sxx * 1e-3
        } else {
            f64::NAN
        }
    };
    (peak, strain_pk, modulus)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modulus_is_the_slope_of_the_straight_part() {
        // Seating below 10 %, linear at 20 GPa, softening to a 60 MPa peak, then failure.
        let mut curve = vec![(0.0, 0.0), (1e-4, 0.5)];
        let mut e = 1e-4;
        while e < 2.5e-3 {
            e += 5e-5;
            let s = 0.5 + 20e3 * (e - 1e-4);
            curve.push((e, if s > 40.0 { 40.0 + (s - 40.0) * 0.4 } else { s }));
        }
        let peak = curve.last().unwrap().1;
        curve.push((e + 1e-4, 0.5 * peak));
        let (ucs, at, modulus) = strength_and_modulus(&curve);
        assert_eq!(ucs, peak);
        assert_eq!(at, e);
        assert!((modulus - 20.0).abs() < 1e-6, "{modulus}");
        assert!(strength_and_modulus(&[]).0.is_nan());
        assert!(strength_and_modulus(&[(0.0, 1.0)]).2.is_nan());
    }
}
