//! The report of the paper job (`paper.json`): Table 2's cases and the rows of the
//! direct and cyclic tests against them.

use rockjoint_core::protocol::failure_mode::FailureMode;
use rockjoint_run::series;

/// The bundled Table 2 (data/paper_table2.csv).
const TABLE2: &str = include_str!("../../../data/paper_table2.csv");

/// One case of Table 2 with its measured mean.
#[derive(Clone, Debug)]
pub struct Case {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub measured_mpa: f64,
    pub specimens: usize,
    pub paper_mode: FailureMode,
}

/// The cases of the bundled Table 2, in file order.
pub fn table2_cases() -> Vec<Case> {
    let mut cases: Vec<Case> = Vec::new();
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(TABLE2.as_bytes());
    for record in reader.records().flatten() {
        let num = |k: usize| record.get(k).and_then(|s| s.trim().parse::<f64>().ok());
        let (Some(angle), Some(sigma), Some(peak)) = (num(1), num(2), num(5)) else {
            continue;
        };
        let Some(mode) = record.get(7).and_then(FailureMode::from_paper) else {
            continue;
        };
        match cases
            .iter_mut()
            .find(|c| c.angle_deg == angle && c.normal_stress_mpa == sigma)
        {
            Some(c) => {
                c.measured_mpa += peak;
                c.specimens += 1;
            }
            None => cases.push(Case {
                angle_deg: angle,
                normal_stress_mpa: sigma,
                measured_mpa: peak,
                specimens: 1,
                paper_mode: mode,
            }),
        }
    }
    for c in &mut cases {
        c.measured_mpa /= c.specimens as f64;
    }
    cases
}

/// A direct case's row of the report. With several packings, `peak_mpa`, `error_pct` and
/// `failure_mode` (classified from the mean largest dilation) are over all of them; the
/// other fields are the first packing's, the specimen of the cyclic series.
#[derive(serde::Serialize, Clone, Debug)]
pub struct DirectRow {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub peak_mpa: f64,
    pub measured_mpa: f64,
    pub error_pct: f64,
    /// Packings the peak is the mean of, their standard deviation (0 for one) and range.
    pub packings: usize,
    pub peak_sd_mpa: f64,
    pub peak_min_mpa: f64,
    pub peak_max_mpa: f64,
    pub residual_mpa: f64,
    pub failure_mode: String,
    pub paper_mode: String,
    pub climbing_index: Option<f64>,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    pub cracks_subordinate: u64,
    pub cracks_primary: u64,
    pub cracks_bulk: u64,
    pub state_hash: String,
    /// `complete` or `failed: <why>`.
    pub status: String,
    /// Seconds of one thread the direct test took (varies by run: not in the rows' JSON).
    #[serde(skip)]
    pub cost_s: f64,
    /// Largest dilation (m), what the failure mode is classified from.
    #[serde(skip)]
    pub max_dilation_m: f64,
}

/// One packing's direct test of a case (`direct_packings.csv`).
#[derive(serde::Serialize, Clone, Debug)]
pub struct PackingRow {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub seed: u64,
    pub peak_mpa: f64,
    pub error_pct: f64,
    pub failure_mode: String,
    pub climbing_index: Option<f64>,
    pub state_hash: String,
    pub status: String,
}

/// Where the job's time went, in seconds of one thread (the profile of the job).
#[derive(serde::Serialize, Clone, Debug, Default)]
pub struct JobCost {
    pub direct_s: f64,
    /// Consolidation and cycles of the series' chains.
    pub cycling_s: f64,
    /// The monotonic shear of every post-cycling copy.
    pub monotonic_after_cycling_s: f64,
    pub wall_s: f64,
}

/// A cyclic run's row of the report.
#[derive(serde::Serialize, Clone, Debug)]
pub struct CyclicRow {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub amplitude: f64,
    pub cycles: u32,
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    /// Cracks made during the cycles alone.
    pub cycling_cracks: u64,
    pub state_hash: String,
    pub status: String,
    /// Seconds of one thread this member took (not part of the results: varies by run).
    #[serde(skip)]
    pub cost: series::Cost,
}

/// `paper.json`.
#[derive(serde::Serialize, Debug)]
pub struct Report {
    pub resolution: String,
    pub particles: u32,
    pub direct: Vec<DirectRow>,
    /// Every packing's direct test, by case then seed.
    pub direct_packings: Vec<PackingRow>,
    pub cyclic: Vec<CyclicRow>,
    pub elapsed_s: f64,
    pub cost: JobCost,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_table2_has_the_three_cases_with_their_means() {
        let cases = table2_cases();
        assert_eq!(cases.len(), 3);
        let expect = [
            (15.0, 1.0, 1.086, FailureMode::Climbing),
            (30.0, 2.0, 3.968, FailureMode::ClimbingGnawing),
            (45.0, 4.0, 5.160, FailureMode::Gnawing),
        ];
        for (c, (a, s, m, mode)) in cases.iter().zip(expect) {
            assert_eq!((c.angle_deg, c.normal_stress_mpa, c.specimens), (a, s, 5));
            assert!(
                (c.measured_mpa - m).abs() < 1e-3,
                "{} vs {m}",
                c.measured_mpa
            );
            assert_eq!(c.paper_mode, mode);
        }
    }
}
