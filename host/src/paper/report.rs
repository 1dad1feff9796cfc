//! The report of the paper job (`paper.json`): Table 2's cases and the rows of the
//! direct and cyclic tests against them.

pub use crate::table2::{table2_cases, Case};
use rockjoint_run::series;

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
    /// Seconds of one thread the direct test took, with the series' own direct test of the
    /// packing where it ran one (varies by run: not in the rows' JSON).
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
    pub residual_mpa: f64,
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
    /// The packing.
    pub seed: u64,
    pub amplitude: f64,
    /// The direct peak A is a fraction of (the specimen's or Table 2's, `amplitude_of`).
    pub reference_peak_mpa: f64,
    pub cycles: u32,
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    /// Cracks at the end of the post-cycling run.
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    /// Cracks at the end of cycling (consolidation's included: the paper's Figs. 11-13),
    /// all, then by kind and by region (subordinate, primary asperities; the rest is
    /// bulk).
    pub cycling_cracks: u64,
    pub cycling_tensile: u64,
    pub cycling_shear: u64,
    pub cycling_subordinate: u64,
    pub cycling_primary: u64,
    /// Dilation when cycling ended, and the largest of the post-cycling run (mm).
    pub dilation_after_cycling_mm: f64,
    pub max_dilation_mm: f64,
    pub state_hash: String,
    pub status: String,
    /// Seconds of one thread this member took (not part of the results: varies by run).
    #[serde(skip)]
    pub cost: series::Cost,
}

/// A case's cyclic results at one count `N`, over the packings that ran the series: the
/// mean and sample standard deviation (0 for one packing) of each quantity.
#[derive(serde::Serialize, Clone, Debug)]
pub struct CyclicMean {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub cycles: u32,
    /// Packings that completed this count.
    pub packings: usize,
    pub peak_mpa: f64,
    pub peak_sd_mpa: f64,
    pub residual_mpa: f64,
    pub residual_sd_mpa: f64,
    pub cycling_cracks: f64,
    pub cycling_cracks_sd: f64,
    pub cycling_tensile: f64,
    pub cycling_shear: f64,
    pub cycling_subordinate: f64,
    pub cycling_primary: f64,
    pub dilation_after_cycling_mm: f64,
    pub max_dilation_mm: f64,
}

/// Mean and sample standard deviation.
pub(super) fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = match v.len() {
        0 | 1 => 0.0,
        _ => (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt(),
    };
    (mean, sd)
}

/// The rows' means per case and count (rows sorted by case, then count), over the
/// complete ones.
pub fn cyclic_means(rows: &[CyclicRow]) -> Vec<CyclicMean> {
    let mut out: Vec<CyclicMean> = Vec::new();
    let mut i = 0;
    while i < rows.len() {
        let key = |r: &CyclicRow| (r.angle_deg, r.normal_stress_mpa, r.cycles);
        let j = i + rows[i..]
            .iter()
            .take_while(|r| key(r) == key(&rows[i]))
            .count();
        let group: Vec<&CyclicRow> = rows[i..j]
            .iter()
            .filter(|r| r.status == "complete")
            .collect();
        if !group.is_empty() {
            let of = |f: &dyn Fn(&CyclicRow) -> f64| {
                mean_sd(&group.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            let (peak, peak_sd) = of(&|r| r.peak_mpa);
            let (residual, residual_sd) = of(&|r| r.residual_mpa);
            let (cracks, cracks_sd) = of(&|r| r.cycling_cracks as f64);
            out.push(CyclicMean {
                angle_deg: rows[i].angle_deg,
                normal_stress_mpa: rows[i].normal_stress_mpa,
                cycles: rows[i].cycles,
                packings: group.len(),
                peak_mpa: peak,
                peak_sd_mpa: peak_sd,
                residual_mpa: residual,
                residual_sd_mpa: residual_sd,
                cycling_cracks: cracks,
                cycling_cracks_sd: cracks_sd,
                cycling_tensile: of(&|r| r.cycling_tensile as f64).0,
                cycling_shear: of(&|r| r.cycling_shear as f64).0,
                cycling_subordinate: of(&|r| r.cycling_subordinate as f64).0,
                cycling_primary: of(&|r| r.cycling_primary as f64).0,
                dilation_after_cycling_mm: of(&|r| r.dilation_after_cycling_mm).0,
                max_dilation_mm: of(&|r| r.max_dilation_mm).0,
            });
        }
        i = j;
    }
    out
}

/// One case's series against the lab's trend (`paper.json` `lab_trend`).
#[derive(serde::Serialize, Clone, Debug, PartialEq)]
pub struct TrendRow {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    /// The lab's count of the highest peak after cycling (Fig. 7).
    pub lab_peak_cycles: u32,
    /// Packings of the series.
    pub packings: usize,
    /// Mean direct peak of those packings, and the highest mean peak after cycling with
    /// its count (the DEM's N*).
    pub direct_peak_mpa: f64,
    pub max_peak_mpa: f64,
    pub max_peak_cycles: u32,
    /// The series' last count and its mean peak.
    pub last_cycles: u32,
    pub last_peak_mpa: f64,
    pub rises: bool,
    pub falls: bool,
    pub reproduced: bool,
}

/// The ROM of the job's runs (`paper.json` `rom`).
#[derive(serde::Serialize, Clone, Debug, PartialEq)]
pub struct RomSummary {
    /// `baseline` plus the effects forward selection chose.
    pub model: String,
    pub rmse_mpa: f64,
    /// Data points fitted (peak and residual of every run).
    pub points: usize,
}

/// `paper.json`.
#[derive(serde::Serialize, Debug)]
pub struct Report {
    pub resolution: String,
    /// The cyclic protocol: `smooth` or `instant` reversal, A of the `specimen`'s or the
    /// `lab`'s peak.
    pub reversal: String,
    pub amplitude_of: String,
    /// Shear velocity of the cyclic series (m/s); the direct tests' is the job's.
    pub series_velocity_m_s: f64,
    pub particles: u32,
    pub direct: Vec<DirectRow>,
    /// Every packing's direct test, by case then seed.
    pub direct_packings: Vec<PackingRow>,
    /// The direct test of each packing that ran the series, at the series' velocity (the
    /// same as its `direct_packings` row when the velocities are equal), by case then seed:
    /// the reference of the series' amplitude (`amplitude_of = specimen`), of its trend and
    /// of `cyclic.svg`.
    pub series_direct: Vec<PackingRow>,
    pub cyclic: Vec<CyclicRow>,
    /// `cyclic` over its packings, per case and count.
    pub cyclic_means: Vec<CyclicMean>,
    /// Each case's series against the lab's trend (`surrogate::lab_trends`).
    pub lab_trend: Vec<TrendRow>,
    /// The ROM fitted from the job's runs (`rom.json`); none without a cyclic series.
    pub rom: Option<RomSummary>,
    pub elapsed_s: f64,
    pub cost: JobCost,
}
