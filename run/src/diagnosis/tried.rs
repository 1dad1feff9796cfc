//! What a diagnosis tries on one quantity, as plain data: an effect added alone, a
//! column term, where the scatter may come from, and the relative residuals every noise
//! test reads. [`super::quantity`] fills them; [`super::combinations`] and
//! [`super::reference`] read them.

use super::columns::TableColumn;
use crate::measurements::Table;
use rockjoint_core::diagnose::noise;
use rockjoint_core::diagnose::select::Evaluated;
use rockjoint_core::rom::fit::Scope;
use rockjoint_core::rom::{ModelSpec, Observation, Params, Quantity};

/// An effect tried on one quantity.
#[derive(Clone, Debug)]
pub struct EffectTried {
    /// Catalogue index.
    pub effect: usize,
    pub evaluated: Evaluated,
    /// AICc on this quantity's points minus the model's.
    pub delta_ic: f64,
    /// The effect acts on this quantity (else it is never credited here).
    pub acts: bool,
    /// Acts, and passes rule 1 on this quantity.
    pub significant: bool,
}

/// A column term tried on one quantity.
#[derive(Clone, Debug)]
pub struct ColumnTried {
    /// Index into the column candidates.
    pub column: usize,
    /// The better of the column's forms.
    pub form: rockjoint_core::diagnose::column_term::ColumnForm,
    pub evaluated: Evaluated,
    pub delta_ic: f64,
    pub significant: bool,
}

/// Where the scatter comes from when the user gives none.
pub struct Noise<'a> {
    /// `--noise-pct`, as a fraction.
    pub given: Option<f64>,
    pub columns: &'a [TableColumn],
    pub table: &'a Table,
}

/// Relative residuals `(y - f) / y` of quantity `q` (rows with `y > 0`).
pub fn relative_residuals(
    spec: &ModelSpec,
    scope: &Scope,
    params: &Params,
    data: &[Observation],
    q: Quantity,
) -> Vec<f64> {
    data.iter()
        .enumerate()
        .filter_map(|(i, o)| {
            let y = noise::measured(o, q).filter(|y| *y > 0.0)?;
            let p = scope.predict(spec, params, i, o);
            let f = match q {
                Quantity::Peak => p.peak_mpa,
                Quantity::Residual => p.residual_mpa,
            };
            Some((y - f) / y)
        })
        .collect()
}
