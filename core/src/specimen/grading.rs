//! Disc size against height: a uniform specimen, or a graded one with fine discs in a band
//! about the joint and coarse discs beyond.
//!
//! The joint's teeth are small against a coarse disc (secondary tooth base 4.1-5.7 mm,
//! coarse radii 1.4-2.0 mm), but only the material near the joint breaks in a direct or
//! cyclic shear test (paper Figs. 11-13: the cracks lie within a tooth's height of the
//! profile). A graded specimen resolves the teeth where they are and keeps the rest coarse.
//!
//! Heights `y` are from the specimen's base; the joint's mean plane is at `H/2`. With
//! `specimen.band_radius_factor = f_b > 0` the radius factor is
//!
//! - `f_b` for `|y - H/2| <= e + m`, the band: the teeth's envelope `e = h_p/2 + h_s`
//!   (primary half-height plus secondary height, [`JointProfile`]) and the margin
//!   `m = specimen.band_margin_m` on each side;
//! - rising linearly from `f_b` to `f = specimen.radius_factor` over the transition
//!   `t = specimen.band_transition_m` on each side, in [`TRANSITION_STRIPS`] strips of equal
//!   height, each at the factor of its mid-height;
//! - `f` beyond.
//!
//! Each strip of height `dy` holds `round((1 - n) W dy / (pi E[R^2] f_k^2))` discs
//! (`E[R^2] = (a^2 + ab + b^2)/3` for radii uniform in `[a, b] = [R_min, R_max]`), so the
//! porosity `n` is the same in every strip. The packing ([`super::packing`]) places a
//! strip's discs in it; the radius expansion closes any gap at the strips' borders, so the
//! transition leaves no gap or overlap. Bonds between discs of different sizes follow the
//! same rule as between equal ones (gap and bond radius by `min(R_A, R_B)`,
//! [`super::assembly`]).
//!
//! Without a band (`f_b = 0`) there is one strip, the whole specimen, and the packing is the
//! uniform one (the same bits as before grading existed).

use crate::error::Error;
use crate::geometry::JointProfile;
use crate::params::RunParams;
use crate::units::convert;
use heapless::Vec;

/// Strips of the linear transition on each side of the band.
pub const TRANSITION_STRIPS: usize = 6;
/// Most strips: coarse, transition, band, transition, coarse.
pub const MAX_STRIPS: usize = 3 + 2 * TRANSITION_STRIPS;

/// A horizontal strip of the specimen with one radius factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strip {
    /// Heights of its bottom and top (m).
    pub y0_m: f64,
    pub y1_m: f64,
    pub radius_factor: f64,
    /// Discs it holds.
    pub count: usize,
}

/// The strips of a specimen, bottom to top, and their disc counts.
#[derive(Clone, Debug, PartialEq)]
pub struct Grading {
    strips: Vec<Strip, MAX_STRIPS>,
}

impl Grading {
    /// The grading of `p`'s specimen.
    pub fn new(p: &RunParams) -> Result<Self, Error> {
        let s = &p.specimen;
        let h = s.height_m;
        let mut strips: Vec<Strip, MAX_STRIPS> = Vec::new();
        let mut add = |y0: f64, y1: f64, f: f64| {
            if y1 > y0 {
                // MAX_STRIPS counts every strip the layout below can make.
                let _ = strips.push(Strip {
                    y0_m: y0,
                    y1_m: y1,
                    radius_factor: f,
                    count: count(p, y1 - y0, f),
                });
            }
        };
        if s.band_radius_factor == 0.0 {
            add(0.0, h, s.radius_factor);
            return Ok(Grading { strips });
        }
        let profile = JointProfile::new(s)?;
        let envelope = 0.5 * convert::length_m(profile.primary_height)
            + convert::length_m(profile.secondary_height);
        let half = (envelope + s.band_margin_m).min(0.5 * h);
        let (lo, hi) = (0.5 * h - half, 0.5 * h + half);
        let (fb, fc) = (s.band_radius_factor, s.radius_factor);
        let t = s.band_transition_m.min(lo);
        let dy = t / TRANSITION_STRIPS as f64;
        // Factor at a distance `d` into the transition from the band.
        let ramp = |d: f64| fb + (fc - fb) * d / t;
        add(0.0, lo - t, fc);
        for k in (0..TRANSITION_STRIPS).rev() {
            let (a, b) = (lo - (k + 1) as f64 * dy, lo - k as f64 * dy);
            add(a, b, ramp((k as f64 + 0.5) * dy));
        }
        add(lo, hi, fb);
        for k in 0..TRANSITION_STRIPS {
            let (a, b) = (hi + k as f64 * dy, hi + (k + 1) as f64 * dy);
            add(a, b, ramp((k as f64 + 0.5) * dy));
        }
        add(hi + t, h, fc);
        Ok(Grading { strips })
    }

    /// The strips, bottom to top.
    pub fn strips(&self) -> &[Strip] {
        &self.strips
    }

    /// Discs of the whole specimen.
    pub fn particle_count(&self) -> usize {
        self.strips.iter().map(|s| s.count).sum()
    }

    /// The smallest and largest radius factor of any strip.
    pub fn factor_range(&self) -> (f64, f64) {
        self.strips
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), s| {
                (lo.min(s.radius_factor), hi.max(s.radius_factor))
            })
    }

    /// True for a graded specimen (more than one strip).
    pub fn is_graded(&self) -> bool {
        self.strips.len() > 1
    }
}

/// Discs in a strip of height `dy_m` at radius factor `f`.
fn count(p: &RunParams, dy_m: f64, f: f64) -> usize {
    let s = &p.specimen;
    let a = p.material.radius_min_m * f;
    let b = p.material.radius_max_m * f;
    let mean_r2 = (a * a + a * b + b * b) / 3.0;
    libm::round((1.0 - s.porosity) * s.width_m * dy_m / (core::f64::consts::PI * mean_r2)) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Resolution;

    fn graded(angle_deg: f64) -> RunParams {
        let mut p = RunParams::default();
        p.specimen.radius_factor = Resolution::Coarse.radius_factor();
        p.specimen.band_radius_factor = Resolution::Medium.radius_factor();
        p.specimen.band_margin_m = 0.004;
        p.specimen.band_transition_m = 0.006;
        p.specimen.angle_deg = angle_deg;
        p
    }

    #[test]
    fn a_uniform_specimen_is_one_strip_of_the_whole_height() {
        let p = RunParams::default();
        let g = Grading::new(&p).unwrap();
        assert_eq!(g.strips().len(), 1);
        assert!(!g.is_graded());
        let s = g.strips()[0];
        assert_eq!((s.y0_m, s.y1_m), (0.0, p.specimen.height_m));
        assert_eq!(s.radius_factor, p.specimen.radius_factor);
    }

    #[test]
    fn the_band_holds_the_teeth_and_its_margin_and_the_strips_tile_the_height() {
        for angle in [0.0, 15.0, 30.0, 45.0] {
            let p = graded(angle);
            let g = Grading::new(&p).unwrap();
            let strips = g.strips();
            assert_eq!(strips.len(), MAX_STRIPS, "{angle}");
            // No gap or overlap: each strip starts where the one below ends.
            assert_eq!(strips[0].y0_m, 0.0);
            for w in strips.windows(2) {
                assert!((w[1].y0_m - w[0].y1_m).abs() < 1e-12, "{angle}: {w:?}");
            }
            assert!((strips[MAX_STRIPS - 1].y1_m - p.specimen.height_m).abs() < 1e-12);
            // The band: about the mean plane, as high as the teeth plus the margin.
            let band = strips[TRANSITION_STRIPS + 1];
            let profile = JointProfile::new(&p.specimen).unwrap();
            let e = 0.5 * convert::length_m(profile.primary_height)
                + convert::length_m(profile.secondary_height);
            let mid = 0.5 * p.specimen.height_m;
            assert!((band.y1_m - mid - (e + 0.004)).abs() < 1e-9, "{angle}");
            assert!((mid - band.y0_m - (e + 0.004)).abs() < 1e-9, "{angle}");
            assert_eq!(band.radius_factor, p.specimen.band_radius_factor);
            // The transition: monotone between the two factors, each side.
            let (fb, fc) = (p.specimen.band_radius_factor, p.specimen.radius_factor);
            for w in strips[..=TRANSITION_STRIPS + 1].windows(2) {
                assert!(w[1].radius_factor < w[0].radius_factor, "{angle}");
            }
            for s in strips {
                assert!(s.radius_factor >= fb && s.radius_factor <= fc);
            }
            assert_eq!(g.factor_range(), (fb, fc));
        }
    }

    #[test]
    fn every_strip_has_the_porosity_of_the_specimen() {
        let p = graded(45.0);
        let g = Grading::new(&p).unwrap();
        let (a, b) = (p.material.radius_min_m, p.material.radius_max_m);
        for s in g.strips() {
            let mean_area =
                core::f64::consts::PI * (a * a + a * b + b * b) * s.radius_factor * s.radius_factor
                    / 3.0;
            let solid = s.count as f64 * mean_area / (p.specimen.width_m * (s.y1_m - s.y0_m));
            // Rounding to whole discs: within one disc of the strip's share.
            let one_disc = mean_area / (p.specimen.width_m * (s.y1_m - s.y0_m));
            assert!(
                (solid - (1.0 - p.specimen.porosity)).abs() <= one_disc,
                "{s:?}: solid {solid}"
            );
        }
        // The band costs discs: more than the uniform coarse specimen, fewer than a
        // uniform one at the band's size.
        let mut coarse = p;
        coarse.specimen.band_radius_factor = 0.0;
        let mut fine = coarse;
        fine.specimen.radius_factor = p.specimen.band_radius_factor;
        let n = |q: &RunParams| Grading::new(q).unwrap().particle_count();
        assert!(
            n(&coarse) < n(&p) && n(&p) < n(&fine),
            "{} {} {}",
            n(&coarse),
            n(&p),
            n(&fine)
        );
    }
}
