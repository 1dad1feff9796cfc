//! The SVG figures of a run: shear stress and dilation against shear displacement, the
//! map of where the bonds broke over the joint profile, and the rose of crack-plane angles
//! (the paper's Figs. 11-17).

use crate::io::output::OutputDir;
use crate::io::plot::{self, Panel, Series};
use plotters::style::RGBColor;
use rockjoint_core::contact::BreakKind;
use rockjoint_core::cracks::CrackEvent;
use rockjoint_core::geometry::JointProfile;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::protocol::observe::mm;
use rockjoint_run::results::cracks::rose_bins;
use rockjoint_run::results::stress_curve;

/// SVG map of `cracks` over the specimen and its joint profile (positions where each
/// bond broke, so cracks of the upper block sit where it had been shifted to).
pub fn cracks_svg(cracks: &[CrackEvent], p: &RunParams, title: &str) -> anyhow::Result<String> {
    let s = &p.specimen;
    let marks: Vec<plot::CrackMark> = cracks
        .iter()
        .map(|e| {
            let unit = rockjoint_core::units::UNIT_ONE as f64;
            let n = (e.normal[0] as f64 / unit, e.normal[1] as f64 / unit);
            plot::CrackMark {
                at_mm: (mm(e.pos[0]), mm(e.pos[1])),
                // The crack plane is perpendicular to the bond axis.
                along: (-n.1, n.0),
                shear: e.kind == BreakKind::Shear,
            }
        })
        .collect();
    let line = profile_polyline_mm(s)?;
    plot::crack_map(title, (s.width_m * 1e3, s.height_m * 1e3), &line, &marks)
}

/// Writes `<name>.svg` (the crack map) and `<name>-rose.svg` (their plane angles in 10 deg
/// bins, the paper's Fig. 17) of `cracks`.
pub fn write_crack_plots(
    out: &OutputDir,
    name: &str,
    cracks: &[CrackEvent],
    p: &RunParams,
    title: &str,
) -> anyhow::Result<()> {
    out.write(
        &format!("{name}.svg"),
        cracks_svg(cracks, p, title)?.as_bytes(),
    )?;
    let rose = plot::rose(&format!("{title}: plane angles"), &rose_bins(cracks, 18))?;
    out.write(&format!("{name}-rose.svg"), rose.as_bytes())?;
    Ok(())
}

/// The joint profile across the specimen's width, as `(x, y)` in mm.
fn profile_polyline_mm(
    s: &rockjoint_core::params::SpecimenParams,
) -> anyhow::Result<Vec<(f64, f64)>> {
    let profile = JointProfile::new(s).map_err(|e| anyhow::anyhow!("joint profile: {e}"))?;
    let (width_mm, period_mm) = (s.width_m * 1e3, mm(profile.period()));
    let mut line = vec![];
    // One period repeated across the width (each period's first vertex is the last one of
    // the period before), up to the first vertex past the width (the chart clips it).
    // Vertical and overhanging faces (i_w + i_s >= 90 deg) keep their vertices.
    'periods: for k in 0..(width_mm / period_mm).ceil() as usize {
        for v in profile.vertices().iter().skip(usize::from(k > 0)) {
            let x = mm(v[0]) + k as f64 * period_mm;
            line.push((x, mm(v[1])));
            if x > width_mm + 1e-9 {
                break 'periods;
            }
        }
    }
    Ok(line)
}

/// SVG of shear stress and dilation against shear displacement.
pub fn curve_svg(curve: &[CurvePoint], p: &RunParams, title: &str) -> anyhow::Result<String> {
    let tau = stress_curve(curve.iter(), p);
    let dil: Vec<(f64, f64)> = curve
        .iter()
        .map(|c| (mm(c.shear_disp), mm(c.normal_disp)))
        .collect();
    plot::stacked(
        title,
        "shear displacement (mm)",
        &[
            Panel {
                y_label: "shear stress (MPa)",
                series: vec![Series {
                    label: "DEM",
                    points: &tau,
                    color: RGBColor(200, 40, 40),
                }],
            },
            Panel {
                y_label: "dilation (mm)",
                series: vec![Series {
                    label: "DEM",
                    points: &dil,
                    color: RGBColor(30, 90, 200),
                }],
            },
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polyline(angle_deg: f64) -> Vec<(f64, f64)> {
        let mut p = RunParams::default();
        p.specimen.angle_deg = angle_deg;
        profile_polyline_mm(&p.specimen).expect("Table 1's profiles")
    }

    #[test]
    fn the_drawn_profile_spans_the_width_with_every_tooth() {
        let width_mm = RunParams::default().specimen.width_m * 1e3;
        for angle in [15.0, 30.0, 45.0] {
            let line = polyline(angle);
            assert_eq!(line[0].0, 0.0, "{angle} deg");
            assert!(
                (line[line.len() - 1].0 - width_mm).abs() < 1e-6,
                "{angle} deg"
            );
            // Four periods of 2 slopes x 5 secondary teeth x 2 faces, no repeated vertex.
            assert_eq!(line.len(), 4 * 20 + 1, "{angle} deg");
            assert!(line.windows(2).all(|w| w[0] != w[1]), "{angle} deg");
        }
        // At 45 deg the secondary teeth (i_s = 45) stand on the slope as a staircase:
        // vertical faces, which must be drawn as such.
        let vertical = polyline(45.0)
            .windows(2)
            .filter(|w| (w[0].0 - w[1].0).abs() < 1e-6)
            .count();
        assert_eq!(vertical, 4 * 10, "one vertical face per secondary tooth");
    }
}
