//! Model vs measurement from Python: `diagnose` on a strength table, the report as the
//! CLI's `rockjoint diagnose --json` gives it.

use crate::error;
use pyo3::prelude::*;
use rockjoint_run::diagnosis::report_full;
use rockjoint_run::measurements::Table;
use rockjoint_run::rom_file::spec_from_names;
use rockjoint_run::rom_model::effect_names;
use std::path::Path;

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
    let table = Table::parse(Path::new(name), table_csv).map_err(|e| error(e.0))?;
    let spec = spec_from_names(effect_names(effects), "effects").map_err(|e| error(e.0))?;
    let report = py
        .detach(|| report_full(&spec, None, "calibrated", &table, noise_pct))
        .map_err(|e| error(e.0))?;
    serde_json::to_string(&report).map_err(|e| error(format!("report: {e}")))
}
