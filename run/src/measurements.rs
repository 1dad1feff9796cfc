//! Strength tables (docs/measurements.md): measurements, or DEM sweep results.
//!
//! CSV with a header; lines starting with `#` are comments. Required columns:
//! `test_id, angle_deg, normal_stress_mpa, amplitude, cycles, peak_mpa`; `residual_mpa` is
//! optional (the column, or any cell of it, may be empty). Every other column is kept as a
//! covariate: numeric when every non-empty cell is a number, otherwise as text (reported,
//! not trended). Errors name the file, line and column.

use crate::error::InputError;
use rockjoint_core::rom::{Condition, Observation};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Required columns, in the order of docs/measurements.md.
pub const REQUIRED: [&str; 6] = [
    "test_id",
    "angle_deg",
    "normal_stress_mpa",
    "amplitude",
    "cycles",
    "peak_mpa",
];

/// The residual strength a DEM run puts in a strength table: its residual (the mean shear
/// stress over the end of the curve, `rockjoint_core::protocol::observe`) floored at zero.
/// Once the teeth are sheared through, the stress carried by a layer of loose discs swings
/// about zero, and its mean can come out a few kPa below it; a strength is a resistance, and
/// [`Observation::validate`] refuses a negative one (as it should a lab's sign error). The
/// run's own files (`summary.json`, a sweep's `results/*.json`) keep the mean as it was.
/// NaN stays NaN, for the reader to refuse.
pub fn residual_strength_mpa(mean_stress_mpa: f64) -> f64 {
    if mean_stress_mpa < 0.0 {
        0.0
    } else {
        mean_stress_mpa
    }
}

/// One row of the table.
#[derive(Clone, Debug)]
pub struct Row {
    pub test_id: String,
    /// Line of the file it came from (1-based).
    pub line: u64,
    pub observation: Observation,
}

/// An extra column.
#[derive(Clone, Debug)]
pub struct Covariate {
    pub name: String,
    /// One value per row; NaN where the cell is empty.
    pub values: Vec<f64>,
}

/// A strength table read from a file.
#[derive(Clone, Debug)]
pub struct Table {
    pub path: PathBuf,
    /// FNV-1a 64 hash of the file's bytes (hex), to tell versions of a file apart.
    pub hash: String,
    pub rows: Vec<Row>,
    /// Numeric extra columns.
    pub covariates: Vec<Covariate>,
    /// Extra columns with text in them (kept, not trended).
    pub text_columns: Vec<String>,
    /// Their cells, in the order of `text_columns` (one per row; empty where empty).
    pub text_values: Vec<Vec<String>>,
}

/// FNV-1a, 64 bit (a content fingerprint, not a cryptographic hash).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Table {
    /// True when rows `i` and `j` are replicate tests: the same condition and the same
    /// cells in every extra column (what a noise floor pools as replicates).
    pub fn replicates(&self, i: usize, j: usize) -> bool {
        self.rows[i].observation.condition == self.rows[j].observation.condition
            && self
                .covariates
                .iter()
                .all(|c| c.values[i].to_bits() == c.values[j].to_bits())
            && self.text_values.iter().all(|c| c[i] == c[j])
    }

    pub fn observations(&self) -> Vec<Observation> {
        self.rows.iter().map(|r| r.observation).collect()
    }

    /// The rows where `keep` is true (one flag per row), with their extra columns' cells.
    pub fn subset(&self, keep: &[bool]) -> Table {
        let pick = |i: usize| keep.get(i).copied().unwrap_or(false);
        let kept = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .enumerate()
                .filter(|(i, _)| pick(*i))
                .map(|(_, &x)| x)
                .collect()
        };
        Table {
            path: self.path.clone(),
            hash: self.hash.clone(),
            rows: (0..self.rows.len())
                .filter(|&i| pick(i))
                .map(|i| self.rows[i].clone())
                .collect(),
            covariates: self
                .covariates
                .iter()
                .map(|c| Covariate {
                    name: c.name.clone(),
                    values: kept(&c.values),
                })
                .collect(),
            text_columns: self.text_columns.clone(),
            text_values: self
                .text_values
                .iter()
                .map(|col| {
                    col.iter()
                        .enumerate()
                        .filter(|(i, _)| pick(*i))
                        .map(|(_, x)| x.clone())
                        .collect()
                })
                .collect(),
        }
    }

    /// Reads and checks a table.
    pub fn read(path: &Path) -> Result<Table, InputError> {
        let bytes = std::fs::read(path)
            .map_err(|e| InputError(format!("{}: cannot read: {e}", path.display())))?;
        Self::parse(path, &bytes)
    }

    /// Parses a table from bytes; `path` names it in errors.
    pub fn parse(path: &Path, bytes: &[u8]) -> Result<Table, InputError> {
        let file = path.display().to_string();
        // Line numbers from byte offsets: the csv reader does not count comment lines.
        let newlines: Vec<usize> = bytes
            .iter()
            .enumerate()
            .filter(|(_, &b)| b == b'\n')
            .map(|(i, _)| i)
            .collect();
        // A record's position may point at comment lines read before it: skip those.
        let line_of = |pos: Option<&csv::Position>| -> u64 {
            let Some(p) = pos else { return 0 };
            let mut at = (p.byte() as usize).min(bytes.len());
            while bytes.get(at) == Some(&b'#') {
                at = match newlines.iter().find(|&&n| n >= at) {
                    Some(&n) => n + 1,
                    None => bytes.len(),
                };
            }
            newlines.partition_point(|&n| n < at) as u64 + 1
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(bytes);
        let header_err = |e: csv::Error| InputError(format!("{file}: header: {e}"));
        let headers = reader.headers().map_err(header_err)?.clone();
        let header_line = line_of(headers.position());
        let names: Vec<String> = headers.iter().map(|h| h.to_string()).collect();
        let mut seen = HashSet::new();
        for n in &names {
            if !seen.insert(n.as_str()) {
                return Err(InputError(format!(
                    "{file}:{header_line}: column `{n}` appears twice in the header"
                )));
            }
        }
        let col = |name: &str| names.iter().position(|n| n == name);
        let mut required = [0usize; 6];
        for (slot, name) in required.iter_mut().zip(REQUIRED) {
            *slot = col(name).ok_or_else(|| {
                InputError(format!(
                    "{file}:{header_line}: missing column `{name}` (required: {})",
                    REQUIRED.join(", ")
                ))
            })?;
        }
        let residual = col("residual_mpa");
        let extra: Vec<usize> = (0..names.len())
            .filter(|i| !required.contains(i) && Some(*i) != residual)
            .collect();

        let mut rows = Vec::new();
        let mut extra_cells: Vec<Vec<String>> = vec![Vec::new(); extra.len()];
        let mut ids: HashSet<String> = HashSet::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = line_of(e.position());
                InputError(format!("{file}:{line}: {e}"))
            })?;
            let line = line_of(record.position());
            let cell = |i: usize| record.get(i).unwrap_or("");
            let number = |i: usize| -> Result<f64, InputError> {
                let text = cell(i);
                let v: f64 = text.parse().map_err(|_| {
                    InputError(format!(
                        "{file}:{line}: column `{}`: `{text}` is not a number",
                        names[i]
                    ))
                })?;
                if !v.is_finite() {
                    return Err(InputError(format!(
                        "{file}:{line}: column `{}`: `{text}` is not a finite number",
                        names[i]
                    )));
                }
                Ok(v)
            };
            let test_id = cell(required[0]).to_string();
            if test_id.is_empty() {
                return Err(InputError(format!(
                    "{file}:{line}: column `test_id` is empty"
                )));
            }
            if !ids.insert(test_id.clone()) {
                return Err(InputError(format!(
                    "{file}:{line}: column `test_id`: `{test_id}` appears twice"
                )));
            }
            let residual_mpa = match residual {
                Some(i) if !cell(i).is_empty() => Some(number(i)?),
                _ => None,
            };
            let observation = Observation {
                condition: Condition {
                    angle_deg: number(required[1])?,
                    normal_stress_mpa: number(required[2])?,
                    amplitude: number(required[3])?,
                    cycles: number(required[4])?,
                },
                peak_mpa: number(required[5])?,
                residual_mpa,
            };
            observation.validate().map_err(|e| {
                InputError(format!("{file}:{line}: column `{}`: {}", e.field, e.reason))
            })?;
            for (cells, &i) in extra_cells.iter_mut().zip(&extra) {
                cells.push(cell(i).to_string());
            }
            rows.push(Row {
                test_id,
                line,
                observation,
            });
        }
        if rows.is_empty() {
            return Err(InputError(format!("{file}: the table has no rows")));
        }
        let mut covariates = Vec::new();
        let mut text_columns = Vec::new();
        let mut text_values = Vec::new();
        for (cells, &i) in extra_cells.iter().zip(&extra) {
            let parsed: Option<Vec<f64>> = cells
                .iter()
                .map(|c| {
                    if c.is_empty() {
                        Some(f64::NAN)
                    } else {
                        c.parse::<f64>().ok().filter(|v| v.is_finite())
                    }
                })
                .collect();
            match parsed {
                Some(values) => covariates.push(Covariate {
                    name: names[i].clone(),
                    values,
                }),
                None => {
                    text_columns.push(names[i].clone());
                    text_values.push(cells.clone());
                }
            }
        }
        Ok(Table {
            path: path.to_path_buf(),
            hash: format!("{:016x}", fnv1a(bytes)),
            rows,
            covariates,
            text_columns,
            text_values,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Table, InputError> {
        Table::parse(Path::new("lab.csv"), text.as_bytes())
    }

    const HEAD: &str = "test_id,angle_deg,normal_stress_mpa,amplitude,cycles,peak_mpa,residual_mpa,mode,moisture\n";

    #[test]
    fn reads_rows_comments_and_covariates() {
        let t = parse(&format!(
            "# a comment\n{HEAD}A,15,1.0,0,0,1.1,,I,0.2\n# another\nB,30,2,0.5,20,3.9,2.1,II,\n"
        ))
        .unwrap();
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[0].line, 3);
        assert_eq!(t.rows[1].line, 5, "comment lines count");
        assert_eq!(t.rows[1].observation.residual_mpa, Some(2.1));
        assert_eq!(t.rows[0].observation.residual_mpa, None);
        assert_eq!(t.covariates.len(), 1);
        assert_eq!(t.covariates[0].name, "moisture");
        assert!(t.covariates[0].values[1].is_nan());
        assert_eq!(t.text_columns, ["mode"]);
        assert_eq!(t.text_values, [["I", "II"]]);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let err = |text: &str| parse(text).unwrap_err().0;
        assert!(err("test_id,angle_deg\nA,1\n").contains("missing column `normal_stress_mpa`"));
        let e = err(&format!(
            "{HEAD}A,15,1.0,0,0,1.1,,I,0\nB,15,x,0,0,1.1,,I,0\n"
        ));
        assert!(
            e.starts_with("lab.csv:3: column `normal_stress_mpa`"),
            "{e}"
        );
        let e = err(&format!("{HEAD}A,15,-1.0,0,0,1.1,,I,0\n"));
        assert!(
            e.contains("lab.csv:2: column `normal_stress_mpa`: must be positive"),
            "{e}"
        );
        let e = err(&format!("{HEAD}A,15,1.0,1.5,0,1.1,,I,0\n"));
        assert!(e.contains(":2: column `amplitude`"), "{e}");
        let e = err(&format!("{HEAD}A,15,1.0,0,0,NaN,,I,0\n"));
        assert!(
            e.contains(":2: column `peak_mpa`: `NaN` is not a finite number"),
            "{e}"
        );
        let e = err(&format!("{HEAD}A,15,1.0,0,0,inf,,I,0\n"));
        assert!(e.contains("not a finite number"), "{e}");
        let e = err(&format!("{HEAD}A,15,1,0,0,1,,I,0\nA,15,1,0,0,1,,I,0\n"));
        assert!(e.contains(":3: column `test_id`: `A` appears twice"), "{e}");
        assert!(err(HEAD).contains("no rows"));
        let e = err(&format!("{HEAD}A,15,1,0,0\n"));
        assert!(e.starts_with("lab.csv:2:"), "{e}");
    }
}
