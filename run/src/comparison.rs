//! Where does the model fail? The report of `rockjoint compare` (its JSON fields): per
//! test the measured and predicted strength and the residual (measured - predicted); the
//! RMSE and MAPE over the table, the five worst tests, and the trend of the residuals
//! against every column (the model's conditions and any extra one), with a p-value.
//!
//! A model is first [`Scored`] (its predictions on every row: [`rom_scored`] for a ROM, the
//! CLI's for the DEM, which runs a simulation per row), then [`report`]ed.

use crate::ledger::{self, Entry};
use crate::measurements::Table;
use crate::model_choice::Chosen;
use crate::rom_file::SavedRom;
use crate::rom_model::{effects_key, trends, CovariateTrend};
use rockjoint_core::diagnose::errors;
use rockjoint_core::rom::model::predict;
use serde::Serialize;

/// Tests listed as the worst.
pub const WORST: usize = 5;

#[derive(Serialize, Clone)]
pub struct TestRow {
    pub test_id: String,
    pub line: u64,
    pub measured_mpa: f64,
    pub predicted_mpa: f64,
    pub residual_mpa: f64,
    pub measured_residual_strength_mpa: Option<f64>,
    pub predicted_residual_strength_mpa: f64,
}

#[derive(Serialize)]
pub struct TrendOut {
    pub covariate: String,
    pub in_model: bool,
    pub slope_mpa_per_unit: f64,
    pub p_value: f64,
    pub correlation: f64,
}

/// The model a report scores.
#[derive(Serialize)]
#[serde(untagged)]
pub enum ModelOut {
    Rom(SavedRom),
    Dem(DemOut),
}

/// The DEM as `--model dem` ran it.
#[derive(Serialize)]
pub struct DemOut {
    pub kind: &'static str,
    pub resolution: String,
    pub seed: u64,
    pub max_disp_mm: f64,
    pub config: Option<String>,
    /// Micro-effects switched on, each with its parameters.
    pub effects: Vec<(String, String)>,
    /// The DEM's own outcome of every test, in table order.
    pub simulations: Vec<crate::dem_model::Prediction>,
}

#[derive(Serialize)]
pub struct Report {
    pub model: ModelOut,
    pub model_source: String,
    pub model_description: String,
    pub data_file: String,
    pub data_hash: String,
    pub rows: usize,
    pub rmse_mpa: f64,
    pub mape_pct: f64,
    /// RMSE of the residual strength where the table has it.
    pub residual_strength_rmse_mpa: Option<f64>,
    pub worst: Vec<TestRow>,
    pub trends: Vec<TrendOut>,
    /// Extra columns holding text (not tested).
    pub text_columns: Vec<String>,
    pub tests: Vec<TestRow>,
    pub ledger: String,
    pub plots: Vec<String>,
}

fn trend_out(t: &CovariateTrend) -> TrendOut {
    TrendOut {
        covariate: t.name.clone(),
        in_model: t.in_model,
        slope_mpa_per_unit: t.trend.slope,
        p_value: t.trend.p_value,
        correlation: t.trend.correlation,
    }
}

/// A model's predictions for a table, ready to be scored.
pub struct Scored {
    pub model: ModelOut,
    /// For the ledger: `calibrated`, `rom:<file>`, `dem`, ...
    pub source: String,
    pub description: String,
    /// For the ledger and the plot title: the effects, `+`-joined.
    pub effects: String,
    /// For the ledger: the parameters.
    pub params: String,
    /// (peak, residual strength) per row of the table.
    pub predictions: Vec<(f64, f64)>,
    pub trends: Vec<CovariateTrend>,
}

/// The ROM chosen by the options, on every row.
pub fn rom_scored(chosen: &Chosen, table: &Table) -> Scored {
    let rom = &chosen.rom;
    let saved = rom.to_saved(None);
    Scored {
        source: chosen.source.clone(),
        description: chosen.description.clone(),
        effects: effects_key(&rom.spec),
        params: params_key(&saved),
        model: ModelOut::Rom(saved),
        predictions: table
            .rows
            .iter()
            .map(|r| {
                let p = predict(&rom.spec, &rom.params, &r.observation.condition);
                (p.peak_mpa, p.residual_mpa)
            })
            .collect(),
        trends: trends(rom, table),
    }
}

/// Builds the report (no output written).
pub fn report(scored: Scored, table: &Table) -> Report {
    let tests: Vec<TestRow> = table
        .rows
        .iter()
        .zip(&scored.predictions)
        .map(|(r, &(peak, residual))| TestRow {
            test_id: r.test_id.clone(),
            line: r.line,
            measured_mpa: r.observation.peak_mpa,
            predicted_mpa: peak,
            residual_mpa: r.observation.peak_mpa - peak,
            measured_residual_strength_mpa: r.observation.residual_mpa,
            predicted_residual_strength_mpa: residual,
        })
        .collect();
    let peak = errors(tests.iter().map(|t| (t.measured_mpa, t.predicted_mpa)));
    let res = errors(tests.iter().filter_map(|t| {
        t.measured_residual_strength_mpa
            .map(|m| (m, t.predicted_residual_strength_mpa))
    }));
    let mut order: Vec<usize> = (0..tests.len()).collect();
    order.sort_by(|&a, &b| {
        tests[b]
            .residual_mpa
            .abs()
            .total_cmp(&tests[a].residual_mpa.abs())
            .then(a.cmp(&b))
    });
    let worst = order
        .iter()
        .take(WORST)
        .map(|&i| tests[i].clone())
        .collect();
    Report {
        model: scored.model,
        model_source: scored.source,
        model_description: scored.description,
        data_file: table.path.display().to_string(),
        data_hash: table.hash.clone(),
        rows: tests.len(),
        rmse_mpa: peak.rmse_mpa,
        mape_pct: peak.mape_pct,
        residual_strength_rmse_mpa: (res.count > 0).then_some(res.rmse_mpa),
        worst,
        trends: scored.trends.iter().map(trend_out).collect(),
        text_columns: table.text_columns.clone(),
        tests,
        ledger: String::new(),
        plots: Vec::new(),
    }
}

impl Report {
    /// The ledger's line for this comparison, now; `effects` and `params` are the scored
    /// model's ([`Scored`]).
    pub fn ledger_entry(&self, effects: String, params: String) -> Entry {
        Entry {
            time_utc: ledger::now_utc(),
            data_file: self.data_file.clone(),
            data_hash: self.data_hash.clone(),
            model: self.model_source.clone(),
            effects,
            params,
            rows: self.rows,
            rmse_mpa: self.rmse_mpa,
            mape_pct: self.mape_pct,
        }
    }
}

/// `owner.name=value;...`
pub fn params_key(saved: &SavedRom) -> String {
    saved
        .params
        .iter()
        .map(|p| format!("{}.{}={:.6}", p.owner, p.name, p.value))
        .collect::<Vec<_>>()
        .join(";")
}
