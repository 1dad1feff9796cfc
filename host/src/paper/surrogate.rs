//! What the paper job concludes from its cyclic series: the lab's trend per case (section
//! 3.2, Fig. 7: the peak after N cycles rises to a maximum at N*, then falls below the
//! direct peak), reproduced or not, and the ROM fitted from its own runs.
//!
//! **The trend.** Per case, over the packings that ran the series: `D` the mean direct peak
//! of those packings at the series' velocity (`Report::series_direct`), `P(N)` the mean
//! peak after N cycles. The series *rises* when `max_N P(N) - D` exceeds its margin, and
//! *falls* when `D - P(N_last)` exceeds its own:
//! the larger of the standard error of the difference (`sqrt(sd_D^2 / k + sd_N^2 / k)` over
//! `k` packings) and [`HISTORY_MARGIN`] of `D`, the moves a run's history alone makes. The
//! case is *reproduced* when it rises, falls, and is highest at a count before the last.
//! The DEM's `N*` is the count of its highest mean peak, beside the lab's.
//!
//! **The ROM.** `runs.csv` holds every complete run of the job in the measurement format
//! (each packing's direct test as `cycles = 0`, each post-cycling run with its amplitude and
//! count; a packing that ran the series gives its direct test at the series' velocity, so
//! that its rows share one rate); `rom.json` is the ROM `rockjoint fit --runs runs.csv`
//! gives (forward selection by `diagnose`), with its RMSE over those runs.

use super::report::{mean_sd, PackingRow, Report, RomSummary, TrendRow};
use super::LAB_PEAK_CYCLES;
use crate::fit::fit_table;
use crate::InputError;
use rockjoint_run::measurements::{residual_strength_mpa, Table};
use rockjoint_run::rom_fit::Fitted;
use std::path::Path;

/// Smallest move of a peak that counts, as a fraction of the direct peak: a specimen's
/// peak moves by 1.7-3.1 % with the shear rate alone (halved, five packings:
/// docs/calibration.md "Shear rate"), so with one packing (no scatter to judge by) a
/// smaller difference is not a trend.
pub const HISTORY_MARGIN: f64 = 0.03;

/// The trend of every case with a series (cases in table order).
pub fn lab_trends(r: &Report) -> Vec<TrendRow> {
    let mut rows = Vec::new();
    for &(angle, sigma, lab_n) in &LAB_PEAK_CYCLES {
        let series: Vec<_> = r
            .cyclic_means
            .iter()
            .filter(|m| m.angle_deg == angle && m.normal_stress_mpa == sigma)
            .collect();
        let (Some(first), Some(last)) = (series.first(), series.last()) else {
            continue;
        };
        let directs: Vec<f64> = r
            .series_direct
            .iter()
            .filter(|d| d.angle_deg == angle && d.normal_stress_mpa == sigma)
            .filter(|d| d.status == "complete")
            .map(|d| d.peak_mpa)
            .collect();
        if directs.is_empty() {
            continue;
        }
        let (direct, direct_sd) = mean_sd(&directs);
        let k = first.packings.max(1) as f64;
        let margin =
            |sd: f64| (((direct_sd * direct_sd + sd * sd) / k).sqrt()).max(HISTORY_MARGIN * direct);
        let best = series
            .iter()
            .copied()
            .fold(*first, |b, m| if m.peak_mpa > b.peak_mpa { m } else { b });
        let rises = best.peak_mpa - direct > margin(best.peak_sd_mpa);
        let falls = direct - last.peak_mpa > margin(last.peak_sd_mpa);
        rows.push(TrendRow {
            angle_deg: angle,
            normal_stress_mpa: sigma,
            lab_peak_cycles: lab_n,
            packings: first.packings,
            direct_peak_mpa: direct,
            max_peak_mpa: best.peak_mpa,
            max_peak_cycles: best.cycles,
            last_cycles: last.cycles,
            last_peak_mpa: last.peak_mpa,
            rises,
            falls,
            reproduced: rises && falls && best.cycles < last.cycles,
        });
    }
    rows
}

/// `runs.csv`: every complete run of the job in the measurement format.
pub fn runs_table(r: &Report) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let extra = ["residual_mpa", "specimen"];
    w.write_record(rockjoint_run::measurements::REQUIRED.iter().chain(&extra))?;
    let mut n = 0;
    let mut row = |w: &mut csv::Writer<Vec<u8>>, cells: [String; 7]| {
        n += 1;
        let mut record = vec![format!("P{n:04}")];
        record.extend(cells);
        w.write_record(&record)
    };
    let of_series = |d: &PackingRow| {
        r.series_direct.iter().find(|s| {
            (s.angle_deg, s.normal_stress_mpa, s.seed) == (d.angle_deg, d.normal_stress_mpa, d.seed)
        })
    };
    let directs = r.direct_packings.iter().map(|d| of_series(d).unwrap_or(d));
    for d in directs.filter(|d| d.status == "complete") {
        row(
            &mut w,
            [
                format!("{}", d.angle_deg),
                format!("{}", d.normal_stress_mpa),
                "0".into(),
                "0".into(),
                format!("{:.6}", d.peak_mpa),
                format!("{:.6}", residual_strength_mpa(d.residual_mpa)),
                format!("seed {}", d.seed),
            ],
        )?;
    }
    for c in r.cyclic.iter().filter(|c| c.status == "complete") {
        row(
            &mut w,
            [
                format!("{}", c.angle_deg),
                format!("{}", c.normal_stress_mpa),
                format!("{}", c.amplitude),
                c.cycles.to_string(),
                format!("{:.6}", c.peak_mpa),
                format!("{:.6}", residual_strength_mpa(c.residual_mpa)),
                format!("seed {}", c.seed),
            ],
        )?;
    }
    Ok(w.into_inner()?)
}

/// Fits the ROM to `runs.csv`'s bytes.
pub fn fit_rom(runs_csv: &[u8]) -> Result<(Fitted, RomSummary), InputError> {
    let table = Table::parse(Path::new("runs.csv"), runs_csv)?;
    let fitted = fit_table(&table, None)?;
    let summary = RomSummary {
        model: rockjoint_run::rom_model::describe(&fitted.rom.spec),
        rmse_mpa: fitted.rmse_mpa,
        points: fitted.points,
    };
    Ok((fitted, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::report::{cyclic_means, CyclicRow, JobCost, PackingRow};

    fn packing(seed: u64, peak: f64) -> PackingRow {
        PackingRow {
            angle_deg: 30.0,
            normal_stress_mpa: 2.0,
            seed,
            peak_mpa: peak,
            residual_mpa: 1.5,
            error_pct: 0.0,
            failure_mode: String::new(),
            climbing_index: None,
            state_hash: String::new(),
            status: "complete".into(),
        }
    }

    fn cyclic(seed: u64, cycles: u32, peak: f64) -> CyclicRow {
        CyclicRow {
            angle_deg: 30.0,
            normal_stress_mpa: 2.0,
            seed,
            amplitude: 0.5,
            reference_peak_mpa: 3.0,
            cycles,
            peak_mpa: peak,
            residual_mpa: 1.4,
            cracks_tensile: 0,
            cracks_shear: 0,
            cycling_cracks: 0,
            cycling_tensile: 0,
            cycling_shear: 0,
            cycling_subordinate: 0,
            cycling_primary: 0,
            dilation_after_cycling_mm: 0.0,
            max_dilation_mm: 0.0,
            state_hash: String::new(),
            status: "complete".into(),
            cost: Default::default(),
        }
    }

    /// A job's report; the packings with a series have it at the job's velocity (their
    /// series' direct test is their direct test).
    fn report(directs: Vec<PackingRow>, cyclic: Vec<CyclicRow>) -> Report {
        let series_direct = directs
            .iter()
            .filter(|d| cyclic.iter().any(|c| c.seed == d.seed))
            .cloned()
            .collect();
        Report {
            resolution: "coarse".into(),
            reversal: "smooth".into(),
            amplitude_of: "specimen".into(),
            series_velocity_m_s: 0.2,
            particles: 0,
            direct: Vec::new(),
            direct_packings: directs,
            series_direct,
            cyclic_means: cyclic_means(&cyclic),
            cyclic,
            lab_trend: Vec::new(),
            rom: None,
            elapsed_s: 0.0,
            cost: JobCost::default(),
        }
    }

    #[test]
    fn a_rise_to_a_maximum_then_a_fall_below_the_direct_peak_is_the_labs_trend() {
        // Two packings, direct 3.0 and 3.2; the series rises to N = 50, then falls.
        let r = report(
            vec![packing(1, 3.0), packing(2, 3.2), packing(3, 9.0)],
            vec![
                cyclic(1, 20, 3.2),
                cyclic(2, 20, 3.4),
                cyclic(1, 50, 3.5),
                cyclic(2, 50, 3.6),
                cyclic(1, 500, 2.6),
                cyclic(2, 500, 2.8),
            ],
        );
        let t = &lab_trends(&r)[0];
        assert_eq!((t.lab_peak_cycles, t.packings), (50, 2));
        assert!(
            (t.direct_peak_mpa - 3.1).abs() < 1e-12,
            "seed 3 ran no series"
        );
        assert_eq!((t.max_peak_cycles, t.last_cycles), (50, 500));
        assert!(t.rises && t.falls && t.reproduced, "{t:?}");

        // Flat within the packing scatter: neither.
        let r = report(
            vec![packing(1, 3.0), packing(2, 3.4)],
            vec![
                cyclic(1, 20, 3.1),
                cyclic(2, 20, 3.4),
                cyclic(1, 500, 2.9),
                cyclic(2, 500, 3.4),
            ],
        );
        let t = &lab_trends(&r)[0];
        assert!(!t.rises && !t.falls && !t.reproduced, "{t:?}");

        // Only falling (highest at the first count, below the direct peak): not the trend.
        let r = report(
            vec![packing(1, 3.0)],
            vec![cyclic(1, 20, 2.9), cyclic(1, 500, 2.5)],
        );
        let t = &lab_trends(&r)[0];
        assert!(!t.rises && t.falls && !t.reproduced, "{t:?}");

        // One packing: moves within the history margin (3 % of 3.0 MPa) do not count.
        let r = report(
            vec![packing(1, 3.0)],
            vec![cyclic(1, 20, 3.08), cyclic(1, 500, 2.92)],
        );
        let t = &lab_trends(&r)[0];
        assert!(!t.rises && !t.falls, "{t:?}");
        let r = report(
            vec![packing(1, 3.0)],
            vec![cyclic(1, 20, 3.1), cyclic(1, 500, 2.8)],
        );
        assert!(lab_trends(&r)[0].reproduced);
    }

    #[test]
    fn the_runs_table_is_a_measurement_table_of_every_complete_run() {
        let mut failed = cyclic(1, 50, 0.0);
        failed.status = "failed: x".into();
        let r = report(vec![packing(1, 3.0)], vec![cyclic(1, 20, 3.2), failed]);
        let bytes = runs_table(&r).unwrap();
        let t = Table::parse(Path::new("runs.csv"), &bytes).unwrap();
        assert_eq!(t.rows.len(), 2, "{}", String::from_utf8_lossy(&bytes));
        assert!(
            String::from_utf8_lossy(&bytes).contains("P0002,30,2,0.5,20,3.200000,1.400000,seed 1")
        );
    }

    #[test]
    fn a_series_at_its_own_velocity_is_judged_and_fitted_against_its_own_direct_test() {
        // Seed 1's direct test (Table 2's velocity) peaks at 3.5, its series' direct test
        // (the series' velocity) at 3.0; the series stays at 3.0: flat, not a fall.
        let mut r = report(
            vec![packing(1, 3.5), packing(2, 3.3)],
            vec![cyclic(1, 20, 3.0), cyclic(1, 500, 3.0)],
        );
        r.series_velocity_m_s = 0.1;
        r.series_direct = vec![packing(1, 3.0)];
        let t = &lab_trends(&r)[0];
        assert!((t.direct_peak_mpa - 3.0).abs() < 1e-12, "{t:?}");
        assert!(!t.falls && !t.rises, "{t:?}");
        let text = String::from_utf8(runs_table(&r).unwrap()).unwrap();
        assert!(text.contains("P0001,30,2,0,0,3.000000"), "{text}");
        assert!(text.contains("P0002,30,2,0,0,3.300000"), "{text}");
        assert!(!text.contains("3.500000"), "{text}");
    }
}
