//! `rockjoint._native`: the compiled half of the Python package `rockjoint`, over the run
//! library (`rockjoint-run`) and the core, not over the CLI.
//!
//! A thin layer: plain values in (numbers, strings, bytes), plain values out (JSON text,
//! CSV bytes in the CLI's formats, little-endian `f64` bytes for arrays), so that the
//! pure-Python half (`python/rockjoint/`) turns them into dicts, pandas DataFrames and
//! numpy arrays with the same column names as the CLI's files. Errors are the run
//! library's messages raised as `rockjoint.RockjointError`; simulations release the GIL.
//!
//! - `shear`: direct and cyclic shear tests; `events`: one driven event by event, with
//!   checkpoints;
//! - `rom`: the reduced-order model (fit, load, save, predict over arrays);
//! - `analysis`: compare and diagnose a strength table, the ledger.

use pyo3::prelude::*;

mod analysis;
mod events;
mod rom;
mod shear;

pyo3::create_exception!(
    _native,
    RockjointError,
    pyo3::exceptions::PyValueError,
    "A bad input (option, table, configuration, ROM file) or a failed run: the message is the CLI's."
);

/// A run-library error as a Python exception.
pub(crate) fn error(message: impl Into<String>) -> PyErr {
    RockjointError::new_err(message.into())
}

/// The bundled Table 2 of the paper (the measurement CSV format), as the CLI bundles it.
#[pyfunction]
fn table2_csv() -> &'static str {
    include_str!("../../data/paper_table2.csv")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RockjointError", m.py().get_type::<RockjointError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(table2_csv, m)?)?;
    m.add_function(wrap_pyfunction!(shear::shear, m)?)?;
    m.add_function(wrap_pyfunction!(shear::cyclic, m)?)?;
    m.add_class::<events::Test>()?;
    m.add_class::<rom::Rom>()?;
    m.add_function(wrap_pyfunction!(analysis::diagnose, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::compare, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::default_ledger, m)?)?;
    Ok(())
}
