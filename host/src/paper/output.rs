//! What the paper job writes and prints: the tables on stdout, `direct.csv`,
//! `cyclic.csv`, `paper.json`, the SVG figures, and every run's curve and crack map.

use super::failed_mark;
use super::report::{CyclicMean, DirectRow, PackingRow, Report};
use super::{RunFile, LAB_PEAK_CYCLES, PAPER_AMPLITUDE};
use crate::io::output::OutputDir;
use crate::io::plot::{self, CyclePanel, CycleSeries};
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
            "Pre-peak cyclic shear at {} m/s, A = {PAPER_AMPLITUDE} of the {} peak, {} reversal: \
             strength after N cycles (N = 0: the direct test at that velocity), cracks at the \
             end of cycling:",
            r.series_velocity_m_s, r.amplitude_of, r.reversal
        );
        println!(
            "{:>5} {:>6} {:>5} {:>5} {:>9} {:>9} {:>8} {:>8}",
            "i_w", "sigma", "seed", "N", "peak", "residual", "tensile", "shear"
        );
        for c in &r.cyclic {
            let first_of_case = r
                .cyclic
                .iter()
                .find(|o| (o.angle_deg, o.normal_stress_mpa) == (c.angle_deg, c.normal_stress_mpa))
                .is_some_and(|o| std::ptr::eq(o, c));
            let of_case = r.series_direct.iter().filter(|d| {
                (d.angle_deg, d.normal_stress_mpa) == (c.angle_deg, c.normal_stress_mpa)
            });
            for d in of_case.filter(|_| first_of_case) {
                println!(
                    "{:>5} {:>6} {:>5} {:>5} {:>9.3} {:>9.3} {:>8} {:>8}{}",
                    d.angle_deg,
                    d.normal_stress_mpa,
                    d.seed,
                    0,
                    d.peak_mpa,
                    d.residual_mpa,
                    "-",
                    "-",
                    failed_mark(&d.status)
                );
            }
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
    if !r.lab_trend.is_empty() {
        println!("The lab's trend (Fig. 7: the peak rises to its maximum at N*, then falls below the direct peak):");
        println!(
            "{:>5} {:>6} {:>8} {:>8} {:>9} {:>9} {:>12} {:>11}",
            "i_w", "sigma", "lab N*", "DEM N*", "direct", "max", "last (N)", "reproduced"
        );
        for t in &r.lab_trend {
            println!(
                "{:>5} {:>6} {:>8} {:>8} {:>9.3} {:>9.3} {:>6.3} ({:>3}) {:>11}",
                t.angle_deg,
                t.normal_stress_mpa,
                t.lab_peak_cycles,
                t.max_peak_cycles,
                t.direct_peak_mpa,
                t.max_peak_mpa,
                t.last_peak_mpa,
                t.last_cycles,
                match (t.reproduced, t.rises, t.falls) {
                    (true, _, _) => "yes",
                    (false, true, false) => "no: no fall",
                    (false, false, true) => "no: no rise",
                    (false, true, true) => "no: max last",
                    (false, false, false) => "no: flat",
                }
            );
        }
    }
    if let Some(rom) = &r.rom {
        println!(
            "ROM fitted to the job's runs (runs.csv -> rom.json): {}, RMSE {:.3} MPa over {} points",
            rom.model, rom.rmse_mpa, rom.points
        );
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

pub(super) fn write(
    out: &OutputDir,
    r: &Report,
    files: &[RunFile],
    runs_csv: &[u8],
    rom_json: Option<&str>,
) -> anyhow::Result<()> {
    out.create()?;
    out.write("runs.csv", runs_csv)?;
    if let Some(rom) = rom_json {
        out.write("rom.json", format!("{rom}\n").as_bytes())?;
    }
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

/// Each Table 2 case in its own panel: the lab's specimens and their mean with the paper's
/// mode, the DEM's packings and their mean with its spread, its error against the lab mean
/// and the mode of the mean dilation.
fn direct_svg(r: &Report) -> anyhow::Result<String> {
    // The band a calibrated DEM's mean is asked to fall in (docs/calibration.md).
    const LAB_TOLERANCE: f64 = 0.10;
    let lab = crate::table2::table2_cases();
    let is = |a: f64, s: f64, d: &DirectRow| a == d.angle_deg && s == d.normal_stress_mpa;
    let packings: Vec<Vec<f64>> = r
        .direct
        .iter()
        .map(|d| {
            r.direct_packings
                .iter()
                .filter(|p| is(p.angle_deg, p.normal_stress_mpa, d) && p.status == "complete")
                .map(|p| p.peak_mpa)
                .collect()
        })
        .collect();
    let specimens: Vec<Vec<f64>> = r
        .direct
        .iter()
        .map(|d| {
            lab.iter()
                .find(|c| is(c.angle_deg, c.normal_stress_mpa, d))
                .map(|c| c.specimen_peaks_mpa.clone())
                .unwrap_or_default()
        })
        .collect();
    let panels: Vec<plot::CasePanel> = r
        .direct
        .iter()
        .zip(packings.iter().zip(&specimens))
        .map(|(d, (dem, lab))| plot::CasePanel {
            title: format!("{} deg / {} MPa", d.angle_deg, d.normal_stress_mpa),
            band: Some((
                (1.0 - LAB_TOLERANCE) * d.measured_mpa,
                (1.0 + LAB_TOLERANCE) * d.measured_mpa,
            )),
            columns: vec![
                plot::CaseColumn {
                    label: "lab (Table 2)",
                    values: lab,
                    mean: Some(d.measured_mpa),
                    notes: vec![
                        format!("mean {:.2} MPa", d.measured_mpa),
                        format!("{} specimens", lab.len()),
                        d.paper_mode.clone(),
                    ],
                    color: COLORS[1],
                },
                plot::CaseColumn {
                    label: "DEM",
                    values: dem,
                    mean: Some(d.peak_mpa),
                    notes: vec![
                        format!("mean {:.2} ({:+.0} %)", d.peak_mpa, d.error_pct),
                        match dem.len() {
                            1 => "1 packing".to_string(),
                            n => format!("{n} packings, sd {:.2}", d.peak_sd_mpa),
                        },
                        d.failure_mode.clone(),
                    ],
                    color: COLORS[0],
                },
            ],
        })
        .collect();
    plot::cases(
        "Direct peak shear strength: the DEM's packings against Table 2's specimens \
         (shaded: lab mean +-10 %)",
        "peak shear strength (MPa)",
        &panels,
    )
}

/// The cyclic series against N: peak and residual after cycling (the direct test at
/// N = 0, both the mean over the packings that ran the series, with their standard
/// deviation), and the cracks at the end of cycling; the lab's N* marked on each case.
fn cyclic_svg(r: &Report) -> anyhow::Result<String> {
    let cases: Vec<(f64, f64)> = r
        .direct
        .iter()
        .map(|d| (d.angle_deg, d.normal_stress_mpa))
        .collect();
    let is = |(a, s): (f64, f64), angle: f64, stress: f64| a == angle && s == stress;
    let labels: Vec<String> = cases
        .iter()
        .map(|&(a, s)| {
            let lab = LAB_PEAK_CYCLES.iter().find(|l| is((a, s), l.0, l.1));
            match lab {
                Some(l) => format!("{a} deg / {s} MPa (lab: highest peak at N* = {})", l.2),
                None => format!("{a} deg / {s} MPa"),
            }
        })
        .collect();
    // The direct tests of the packings that ran the series, at the series' velocity.
    let direct = |case: (f64, f64), f: &dyn Fn(&PackingRow) -> f64| -> Option<(u32, f64, f64)> {
        let v: Vec<f64> = r
            .series_direct
            .iter()
            .filter(|d| is(case, d.angle_deg, d.normal_stress_mpa))
            .filter(|d| d.status == "complete")
            .map(f)
            .collect();
        (!v.is_empty()).then(|| {
            let (m, sd) = super::report::mean_sd(&v);
            (0, m, sd)
        })
    };
    type Points = Vec<Vec<(u32, f64, f64)>>;
    let series = |f: &dyn Fn(&CyclicMean) -> (f64, f64),
                  at_zero: &dyn Fn((f64, f64)) -> Option<(u32, f64, f64)>|
     -> Points {
        cases
            .iter()
            .map(|&case| {
                at_zero(case)
                    .into_iter()
                    .chain(
                        r.cyclic_means
                            .iter()
                            .filter(|c| is(case, c.angle_deg, c.normal_stress_mpa))
                            .map(|c| {
                                let (m, sd) = f(c);
                                (c.cycles, m, sd)
                            }),
                    )
                    .collect()
            })
            .collect()
    };
    let peaks = series(&|c| (c.peak_mpa, c.peak_sd_mpa), &|case| {
        direct(case, &|d| d.peak_mpa)
    });
    let residuals = series(&|c| (c.residual_mpa, c.residual_sd_mpa), &|case| {
        direct(case, &|d| d.residual_mpa)
    });
    let cracks = series(&|c| (c.cycling_cracks, c.cycling_cracks_sd), &|_| None);
    let marks: Vec<Option<u32>> = cases
        .iter()
        .map(|&case| {
            LAB_PEAK_CYCLES
                .iter()
                .find(|l| is(case, l.0, l.1))
                .map(|l| l.2)
        })
        .collect();
    fn make<'a>(
        data: &'a [Vec<(u32, f64, f64)>],
        labels: &'a [String],
        marks: &[Option<u32>],
    ) -> Vec<CycleSeries<'a>> {
        data.iter()
            .zip(labels)
            .zip(COLORS)
            .zip(marks)
            .map(|(((points, label), color), &mark)| CycleSeries {
                label: label.as_str(),
                points,
                color,
                mark,
            })
            .collect()
    }
    plot::cycle_series(
        &format!(
            "After N pre-peak cycles (A = {:.0} % of the {} peak, {} reversal)",
            100.0 * PAPER_AMPLITUDE,
            r.amplitude_of,
            r.reversal
        ),
        &[
            CyclePanel {
                y_label: "peak after cycling (MPa)",
                series: make(&peaks, &labels, &marks),
                count: false,
            },
            CyclePanel {
                y_label: "residual (MPa)",
                series: make(&residuals, &labels, &marks),
                count: false,
            },
            CyclePanel {
                y_label: "cracks at the end of cycling",
                series: make(&cracks, &labels, &marks),
                count: true,
            },
        ],
    )
}
