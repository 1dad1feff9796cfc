//! Crack statistics: what a bond broke under, as fractions of its strengths, and the
//! angle of each crack's plane (the rose diagram of the paper's Fig. 17).

use rockjoint_core::contact::BreakKind;
use rockjoint_core::cracks::{BreakLoads, CrackEvent};

/// `tensile` or `shear`: the `kind` column of `cracks.csv`.
pub fn kind_name(k: BreakKind) -> &'static str {
    match k {
        BreakKind::Tensile => "tensile",
        BreakKind::Shear => "shear",
    }
}

/// A crack's loads as fractions of its bond's strengths: `[-F_n, beta |M| 3/R] / (sigma_c A)`
/// and `|F_s| / (tau_c A)` (infinite for a zero capacity).
pub fn load_ratios(l: &BreakLoads) -> [f64; 3] {
    let ratio = |load: i64, capacity: i64| {
        if capacity > 0 {
            load as f64 / capacity as f64
        } else {
            f64::INFINITY
        }
    };
    [
        ratio(l.pull, l.tensile_capacity),
        ratio(l.bending, l.tensile_capacity),
        ratio(l.shear, l.shear_capacity),
    ]
}

/// Angle of a crack's plane from the horizontal (the shear direction), counter-clockwise,
/// in `[0, 180)` degrees. The plane is perpendicular to the bond axis.
pub fn crack_angle_deg(e: &CrackEvent) -> f64 {
    let a = (f64::atan2(e.normal[0] as f64, -(e.normal[1] as f64)).to_degrees() + 360.0) % 180.0;
    // `% 180` of a value just below 360 can round to 180 itself.
    if a >= 180.0 {
        0.0
    } else {
        a
    }
}

/// Crack counts `[tensile, shear]` by plane angle ([`crack_angle_deg`]) in bins of
/// `180 / bins` degrees, the data of a rose diagram (the paper's Fig. 17).
pub fn rose_bins(cracks: &[CrackEvent], bins: usize) -> Vec<[u64; 2]> {
    let mut counts = vec![[0u64; 2]; bins.max(1)];
    let width = 180.0 / counts.len() as f64;
    for e in cracks {
        let bin = ((crack_angle_deg(e) / width) as usize).min(counts.len() - 1);
        counts[bin][usize::from(e.kind == BreakKind::Shear)] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A crack whose plane lies at `angle_deg` from the horizontal.
    fn crack_at(angle_deg: f64, kind: BreakKind) -> CrackEvent {
        let unit = rockjoint_core::units::UNIT_ONE as f64;
        let (s, c) = angle_deg.to_radians().sin_cos();
        CrackEvent {
            // The bond axis is the plane's normal: plane (c, s) = (-n_y, n_x).
            normal: [(s * unit).round() as i64, (-c * unit).round() as i64],
            kind,
            ..CrackEvent::default()
        }
    }

    #[test]
    fn load_ratios_are_fractions_of_the_bond_strengths() {
        let loads = BreakLoads {
            pull: 500,
            bending: 1000,
            shear: 250,
            tensile_capacity: 1000,
            shear_capacity: 500,
        };
        assert_eq!(load_ratios(&loads), [0.5, 1.0, 0.5]);
        let none = BreakLoads::default();
        assert!(load_ratios(&none).iter().all(|r| r.is_infinite()));
    }

    #[test]
    fn cracks_are_binned_by_the_angle_of_their_plane() {
        for a in [0.0, 30.0, 95.0, 179.0] {
            let e = crack_at(a, BreakKind::Tensile);
            assert!((crack_angle_deg(&e) - a).abs() < 1e-6, "{a}");
        }
        let cracks = [
            crack_at(31.0, BreakKind::Tensile),
            crack_at(39.0, BreakKind::Shear),
            crack_at(175.0, BreakKind::Shear),
            // The same plane as 0 deg, from the other side of the bond.
            crack_at(180.0, BreakKind::Tensile),
        ];
        let bins = rose_bins(&cracks, 18);
        assert_eq!(bins.len(), 18);
        assert_eq!(bins[3], [1, 1]);
        assert_eq!(bins[17], [0, 1]);
        assert_eq!(bins[0], [1, 0]);
        assert_eq!(bins.iter().map(|b| b[0] + b[1]).sum::<u64>(), 4);
    }
}
