//! Model vs measurement from Python: `compare` (where the model fails, one ledger line per
//! comparison) and `diagnose` (which effect it is missing) on a strength table, each report
//! as the CLI's `--json` gives it.

use crate::error;
use crate::rom::Rom;
use pyo3::prelude::*;
use rockjoint_run::comparison::{report, rom_scored};
use rockjoint_run::diagnosis::report_full;
use rockjoint_run::ledger;
use rockjoint_run::measurements::Table;
use rockjoint_run::model_choice;
use rockjoint_run::rom_file::spec_from_names;
use rockjoint_run::rom_model::effect_names;
use std::path::Path;

fn table(table_csv: &[u8], name: &str) -> PyResult<Table> {
    Table::parse(Path::new(name), table_csv).map_err(|e| error(e.0))
}

/// Where does the model fail on the table? The model: the baseline plus `effects`
/// calibrated to the table, or `rom` as fitted, or `rom` with `effects` refitted to the
/// table (`calibrate`). Appends a line to the ledger at `ledger_path` when given. Returns
/// the report as JSON (`rockjoint compare --json`).
#[pyfunction]
#[pyo3(signature = (table_csv, name, rom=None, effects=None, calibrate=false, ledger_path=None))]
pub fn compare(
    py: Python<'_>,
    table_csv: &[u8],
    name: &str,
    rom: Option<&Rom>,
    effects: Option<&str>,
    calibrate: bool,
    ledger_path: Option<String>,
) -> PyResult<String> {
    let table = table(table_csv, name)?;
    let extra = effect_names(effects);
    let chosen = py.detach(|| match rom {
        None if calibrate => Err(error(
            "calibrate: only with rom (without one the model is always calibrated)",
        )),
        None => model_choice::calibrated(&table, &extra, "effects").map_err(|e| error(e.0)),
        Some(_) if !extra.is_empty() && !calibrate => Err(error(
            "effects with rom: the added effects have no fitted parameters; pass calibrate=True",
        )),
        Some(r) if calibrate => {
            model_choice::recalibrated(&r.rom, &r.file, &extra, &table, "effects")
                .map_err(|e| error(e.0))
        }
        Some(r) => Ok(model_choice::as_fitted(r.rom, &r.file, &table)),
    })?;
    let scored = rom_scored(&chosen, &table);
    let (effects, params) = (scored.effects.clone(), scored.params.clone());
    let mut r = report(scored, &table);
    if let Some(path) = ledger_path {
        r.ledger = path.clone();
        let entry = r.ledger_entry(effects, params);
        ledger::append(Path::new(&path), &entry).map_err(|e| error(format!("{e:#}")))?;
    }
    serde_json::to_string(&r).map_err(|e| error(format!("report: {e}")))
}

/// The ledger's default place for a table file (`rockjoint-ledger.csv` beside it).
#[pyfunction]
pub fn default_ledger(table_file: &str) -> String {
    ledger::default_path(Path::new(table_file))
        .display()
        .to_string()
}

/// Which physical effect is the model (the baseline plus `effects`, calibrated to the
/// table) missing? `table_csv`: the measurement CSV format; `name` names it in errors;
/// `noise_pct`: the measurements' scatter when known. Returns the report as JSON.
#[pyfunction]
#[pyo3(signature = (table_csv, name, effects=None, noise_pct=None))]
pub fn diagnose(
    py: Python<'_>,
    table_csv: &[u8],
    name: &str,
    effects: Option<&str>,
    noise_pct: Option<f64>,
) -> PyResult<String> {
    let table = table(table_csv, name)?;
    let spec = spec_from_names(effect_names(effects), "effects").map_err(|e| error(e.0))?;
    let report = py
        .detach(|| report_full(&spec, None, "calibrated", &table, noise_pct))
        .map_err(|e| error(e.0))?;
    serde_json::to_string(&report).map_err(|e| error(format!("report: {e}")))
}
