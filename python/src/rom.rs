//! The reduced-order model from Python: fitted to a strength table (forward selection, as
//! `rockjoint fit`), read from and written as `rom.json`, and evaluated over arrays of
//! conditions (`rockjoint predict`, vectorised).

use crate::error;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rockjoint_core::rom::model::predict;
use rockjoint_core::rom::Condition;
use rockjoint_run::measurements::Table;
use rockjoint_run::rom_file::{self, SavedRom};
use rockjoint_run::rom_fit::fit_table;
use rockjoint_run::rom_model::describe;
use std::path::Path;

/// A reduced-order model: the effects, their parameters, and what it was fitted to.
#[pyclass(frozen, module = "rockjoint._native")]
pub struct Rom {
    pub(crate) rom: rom_file::Rom,
    saved: SavedRom,
    /// The file it was read from (`rom:<file>` in a comparison), or `<python>`.
    pub(crate) file: String,
}

/// `f64`s from little-endian bytes; `what` names the array in an error.
fn floats(bytes: &[u8], what: &str) -> PyResult<Vec<f64>> {
    if !bytes.len().is_multiple_of(8) {
        return Err(error(format!(
            "{what}: {} bytes is not a whole number of float64 values",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_le_bytes(b)
        })
        .collect())
}

fn to_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

#[pymethods]
impl Rom {
    /// Fits a ROM to a strength table given as CSV text (`name` names it in errors and in
    /// the saved provenance); `effects`: comma-separated names, or None for forward
    /// selection. Returns the model and the effects selection added, with its reasons.
    #[staticmethod]
    #[pyo3(signature = (table_csv, name, effects=None))]
    fn fit(
        py: Python<'_>,
        table_csv: &[u8],
        name: &str,
        effects: Option<&str>,
    ) -> PyResult<(Rom, Vec<(String, String)>)> {
        let table = Table::parse(Path::new(name), table_csv).map_err(|e| error(e.0))?;
        let fitted = py
            .detach(|| fit_table(&table, effects, "effects"))
            .map_err(|e| error(e.0))?;
        let added = fitted
            .added
            .iter()
            .map(|a| (a.effect.to_string(), a.explanation.clone()))
            .collect();
        Ok((
            Rom {
                rom: fitted.rom,
                saved: fitted.saved,
                file: "<python>".into(),
            },
            added,
        ))
    }

    /// Reads a model from the text of a `rom.json` (`name` names it in errors).
    #[staticmethod]
    fn from_json(text: &str, name: &str) -> PyResult<Rom> {
        let (rom, saved) = rom_file::parse(text, name).map_err(|e| error(e.0))?;
        Ok(Rom {
            rom,
            saved,
            file: name.to_string(),
        })
    }

    /// The text of `rom.json`, as `rockjoint fit` writes it.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.saved).map_err(|e| error(format!("rom.json: {e}")))
    }

    /// The model in a sentence.
    fn describe(&self) -> String {
        describe(&self.rom.spec)
    }

    /// The model's effects, in order.
    #[getter]
    fn effects(&self) -> Vec<String> {
        self.saved.effects.clone()
    }

    /// Peak and residual strength (MPa) at each condition: four arrays of float64 as
    /// little-endian bytes, of one length; returns two such arrays. A bad condition is an
    /// error naming the array and the index.
    fn predict(
        &self,
        py: Python<'_>,
        angle_deg: &[u8],
        normal_stress_mpa: &[u8],
        amplitude: &[u8],
        cycles: &[u8],
    ) -> PyResult<(Py<PyBytes>, Py<PyBytes>)> {
        let a = floats(angle_deg, "angle_deg")?;
        let s = floats(normal_stress_mpa, "normal_stress_mpa")?;
        let amp = floats(amplitude, "amplitude")?;
        let n = floats(cycles, "cycles")?;
        if s.len() != a.len() || amp.len() != a.len() || n.len() != a.len() {
            return Err(error(format!(
                "the condition arrays differ in length: angle_deg {}, normal_stress_mpa {}, amplitude {}, cycles {}",
                a.len(),
                s.len(),
                amp.len(),
                n.len()
            )));
        }
        let (peak, residual) = py.detach(|| -> PyResult<_> {
            let mut peak = Vec::with_capacity(a.len());
            let mut residual = Vec::with_capacity(a.len());
            for i in 0..a.len() {
                let c = Condition {
                    angle_deg: a[i],
                    normal_stress_mpa: s[i],
                    amplitude: amp[i],
                    cycles: n[i],
                };
                c.validate()
                    .map_err(|e| error(format!("{}[{i}]: {}", e.field, e.reason)))?;
                let p = predict(&self.rom.spec, &self.rom.params, &c);
                peak.push(p.peak_mpa);
                residual.push(p.residual_mpa);
            }
            Ok((to_bytes(&peak), to_bytes(&residual)))
        })?;
        Ok((
            PyBytes::new(py, &peak).unbind(),
            PyBytes::new(py, &residual).unbind(),
        ))
    }
}
