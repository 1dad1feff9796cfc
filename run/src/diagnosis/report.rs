//! The diagnosis report: the fields of `rockjoint diagnose --json`, the same for a ROM
//! (the diagnosis module's `report_full`) and for the DEM (`dem_model::search`).

use crate::measurements::Table;
use serde::Serialize;

/// One value a search of a DEM micro-effect's parameter tried.
#[derive(Clone, Debug, Serialize)]
pub struct Tried {
    pub value: f64,
    pub label: String,
    /// `None` when a simulation failed at this value.
    pub rmse_mpa: Option<f64>,
}

#[derive(Serialize)]
pub struct ModelOut {
    pub effects: Vec<String>,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    pub aicc: f64,
    pub description: String,
}

#[derive(Serialize)]
pub struct CandidateOut {
    pub effect: String,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    pub delta_ic: f64,
    pub significant: bool,
    /// Rank by cross-validated RMSE (1 = best); the list itself is ordered by AICc.
    pub cv_rank: usize,
    pub mechanism: String,
    /// The strengths the effect acts on (`peak`, `residual`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub acts_on: Vec<String>,
    /// The parameter fitted by search (DEM micro-effects only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fitted: Option<FittedOut>,
}

/// A DEM micro-effect's parameter as its search fitted it.
#[derive(Serialize, Clone, Debug)]
pub struct FittedOut {
    /// The config key.
    pub param: String,
    pub unit: String,
    pub value: f64,
    /// The value as the config spells it (a number, or a distribution's name).
    pub label: String,
    /// Every value tried, in order of value.
    pub tried: Vec<Tried>,
}

#[derive(Serialize, Clone)]
pub struct VerdictOut {
    pub kind: String,
    /// The missing effect (the first of `effects` when several are missing together).
    pub effect: Option<String>,
    /// Every effect the verdict names as missing, to be added together (one, or a pair
    /// or triple that only together explain the misfit); empty when none.
    pub effects: Vec<String>,
    pub covariate: Option<String>,
    /// The verdict in words.
    pub explanation: String,
    /// The strength the verdict is about (`peak`, `residual`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// The rule that decided (`noise_floor`, `column_term`, `effect`, `combination`,
    /// `trend`, `small_gain`, `nothing_significant`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
    /// An explanation the table cannot tell from the named one, and where to test.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rival: Option<RivalOut>,
    /// For weak evidence: the rows (in all) at which tests like these would settle it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rows_to_settle: Option<usize>,
}

/// A test condition.
#[derive(Serialize, Clone, Copy, Debug)]
pub struct ConditionOut {
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub amplitude: f64,
    pub cycles: f64,
}

/// An explanation within the decision margin of the named one.
#[derive(Serialize, Clone, Debug)]
pub struct RivalOut {
    pub effects: Vec<String>,
    /// Its AICc on the quantity against the model.
    pub delta_ic: f64,
    /// What it was compared with (the named explanation's, or its greedy path's).
    pub against_delta_ic: f64,
    /// The condition of the table's ranges where the two differ most.
    pub test_condition: Option<ConditionOut>,
    /// The strength each predicts there (MPa).
    pub named_mpa: Option<f64>,
    pub rival_mpa: Option<f64>,
    /// Their difference there in units of the measurements' scatter.
    pub scatters: Option<f64>,
    /// The condition column along which the difference changes most.
    pub column: Option<String>,
}

/// The noise-floor test of one quantity.
#[derive(Serialize)]
pub struct NoiseOut {
    /// `given` (--noise-pct), `replicates`, `reference` (the over-flexible reference
    /// fit) or `unavailable` (too few rows for one).
    pub source: String,
    /// Scatter, % of the strength (null when unavailable).
    pub scatter_pct: Option<f64>,
    /// The model's root-mean-square relative residual, %.
    pub misfit_pct: f64,
    /// `chi_square` (given or replicate scatter) or `lack_of_fit_f` (the reference).
    pub test: String,
    /// The test's statistic (null when unavailable).
    pub statistic: Option<f64>,
    /// Degrees of freedom: the model's residuals' (chi-square) or the F test's pair.
    pub dof: Vec<usize>,
    /// Null when unavailable.
    pub p_value: Option<f64>,
    /// The misfit is consistent with the scatter (p >= 0.01).
    pub at_floor: bool,
    /// The reference fit: the effects and column terms it holds, and its parameters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceOut>,
}

impl NoiseOut {
    /// The floor test `f` as reported, with the reference fit behind it if any.
    pub fn of(
        f: &rockjoint_core::diagnose::noise::FloorTest,
        reference: Option<ReferenceOut>,
    ) -> NoiseOut {
        use rockjoint_core::diagnose::noise::FloorKind;
        let finite = |v: f64| Some(v).filter(|v| v.is_finite());
        NoiseOut {
            source: f.scatter.source.as_str().into(),
            scatter_pct: finite(100.0 * f.scatter.relative_sd),
            misfit_pct: 100.0 * f.relative_rmse,
            test: match f.kind {
                FloorKind::ChiSquare => "chi_square",
                FloorKind::LackOfFit { .. } => "lack_of_fit_f",
            }
            .into(),
            statistic: finite(f.statistic),
            dof: match f.kind {
                FloorKind::ChiSquare => vec![f.dof],
                FloorKind::LackOfFit {
                    dof_numerator,
                    dof_denominator,
                } => vec![dof_numerator, dof_denominator],
            },
            p_value: finite(f.p_value),
            at_floor: f.at_floor,
            reference,
        }
    }
}

/// The over-flexible reference fit behind a floor.
#[derive(Serialize)]
pub struct ReferenceOut {
    pub effects: Vec<String>,
    pub columns: Vec<String>,
    pub params: usize,
    /// Additions left out for want of rows.
    pub left_out: usize,
}

/// A set of effects tried together on one quantity.
#[derive(Serialize)]
pub struct CombinationOut {
    pub effects: Vec<String>,
    pub rmse_mpa: f64,
    /// Null when not cross-validated: the set already fails the AICc or error-cut test.
    pub cv_rmse_mpa: Option<f64>,
    /// AICc over the quantity's points minus the model's.
    pub delta_ic: f64,
    pub significant: bool,
}

/// An effect as tried on one quantity.
#[derive(Serialize)]
pub struct QuantityCandidateOut {
    pub effect: String,
    /// The effect acts on this strength (else it is never credited for it).
    pub acts_on_quantity: bool,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    /// AICc over this quantity's points minus the model's.
    pub delta_ic: f64,
    pub significant: bool,
}

/// One strength judged.
#[derive(Serialize)]
pub struct QuantityOut {
    pub quantity: String,
    /// What the judged fit used.
    pub fitted_on: String,
    /// The effects named for the peak, added before the residual is judged.
    pub added_effects: Vec<String>,
    pub points: usize,
    pub rmse_mpa: f64,
    pub cv_rmse_mpa: f64,
    pub noise: NoiseOut,
    pub candidates: Vec<QuantityCandidateOut>,
    /// Sets of effects tried together, best first.
    pub combinations: Vec<CombinationOut>,
    pub verdict: VerdictOut,
}

/// A column the model does not read, fitted as a factor on one strength.
#[derive(Serialize)]
pub struct ColumnTermOut {
    pub column: String,
    pub quantity: String,
    pub rmse_mpa: f64,
    /// Null when not cross-validated: the term already fails the AICc or error-cut test.
    pub cv_rmse_mpa: Option<f64>,
    /// AICc over the quantity's points minus the model's.
    pub delta_ic: f64,
    /// `levels`, `linear` or `log-linear`.
    pub form: String,
    /// The fitted factor in words.
    pub size: String,
    pub significant: bool,
}

#[derive(Serialize)]
pub struct TrendOut {
    pub covariate: String,
    pub in_model: bool,
    pub slope_mpa_per_unit: f64,
    pub p_value: f64,
}

#[derive(Serialize)]
pub struct Report {
    pub data_file: String,
    pub rows: usize,
    /// Pooled standard deviation of repeated tests (same conditions), when the table has
    /// repeats: the error no model can go below.
    pub replicate_scatter_mpa: Option<f64>,
    pub model: ModelOut,
    pub candidates: Vec<CandidateOut>,
    pub verdict: VerdictOut,
    pub trends: Vec<TrendOut>,
    /// Each strength judged apart (peak; residual where the table measures it).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub quantities: Vec<QuantityOut>,
    /// Every column term tried, per quantity.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub column_terms: Vec<ColumnTermOut>,
    /// Columns left out of the column terms, and why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub columns_skipped: Vec<String>,
    /// The decision path in plain words: which rule decided, with which numbers.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub decision: Vec<String>,
}

/// Pooled standard deviation of the peaks of repeated tests (same four condition
/// columns), MPa; none when no condition is repeated.
pub fn replicate_scatter(table: &Table) -> Option<f64> {
    let mut groups: std::collections::BTreeMap<[u64; 4], Vec<f64>> = Default::default();
    for r in &table.rows {
        let c = r.observation.condition;
        let key = [c.angle_deg, c.normal_stress_mpa, c.amplitude, c.cycles].map(f64::to_bits);
        groups.entry(key).or_default().push(r.observation.peak_mpa);
    }
    let (mut ss, mut dof) = (0.0, 0usize);
    for v in groups.values().filter(|v| v.len() > 1) {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        ss += v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>();
        dof += v.len() - 1;
    }
    (dof > 0).then(|| (ss / dof as f64).sqrt())
}

/// The trends as reported.
pub fn trend_outs(trends: &[crate::rom_model::CovariateTrend]) -> Vec<TrendOut> {
    trends
        .iter()
        .map(|t| TrendOut {
            covariate: t.name.clone(),
            in_model: t.in_model,
            slope_mpa_per_unit: t.trend.slope,
            p_value: t.trend.p_value,
        })
        .collect()
}
