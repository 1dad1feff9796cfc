//! The two-order triangular joint profile (paper section 2, Fig. 1).
//!
//! Primary teeth (waviness): triangular, wavelength `lambda_w` (40 mm), base angle `i_w`,
//! height `h_p = (lambda_w / 2) tan(i_w)`, mean plane at mid-height, a trough at x = 0.
//! Each primary slope carries `n_s` (5) equal secondary teeth (unevenness) of base angle
//! `i_s` (45 deg) measured from that slope: base `L_s = (lambda_w/2) / cos(i_w) / n_s`,
//! height `h_s = (L_s/2) tan(i_s)`, apex offset along the slope's upward normal. With
//! `i_w = 0` the joint is planar (there are no slopes to carry secondary teeth).
//!
//! The profile is stored as one period of a polyline in length units and repeated
//! periodically. The side of a point is found by counting crossings of a vertical ray
//! upwards (robust to the overhanging secondary faces that appear for `i_w + i_s > 90`);
//! the local normal of the smooth joint is the normal of the nearest segment, pointing from
//! the lower block into the upper one (paper eq. 6).
//!
//! Vertices and normals are computed once in floating point (libm, fixed order) and then
//! rounded to integers; every query is integer arithmetic, so it is the same on every target.

use crate::error::Error;
use crate::params::SpecimenParams;
use crate::units::{convert, isqrt_u128, UNIT_SHIFT};
use heapless::Vec;

/// Most vertices one period can have: 2 slopes x (2 x 20 secondary teeth) + 1.
pub const MAX_VERTICES: usize = 2 * 2 * 20 + 1;

/// One period of the joint profile, in length units.
#[derive(Clone, Debug, PartialEq)]
pub struct JointProfile {
    vertices: Vec<[i64; 2], MAX_VERTICES>,
    /// Upward unit normal of segment k (from vertex k to k+1), in unit-vector scale.
    normals: Vec<[i64; 2], MAX_VERTICES>,
    period: i64,
    /// Primary tooth height `h_p` (length units).
    pub primary_height: i64,
    /// Secondary tooth height `h_s` (length units; 0 for a plain sawtooth).
    pub secondary_height: i64,
    /// Mean plane height (length units).
    pub mean_y: i64,
}

use crate::units::convert::length_param as len;

impl JointProfile {
    /// Builds the profile of a specimen.
    pub fn new(s: &SpecimenParams) -> Result<Self, Error> {
        let deg = core::f64::consts::PI / 180.0;
        let lambda = s.wavelength_m;
        let iw = s.angle_deg * deg;
        let y0 = 0.5 * s.height_m;
        let hp = if s.angle_deg > 0.0 {
            0.5 * lambda * libm::tan(iw)
        } else {
            0.0
        };
        let mut pts: Vec<[f64; 2], MAX_VERTICES> = Vec::new();
        let push = |pts: &mut Vec<[f64; 2], MAX_VERTICES>, p: [f64; 2]| {
            pts.push(p).map_err(|_| Error::CapacityExceeded {
                what: "joint profile vertices",
                capacity: MAX_VERTICES,
                needed: MAX_VERTICES + 1,
            })
        };
        let n_s = if s.angle_deg > 0.0 {
            s.secondary_teeth
        } else {
            0
        };
        let mut hs = 0.0;
        if s.angle_deg == 0.0 {
            push(&mut pts, [0.0, y0])?;
            push(&mut pts, [lambda, y0])?;
        } else {
            let trough0 = [0.0, y0 - 0.5 * hp];
            let crest = [0.5 * lambda, y0 + 0.5 * hp];
            let trough1 = [lambda, y0 - 0.5 * hp];
            push(&mut pts, trough0)?;
            for (a, b) in [(trough0, crest), (crest, trough1)] {
                let dx = b[0] - a[0];
                let dy = b[1] - a[1];
                let l = libm::sqrt(dx * dx + dy * dy);
                // Upward (left-of-travel) normal of the primary slope.
                let nrm = [-dy / l, dx / l];
                if n_s > 0 {
                    let base = 1.0 / n_s as f64;
                    hs = 0.5 * (l * base) * libm::tan(s.secondary_angle_deg * deg);
                    for k in 0..n_s {
                        let mid = (k as f64 + 0.5) * base;
                        let apex = [a[0] + dx * mid + nrm[0] * hs, a[1] + dy * mid + nrm[1] * hs];
                        let end = (k + 1) as f64 * base;
                        push(&mut pts, apex)?;
                        push(&mut pts, [a[0] + dx * end, a[1] + dy * end])?;
                    }
                } else {
                    push(&mut pts, b)?;
                }
            }
        }
        let mut vertices = Vec::new();
        let mut normals = Vec::new();
        for p in &pts {
            // Capacities are equal to `pts`'s, so these pushes cannot fail.
            let _ = vertices.push([
                len(p[0], "specimen.wavelength_m")?,
                len(p[1], "specimen.height_m")?,
            ]);
        }
        for w in pts.windows(2) {
            let dx = w[1][0] - w[0][0];
            let dy = w[1][1] - w[0][1];
            let l = libm::sqrt(dx * dx + dy * dy);
            let n = [
                convert::unit(-dy / l).unwrap_or(0),
                convert::unit(dx / l).unwrap_or(0),
            ];
            let _ = normals.push(n);
        }
        Ok(JointProfile {
            vertices,
            normals,
            period: len(lambda, "specimen.wavelength_m")?,
            primary_height: len(hp, "specimen.angle_deg")?,
            secondary_height: len(hs, "specimen.secondary_angle_deg")?,
            mean_y: len(y0, "specimen.height_m")?,
        })
    }

    /// Number of segments in one period.
    pub fn segments(&self) -> usize {
        self.vertices.len().saturating_sub(1)
    }

    /// The vertices of one period (length units), for plotting.
    pub fn vertices(&self) -> &[[i64; 2]] {
        &self.vertices
    }

    /// The profile period (length units).
    pub fn period(&self) -> i64 {
        self.period
    }

    fn reduce(&self, x: i64) -> (i64, i64) {
        let k = x.div_euclid(self.period);
        (x - k * self.period, k * self.period)
    }

    /// True when the point lies above the profile (in the upper block).
    pub fn is_upper(&self, p: [i64; 2]) -> bool {
        let (px, _) = self.reduce(p[0]);
        let py = p[1];
        let mut crossings = 0u32;
        for shift in [-self.period, 0, self.period] {
            for w in self.vertices.windows(2) {
                let (ax, ay) = (w[0][0] + shift, w[0][1]);
                let (bx, by) = (w[1][0] + shift, w[1][1]);
                let spans = (ax <= px && px < bx) || (bx <= px && px < ax);
                if !spans {
                    continue;
                }
                let y = ay as i128 + ((px - ax) as i128 * (by - ay) as i128) / (bx - ax) as i128;
                if y > py as i128 {
                    crossings += 1;
                }
            }
        }
        // An odd number of profile crossings above the point: the point is below it.
        crossings.is_multiple_of(2)
    }

    /// The foot of the perpendicular from `p` on the nearest segment: squared distance,
    /// segment index, the period shift of that segment and the foot point.
    fn foot(&self, p: [i64; 2]) -> Option<(u128, usize, i64, [i128; 2])> {
        let (px, base) = self.reduce(p[0]);
        let py = p[1];
        let mut best: Option<(u128, usize, i64, [i128; 2])> = None;
        for shift in [-self.period, 0, self.period] {
            for (k, w) in self.vertices.windows(2).enumerate() {
                let (ax, ay) = ((w[0][0] + shift) as i128, w[0][1] as i128);
                let (bx, by) = ((w[1][0] + shift) as i128, w[1][1] as i128);
                let (ex, ey) = (bx - ax, by - ay);
                let (qx, qy) = (px as i128 - ax, py as i128 - ay);
                let den = ex * ex + ey * ey;
                let num = qx * ex + qy * ey;
                // Foot of the perpendicular, with the segment parameter in 2^-30 steps
                // (keeps every product inside i128).
                let den_s = den >> 30;
                let (fx, fy) = if num <= 0 || den_s == 0 {
                    (ax, ay)
                } else if num >= den {
                    (bx, by)
                } else {
                    let t = (num / den_s).min(1 << 30);
                    (ax + ((ex * t) >> 30), ay + ((ey * t) >> 30))
                };
                let (dx, dy) = (px as i128 - fx, py as i128 - fy);
                let d2 = (dx * dx + dy * dy) as u128;
                if best.is_none_or(|(b, ..)| d2 < b) {
                    best = Some((d2, k, shift + base, [fx + base as i128, fy]));
                }
            }
        }
        best
    }

    /// Distance from the point to the profile (length units) and the upward unit normal
    /// of the nearest segment (unit-vector scale).
    pub fn nearest(&self, p: [i64; 2]) -> (i64, [i64; 2]) {
        match self.foot(p) {
            Some((d2, k, ..)) => (isqrt_u128(d2) as i64, self.normals[k]),
            // A profile always has at least one segment (two vertices are pushed above).
            None => (0, [0, 1 << UNIT_SHIFT]),
        }
    }

    /// The point reached from `from` on segment `k` (shifted by `shift`) by walking
    /// `distance` along the profile, forwards or backwards, across period boundaries.
    fn walk(
        &self,
        mut k: usize,
        mut shift: i64,
        from: [i128; 2],
        distance: i128,
        forward: bool,
    ) -> [i128; 2] {
        let n = self.segments();
        let vertex = |k: usize, shift: i64| -> [i128; 2] {
            let v = self.vertices[k];
            [(v[0] + shift) as i128, v[1] as i128]
        };
        let (mut at, mut left) = (from, distance);
        // At most a few periods: the window is a few particle radii, a period 40 mm.
        for _ in 0..4 * n.max(1) {
            let to = if forward {
                vertex(k + 1, shift)
            } else {
                vertex(k, shift)
            };
            let (ex, ey) = (to[0] - at[0], to[1] - at[1]);
            let len = isqrt_u128((ex * ex + ey * ey) as u128) as i128;
            if len >= left {
                return if len == 0 {
                    at
                } else {
                    [at[0] + ex * left / len, at[1] + ey * left / len]
                };
            }
            left -= len;
            at = to;
            if forward {
                k += 1;
                if k == n {
                    k = 0;
                    shift += self.period;
                }
            } else if k == 0 {
                k = n - 1;
                shift -= self.period;
            } else {
                k -= 1;
            }
        }
        at
    }

    /// Upward unit normal (unit-vector scale) of the profile averaged over `half_width`
    /// (length units) of its length on either side of the point nearest to `p`: the
    /// normal of the chord between the two ends of that stretch, which is the
    /// length-weighted mean of the segment normals. `half_width = 0` is [`Self::nearest`]'s
    /// normal.
    pub fn mean_normal(&self, p: [i64; 2], half_width: i64) -> [i64; 2] {
        let Some((_, k, shift, foot)) = self.foot(p) else {
            return [0, 1 << UNIT_SHIFT];
        };
        if half_width <= 0 {
            return self.normals[k];
        }
        let ahead = self.walk(k, shift, foot, half_width as i128, true);
        let behind = self.walk(k, shift, foot, half_width as i128, false);
        let (cx, cy) = (ahead[0] - behind[0], ahead[1] - behind[1]);
        let len = isqrt_u128((cx * cx + cy * cy) as u128) as i128;
        if len == 0 {
            return self.normals[k];
        }
        // The chord runs in +x along the profile; its upward normal is (-c_y, c_x).
        [
            ((-cy << UNIT_SHIFT) / len) as i64,
            ((cx << UNIT_SHIFT) / len) as i64,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::convert::{length, length_m};

    fn spec(angle: f64, teeth: u32) -> SpecimenParams {
        SpecimenParams {
            angle_deg: angle,
            secondary_teeth: teeth,
            ..SpecimenParams::default()
        }
    }

    fn p(x_mm: f64, y_mm: f64) -> [i64; 2] {
        [length(x_mm * 1e-3).unwrap(), length(y_mm * 1e-3).unwrap()]
    }

    #[test]
    fn heights_follow_the_geometry() {
        let prof = JointProfile::new(&spec(30.0, 5)).unwrap();
        let hp = length_m(prof.primary_height);
        assert!((hp - 0.020 * libm::tan(30f64.to_radians())).abs() < 1e-12);
        let ls = 0.020 / libm::cos(30f64.to_radians()) / 5.0;
        assert!((length_m(prof.secondary_height) - ls / 2.0).abs() < 1e-12);
        assert_eq!(prof.segments(), 20);
    }

    #[test]
    fn sides_of_a_sawtooth() {
        let prof = JointProfile::new(&spec(45.0, 0)).unwrap();
        // Trough at x = 0 (y = 60 - 10 mm), crest at x = 20 mm (y = 70 mm).
        assert!(prof.is_upper(p(0.0, 51.0)));
        assert!(!prof.is_upper(p(0.0, 49.0)));
        assert!(prof.is_upper(p(20.0, 70.5)));
        assert!(!prof.is_upper(p(20.0, 69.5)));
        assert!(!prof.is_upper(p(60.0, 69.5)), "periodic");
        assert!(prof.is_upper(p(-20.0, 70.5)), "periodic to the left");
        let (d, n) = prof.nearest(p(10.0, 60.0 + 1.0));
        // Point 1 mm above the 45 deg slope at its midpoint: distance 1/sqrt2 mm.
        assert!((length_m(d) - 1e-3 / libm::sqrt(2.0)).abs() < 1e-9);
        assert!(n[0] < 0 && n[1] > 0, "upward normal of a rising slope");
    }

    #[test]
    fn mean_normal_averages_the_teeth_out_over_a_tooth_and_keeps_them_over_a_point() {
        let (teeth, plain) = (
            JointProfile::new(&spec(30.0, 5)).unwrap(),
            JointProfile::new(&spec(30.0, 0)).unwrap(),
        );
        let angle = |n: [i64; 2]| libm::atan2(-(n[0] as f64), n[1] as f64).to_degrees();
        let ls_mm = 20.0 / libm::cos(30f64.to_radians()) / 5.0;
        // Points along the rising slope (23.1 mm long), 0.2 mm above it, a tooth away
        // from its ends.
        for i in 0..14 {
            let s_mm = 5.0 + i as f64;
            let (c, sn) = (libm::cos(30f64.to_radians()), libm::sin(30f64.to_radians()));
            let trough_mm = 60.0 - 10.0 * libm::tan(30f64.to_radians());
            let at = p(s_mm * c - 0.2 * sn, trough_mm + s_mm * sn + 0.2 * c);
            // No window: the tooth face (30 +- 45 deg), as `nearest`.
            assert_eq!(teeth.mean_normal(at, 0), teeth.nearest(at).1);
            // A window of one whole tooth (the window is measured along the profile: half
            // a tooth's two 45 deg faces, L_s / sqrt 2): the chord spans one tooth period,
            // so the primary slope's 30 deg comes back.
            let w = length(ls_mm / libm::sqrt(2.0) * 1e-3).unwrap();
            let a = angle(teeth.mean_normal(at, w));
            assert!((a - 30.0).abs() < 0.5, "at {s_mm} mm: {a} deg");
            // On a plain sawtooth any window inside the slope is the slope.
            assert!((angle(plain.mean_normal(at, w)) - 30.0).abs() < 1e-6);
        }
        // Across the crest of the plain sawtooth a wide window gives a level plane.
        let crest = p(20.0, 60.0 + 10.0 * libm::tan(30f64.to_radians()) + 0.1);
        let n = plain.mean_normal(crest, length(2e-3).unwrap());
        assert!(angle(n).abs() < 0.5, "{}", angle(n));
        // And periodically: the same plane one period further (40 mm).
        let far = [crest[0] + plain.period(), crest[1]];
        assert_eq!(plain.mean_normal(far, length(2e-3).unwrap()), n);
    }

    #[test]
    fn overhanging_secondary_faces_keep_sides_consistent() {
        // i_w = 60: secondary faces at 105 deg overhang. Points well above / below stay so.
        let prof = JointProfile::new(&spec(60.0, 5)).unwrap();
        for x in 0..160 {
            let x = x as f64;
            assert!(prof.is_upper(p(x, 60.0 + 40.0)), "x={x}");
            assert!(!prof.is_upper(p(x, 60.0 - 40.0)), "x={x}");
        }
    }

    #[test]
    fn planar_joint() {
        let prof = JointProfile::new(&spec(0.0, 5)).unwrap();
        assert_eq!(prof.segments(), 1);
        assert!(prof.is_upper(p(33.0, 60.001)));
        assert!(!prof.is_upper(p(33.0, 59.999)));
        let (_, n) = prof.nearest(p(5.0, 61.0));
        assert_eq!(n, [0, 1 << UNIT_SHIFT]);
    }
}
