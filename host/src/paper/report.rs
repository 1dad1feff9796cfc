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

/// `paper.json`.
#[derive(serde::Serialize, Debug)]
pub struct Report {
    pub resolution: String,
    /// The cyclic protocol: `smooth` or `instant` reversal, A of the `specimen`'s or the
    /// `lab`'s peak.
    pub reversal: String,
    pub amplitude_of: String,
    pub particles: u32,
    pub direct: Vec<DirectRow>,
    /// Every packing's direct test, by case then seed.
    pub direct_packings: Vec<PackingRow>,
    pub cyclic: Vec<CyclicRow>,
    pub elapsed_s: f64,
    pub cost: JobCost,
}
