//! The columns of a table that compete with the catalogue as column terms
//! ([`rockjoint_core::diagnose::column_term`]).
//!
//! Every column the current model does not read: the extra columns (numeric and text) and
//! the condition columns no effect of the model reads (`amplitude`, `cycles`). A column
//! with at most [`MAX_LEVELS`] distinct values gets a factor per level, the reference
//! being the smallest value (numeric) or the most frequent one (text); a numeric column
//! with more values a linear and, when positive, a log-linear factor (the better one is
//! kept). A level column each of whose levels sits at a single test condition only labels
//! conditions (the paper table's `mode`): it is skipped, and the report says so.

use crate::measurements::Table;
use rockjoint_core::diagnose::column_term::{ColumnForm, MAX_LEVELS};
use std::collections::BTreeMap;

/// A column as column-term candidate.
#[derive(Clone, Debug)]
pub struct TableColumn {
    pub name: String,
    /// One cell per row: the value, or the level code for a level column; NaN when empty.
    pub values: Vec<f64>,
    /// The forms to try (one for a level column, one or two for a numeric one).
    pub forms: Vec<ColumnForm>,
    /// Level labels by code (level columns only).
    pub labels: Vec<String>,
}

impl TableColumn {
    /// The cell range of a numeric column (min, max).
    pub fn range(&self) -> (f64, f64) {
        self.values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

/// A column's cells before it is classified: as text (levels), and as numbers when it is
/// numeric.
struct Cells {
    name: String,
    text: Vec<Option<String>>,
    numeric: Option<Vec<f64>>,
}

impl Cells {
    fn numeric(name: &str, values: Vec<f64>) -> Cells {
        Cells {
            name: name.into(),
            text: values
                .iter()
                .map(|x| x.is_finite().then(|| x.to_string()))
                .collect(),
            numeric: Some(values),
        }
    }
}

/// The column candidates of `table` for a model that reads the columns `reads` says,
/// and notes on the columns left out.
pub fn candidates(table: &Table, reads: impl Fn(&str) -> bool) -> (Vec<TableColumn>, Vec<String>) {
    let conditions = |f: fn(&rockjoint_core::rom::Condition) -> f64| {
        table
            .rows
            .iter()
            .map(|r| f(&r.observation.condition))
            .collect()
    };
    let mut raw = Vec::new();
    if !reads("amplitude") {
        raw.push(Cells::numeric("amplitude", conditions(|c| c.amplitude)));
    }
    if !reads("cycles") {
        raw.push(Cells::numeric("cycles", conditions(|c| c.cycles)));
    }
    for c in &table.covariates {
        raw.push(Cells::numeric(&c.name, c.values.clone()));
    }
    for (name, cells) in table.text_columns.iter().zip(&table.text_values) {
        raw.push(Cells {
            name: name.clone(),
            text: cells
                .iter()
                .map(|x| (!x.is_empty()).then(|| x.clone()))
                .collect(),
            numeric: None,
        });
    }
    let mut out = Vec::new();
    let mut notes = Vec::new();
    for Cells {
        name,
        text: cells,
        numeric,
    } in raw
    {
        // Distinct levels with their counts, ordered as the reference rule wants.
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        for c in cells.iter().flatten() {
            *counts.entry(c.clone()).or_default() += 1;
        }
        if counts.len() < 2 {
            continue; // a constant column says nothing
        }
        if counts.len() <= MAX_LEVELS {
            let mut labels: Vec<String> = counts.keys().cloned().collect();
            match &numeric {
                Some(_) => labels.sort_by(|a, b| {
                    let (x, y) = (
                        a.parse::<f64>().unwrap_or(0.0),
                        b.parse::<f64>().unwrap_or(0.0),
                    );
                    x.total_cmp(&y)
                }),
                None => labels.sort_by(|a, b| counts[b].cmp(&counts[a]).then(a.cmp(b))),
            }
            let codes: Vec<f64> = cells
                .iter()
                .map(|c| {
                    c.as_ref()
                        .and_then(|c| labels.iter().position(|l| l == c))
                        .map_or(f64::NAN, |k| k as f64)
                })
                .collect();
            if labels_conditions(table, &codes) {
                notes.push(format!(
                    "`{name}`: each of its levels sits at one test condition, so it labels conditions (no column term)"
                ));
                continue;
            }
            if let Some(read) = follows_a_read_column(table, &codes, &reads) {
                notes.push(format!(
                    "`{name}`: one level for each value of `{read}`, which the model reads (no column term)"
                ));
                continue;
            }
            out.push(TableColumn {
                name,
                values: codes,
                forms: vec![ColumnForm::Levels {
                    count: labels.len(),
                }],
                labels,
            });
        } else if let Some(values) = numeric {
            let forms: Vec<ColumnForm> =
                [ColumnForm::linear(&values), ColumnForm::log_linear(&values)]
                    .into_iter()
                    .flatten()
                    .collect();
            if !forms.is_empty() {
                out.push(TableColumn {
                    name,
                    values,
                    forms,
                    labels: vec![],
                });
            }
        } else {
            notes.push(format!(
                "`{name}`: text with {} distinct values (more than {MAX_LEVELS}: no column term)",
                counts.len()
            ));
        }
    }
    (out, notes)
}

/// The condition column the model reads, with at most [`MAX_LEVELS`] values, of which the
/// level column `codes` is a function (a relabelling of it, like a `mode` named for the
/// angle), if any.
fn follows_a_read_column(
    table: &Table,
    codes: &[f64],
    reads: &impl Fn(&str) -> bool,
) -> Option<&'static str> {
    rockjoint_core::rom::CONDITION_COLUMNS
        .into_iter()
        .filter(|c| reads(c))
        .find(|&column| {
            let value = |r: &crate::measurements::Row| {
                let c = r.observation.condition;
                match column {
                    "angle_deg" => c.angle_deg,
                    "normal_stress_mpa" => c.normal_stress_mpa,
                    "amplitude" => c.amplitude,
                    _ => c.cycles,
                }
            };
            let mut level_at: BTreeMap<u64, u64> = BTreeMap::new();
            let mut function = true;
            for (r, code) in table.rows.iter().zip(codes).filter(|(_, c)| c.is_finite()) {
                function &=
                    *level_at.entry(value(r).to_bits()).or_insert(code.to_bits()) == code.to_bits();
            }
            function && level_at.len() <= MAX_LEVELS
        })
}

/// True when every level (code) of a column occurs at a single test condition.
fn labels_conditions(table: &Table, codes: &[f64]) -> bool {
    let mut at: BTreeMap<u64, [u64; 4]> = BTreeMap::new();
    for (r, code) in table.rows.iter().zip(codes).filter(|(_, c)| c.is_finite()) {
        let c = r.observation.condition;
        let key = [c.angle_deg, c.normal_stress_mpa, c.amplitude, c.cycles].map(f64::to_bits);
        if *at.entry(code.to_bits()).or_insert(key) != key {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn levels_numbers_labels_and_constants() {
        let text = "test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa,residual_mpa,mode,wet,depth,site,const\n\
                    A,15,1,0,0,1.1,,I,0,1.5,north,3\n\
                    B,15,2,0,0,2.1,,I,1,2.5,south,3\n\
                    C,30,1,0,0,2.1,,II,1,3.5,north,3\n\
                    D,30,2,0,0,3.9,,II,0,4.5,north,3\n\
                    E,45,1,0,0,2.9,,III,0,5.5,south,3\n\
                    F,45,2,0,0,5.1,,III,1,6.5,east,3\n\
                    G,45,3,0.5,20,7.1,,III,0,7.5,north,3\n";
        let t = Table::parse(Path::new("t.csv"), text.as_bytes()).unwrap();
        let (cols, notes) = candidates(&t, |c| c == "amplitude");
        let names: Vec<&str> = cols.iter().map(|c| c.name.as_str()).collect();
        // `mode` is 15 deg at two stresses: not a label of one condition; the model does
        // not read the angle here, so it is kept. `cycles` (0 or 20) follows `amplitude`
        // (0 or 0.5), which the model reads.
        assert_eq!(names, ["wet", "depth", "mode", "site"]);
        assert!(
            notes[0].contains("`cycles`: one level for each value of `amplitude`"),
            "{notes:?}"
        );
        // A model that reads the angle: `mode` is a relabelling of it.
        let (by_angle, angle_notes) = candidates(&t, |c| c == "angle_deg");
        assert!(by_angle.iter().all(|c| c.name != "mode"));
        assert!(
            angle_notes[0].contains("`mode`: one level for each value of `angle_deg`"),
            "{angle_notes:?}"
        );
        let wet = &cols[0];
        assert_eq!(wet.forms, [ColumnForm::Levels { count: 2 }]);
        assert_eq!(wet.labels, ["0", "1"]);
        assert_eq!(wet.values[..3], [0.0, 1.0, 1.0]);
        let depth = &cols[1];
        assert_eq!(depth.forms.len(), 2, "linear and log-linear");
        assert_eq!(depth.range(), (1.5, 7.5));
        // Text: the most frequent level is the reference.
        assert_eq!(cols[3].labels[0], "north");
        // One row per condition: every level column labels conditions.
        let one = "test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa,mode\n\
                   A,15,1,0,0,1.1,I\nB,15,1,0,0,1.0,I\nC,30,2,0,0,3.9,II\n";
        let t = Table::parse(Path::new("t.csv"), one.as_bytes()).unwrap();
        let (cols, notes) = candidates(&t, |_| true);
        assert!(cols.is_empty());
        assert!(notes[0].contains("`mode`"), "{notes:?}");
    }
}
