//! The reduced-order model as the model of a strength table: calibrated to it, described
//! in words, and its peak residuals' trends against the table's columns (what `compare`
//! and `diagnose` report).

use crate::error::InputError;
use crate::measurements::Table;
use crate::rom_file::Rom;
use rockjoint_core::diagnose::{trend, Trend};
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::fit::{fit, FitOptions, FitReport};
use rockjoint_core::rom::model::predict;
use rockjoint_core::rom::{ModelSpec, Params};

/// Effect names from a comma-separated list (empty items ignored).
pub fn effect_names(list: Option<&str>) -> Vec<&str> {
    list.map(|l| {
        l.split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect()
    })
    .unwrap_or_default()
}

/// Calibrates `spec` from `start` (exploring every effect's starts).
pub fn calibrate(spec: &ModelSpec, start: &Params, table: &Table) -> Result<FitReport, InputError> {
    let options = FitOptions {
        explore: *spec,
        ..FitOptions::default()
    };
    fit(spec, &table.observations(), start, &options)
        .map_err(|e| InputError(format!("{}: {e}", table.path.display())))
}

/// `baseline + a + b`.
pub fn describe(spec: &ModelSpec) -> String {
    let mut s = String::from("baseline (Patton)");
    for i in spec.effects() {
        s.push_str(" + ");
        s.push_str(CATALOGUE[i].name());
    }
    s
}

/// `a+b`, or `baseline`.
pub fn effects_key(spec: &ModelSpec) -> String {
    let names: Vec<&str> = spec.effects().map(|i| CATALOGUE[i].name()).collect();
    if names.is_empty() {
        "baseline".into()
    } else {
        names.join("+")
    }
}

/// A column the residuals are tested against.
#[derive(Clone, Debug)]
pub struct CovariateTrend {
    pub name: String,
    /// Whether the current model reads this column.
    pub in_model: bool,
    pub trend: Trend,
}

/// Whether a model reads a column: the baseline reads the angle and the normal stress,
/// each effect the columns it declares.
pub fn reads(spec: &ModelSpec, column: &str) -> bool {
    matches!(column, "angle_deg" | "normal_stress_mpa")
        || spec
            .effects()
            .any(|i| spec.catalogue()[i].reads().contains(&column))
}

/// Peak residuals (measured - predicted) of `rom` on every row.
pub fn residuals(rom: &Rom, table: &Table) -> Vec<f64> {
    table
        .rows
        .iter()
        .map(|r| {
            r.observation.peak_mpa
                - predict(&rom.spec, &rom.params, &r.observation.condition).peak_mpa
        })
        .collect()
}

/// Trends of the peak residuals of `rom` against the four condition columns and every
/// numeric extra column.
pub fn trends(rom: &Rom, table: &Table) -> Vec<CovariateTrend> {
    trends_of(&residuals(rom, table), |c| reads(&rom.spec, c), table)
}

/// A condition column of a row.
type ColumnOf = fn(&crate::measurements::Row) -> f64;

/// Trends of the peak residuals `e` (one per row) against the four condition columns and
/// every numeric extra column; `in_model` says which columns the model reads.
pub fn trends_of(e: &[f64], in_model: impl Fn(&str) -> bool, table: &Table) -> Vec<CovariateTrend> {
    let conditions: [(&str, ColumnOf); 4] = [
        ("angle_deg", |r| r.observation.condition.angle_deg),
        ("normal_stress_mpa", |r| {
            r.observation.condition.normal_stress_mpa
        }),
        ("amplitude", |r| r.observation.condition.amplitude),
        ("cycles", |r| r.observation.condition.cycles),
    ];
    let mut out: Vec<CovariateTrend> = conditions
        .iter()
        .map(|(name, f)| CovariateTrend {
            name: name.to_string(),
            in_model: in_model(name),
            trend: trend(table.rows.iter().zip(e).map(|(r, &e)| (f(r), e))),
        })
        .collect();
    for c in &table.covariates {
        out.push(CovariateTrend {
            name: c.name.clone(),
            in_model: false,
            trend: trend(c.values.iter().copied().zip(e.iter().copied())),
        });
    }
    out
}
