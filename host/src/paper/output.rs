//! What the paper job writes and prints: the tables on stdout, `direct.csv`,
//! `cyclic.csv`, `paper.json`, the SVG figures, and every run's curve and crack map.

use super::failed_mark;
use super::report::{CyclicMean, Report};
use super::{RunFile, PAPER_AMPLITUDE};
use crate::io::output::OutputDir;
use crate::io::plot::{self, Panel, Series};
use plotters::style::RGBColor;

pub(super) fn print_tables(r: &Report) {
    println!(
        "Direct shear ({} resolution, {} particles), simulated vs measured (Table 2 mean):",
        r.resolution, r.particles
    );
    println!(
        "{:>5} {:>6} {:>9} {:>9} {:>8} {:>17} {:>17}",
        "i_w", "sigma", "peak", "measured", "error", "mode", "paper mode"
    );
    for d in &r.direct {
        println!(
            "{:>5} {:>6} {:>9.3} {:>9.3} {:>7.1}% {:>17} {:>17}{}{}",
            d.angle_deg,
            d.normal_stress_mpa,
            d.peak_mpa,
            d.measured_mpa,
            d.error_pct,
            d.failure_mode,
            d.paper_mode,
            if d.packings > 1 {
                format!(
                    "  mean of {} packings, sd {:.3}, {:.3}-{:.3}",
                    d.packings, d.peak_sd_mpa, d.peak_min_mpa, d.peak_max_mpa
                )
            } else {
                String::new()
            },
            failed_mark(&d.status)
        );
    }
    if !r.cyclic.is_empty() {
        println!(
            "Pre-peak cyclic shear, A = {PAPER_AMPLITUDE} of the {} peak, {} reversal: \
             strength after N cycles, cracks at the end of cycling:",
            r.amplitude_of, r.reversal
        );
        println!(
            "{:>5} {:>6} {:>5} {:>5} {:>9} {:>9} {:>8} {:>8}",
            "i_w", "sigma", "seed", "N", "peak", "residual", "tensile", "shear"
        );
        for c in &r.cyclic {
            println!(
                "{:>5} {:>6} {:>5} {:>5} {:>9.3} {:>9.3} {:>8} {:>8}{}",
                c.angle_deg,
                c.normal_stress_mpa,
                c.seed,
                c.cycles,
                c.peak_mpa,
                c.residual_mpa,
                c.cycling_tensile,
                c.cycling_shear,
                failed_mark(&c.status)
            );
        }
        if r.cyclic_means.iter().any(|m| m.packings > 1) {
            println!(
                "Over the packings (mean, sd): cracks at the end of cycling and strength after:"
            );
            println!(
                "{:>5} {:>6} {:>5} {:>3} {:>15} {:>9} {:>9} {:>7} {:>7} {:>15} {:>9}",
                "i_w",
                "sigma",
                "N",
                "k",
                "cracks",
                "tensile",
                "shear",
                "subord",
                "primary",
                "peak",
                "residual"
            );
            for m in &r.cyclic_means {
                println!(
                    "{:>5} {:>6} {:>5} {:>3} {:>8.1} ({:>4.1}) {:>9.1} {:>9.1} {:>7.1} {:>7.1} {:>7.3} ({:.3}) {:>9.3}",
                    m.angle_deg,
                    m.normal_stress_mpa,
                    m.cycles,
                    m.packings,
                    m.cycling_cracks,
                    m.cycling_cracks_sd,
                    m.cycling_tensile,
                    m.cycling_shear,
                    m.cycling_subordinate,
                    m.cycling_primary,
                    m.peak_mpa,
                    m.peak_sd_mpa,
                    m.residual_mpa
                );
            }
        }
    }
    let c = &r.cost;
    println!(
        "{:.1} s ({:.0} s of one thread: direct tests {:.0}, cycling {:.0}, monotonic after cycling {:.0})",
        r.elapsed_s,
        c.direct_s + c.cycling_s + c.monotonic_after_cycling_s,
        c.direct_s,
        c.cycling_s,
        c.monotonic_after_cycling_s
    );
}

pub(super) fn write(out: &OutputDir, r: &Report, files: &[RunFile]) -> anyhow::Result<()> {
    out.create()?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for d in &r.direct {
        w.serialize(d)?;
    }
    out.write("direct.csv", &w.into_inner()?)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for d in &r.direct_packings {
        w.serialize(d)?;
    }
    out.write("direct_packings.csv", &w.into_inner()?)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for c in &r.cyclic {
        w.serialize(c)?;
    }
    out.write("cyclic.csv", &w.into_inner()?)?;
    if !r.cyclic_means.is_empty() {
        let mut w = csv::Writer::from_writer(Vec::new());
        for m in &r.cyclic_means {
            w.serialize(m)?;
        }
        out.write("cyclic_means.csv", &w.into_inner()?)?;
    }
    let mut json = serde_json::to_string_pretty(r)?;
    json.push('\n');
    out.write("paper.json", json.as_bytes())?;
    std::fs::create_dir_all(out.path().join("runs"))?;
    for f in files {
        let runs = out.path().join("runs");
        crate::io::output::write_atomic(&runs.join(format!("{}.csv", f.name)), &f.curve)?;
        if !f.cracks_svg.is_empty() {
            crate::io::output::write_atomic(
                &runs.join(format!("{}-cracks.svg", f.name)),
                f.cracks_svg.as_bytes(),
            )?;
        }
    }
    out.write("direct.svg", direct_svg(r)?.as_bytes())?;
    if !r.cyclic.is_empty() {
        out.write("cyclic.svg", cyclic_svg(r)?.as_bytes())?;
    }
    Ok(())
}

const COLORS: [RGBColor; 3] = [
    RGBColor(200, 40, 40),
    RGBColor(30, 90, 200),
    RGBColor(40, 150, 60),
];

fn direct_svg(r: &Report) -> anyhow::Result<String> {
    let sim: Vec<(f64, f64)> = r.direct.iter().map(|d| (d.angle_deg, d.peak_mpa)).collect();
    let meas: Vec<(f64, f64)> = r
        .direct
        .iter()
        .map(|d| (d.angle_deg, d.measured_mpa))
        .collect();
    plot::stacked(
        "Direct peak shear strength: DEM vs Table 2 (15/1, 30/2, 45/4 deg/MPa)",
        "primary asperity angle (deg)",
        &[Panel {
            y_label: "peak shear strength (MPa)",
            series: vec![
                Series {
                    label: "DEM",
                    points: &sim,
                    color: COLORS[0],
                },
                Series {
                    label: "measured (mean)",
                    points: &meas,
                    color: COLORS[1],
                },
            ],
        }],
    )
}

fn cyclic_svg(r: &Report) -> anyhow::Result<String> {
    let labels: Vec<String> = r
        .direct
        .iter()
        .map(|d| format!("{} deg / {} MPa", d.angle_deg, d.normal_stress_mpa))
        .collect();
    // The mean over the packings at each N.
    let series = |f: &dyn Fn(&CyclicMean) -> f64| -> Vec<Vec<(f64, f64)>> {
        r.direct
            .iter()
            .map(|d| {
                r.cyclic_means
                    .iter()
                    .filter(|c| {
                        c.angle_deg == d.angle_deg && c.normal_stress_mpa == d.normal_stress_mpa
                    })
                    .map(|c| (c.cycles as f64, f(c)))
                    .collect()
            })
            .collect()
    };
    let peaks = series(&|c| c.peak_mpa);
    let residuals = series(&|c| c.residual_mpa);
    fn panel<'a>(y_label: &'a str, data: &'a [Vec<(f64, f64)>], labels: &'a [String]) -> Panel<'a> {
        Panel {
            y_label,
            series: data
                .iter()
                .zip(labels)
                .zip(COLORS)
                .map(|((points, label), color)| Series {
                    label: label.as_str(),
                    points,
                    color,
                })
                .collect(),
        }
    }
    plot::stacked(
        "Strength after N pre-peak cycles (A = 50 %)",
        "cycles N",
        &[
            panel("peak after cycling (MPa)", &peaks, &labels),
            panel("residual (MPa)", &residuals, &labels),
        ],
    )
}
