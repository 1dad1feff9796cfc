//! The ledger: one CSV line per `compare`, so the error can be watched falling from model
//! to model.
//!
//! Default place: `rockjoint-ledger.csv` in the directory of the measurements (the ledger
//! belongs to the data it scores); `--ledger FILE` puts it elsewhere. A line is appended by
//! rewriting the whole file through a temporary sibling and a rename: an interrupted
//! compare never truncates the history.

use crate::error::{InputError, RunError};
use crate::files::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// File name of the default ledger.
pub const DEFAULT_NAME: &str = "rockjoint-ledger.csv";

/// One compare.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Entry {
    /// UTC, ISO 8601.
    pub time_utc: String,
    pub data_file: String,
    /// FNV-1a 64 of the measurement file's bytes.
    pub data_hash: String,
    /// `calibrated` (fitted to the data), `rom:<file>` or `rom:<file>+calibrated`.
    pub model: String,
    /// Effects, `+`-joined (`baseline` alone when none).
    pub effects: String,
    /// `owner.name=value` pairs, `;`-joined.
    pub params: String,
    pub rows: usize,
    pub rmse_mpa: f64,
    pub mape_pct: f64,
}

/// Where the ledger of `measurements` goes by default.
pub fn default_path(measurements: &Path) -> PathBuf {
    measurements
        .parent()
        .map(|d| d.join(DEFAULT_NAME))
        .unwrap_or_else(|| PathBuf::from(DEFAULT_NAME))
}

/// Reads a ledger (an absent file is an empty ledger).
pub fn read(path: &Path) -> Result<Vec<Entry>, InputError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let file = path.display();
    let mut reader = csv::Reader::from_path(path)
        .map_err(|e| InputError(format!("{file}: cannot read the ledger: {e}")))?;
    reader
        .deserialize()
        .map(|r| {
            r.map_err(|e: csv::Error| {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                InputError(format!("{file}:{line}: not a ledger line: {e}"))
            })
        })
        .collect()
}

/// Appends `entry`, keeping every earlier line.
pub fn append(path: &Path, entry: &Entry) -> Result<(), RunError> {
    let file = path.display();
    let mut entries = read(path)?;
    entries.push(entry.clone());
    let mut w = csv::Writer::from_writer(Vec::new());
    for e in &entries {
        w.serialize(e)
            .map_err(|e| InputError(format!("{file}: cannot write the ledger: {e}")))?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| InputError(format!("{file}: cannot write the ledger: {e}")))?;
    let io = |e: std::io::Error| InputError(format!("{file}: cannot write the ledger: {e}"));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    write_atomic(path, &bytes).map_err(io)?;
    Ok(())
}

/// The current time, UTC, ISO 8601 to the second.
pub fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    iso8601(secs)
}

/// Seconds since the Unix epoch as `YYYY-MM-DDThh:mm:ssZ` (civil-from-days, H. Hinnant).
pub fn iso8601(secs: i64) -> String {
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + (month <= 2) as i64;
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(iso8601(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601(1_797_000_000), "2026-12-11T14:40:00Z");
    }

    #[test]
    fn append_keeps_history() {
        let dir = std::env::temp_dir().join(format!("rj-ledger-{}", std::process::id()));
        let path = dir.join("l.csv");
        let _ = std::fs::remove_file(&path);
        let e = |rmse| Entry {
            time_utc: "t".into(),
            data_file: "lab.csv".into(),
            data_hash: "h".into(),
            model: "calibrated".into(),
            effects: "baseline".into(),
            params: "baseline.basic_friction_deg=30".into(),
            rows: 3,
            rmse_mpa: rmse,
            mape_pct: 1.0,
        };
        append(&path, &e(0.5)).unwrap();
        append(&path, &e(0.2)).unwrap();
        let got = read(&path).unwrap();
        assert_eq!(got, vec![e(0.5), e(0.2)]);
        std::fs::write(&path, "not,a\nledger,x\n").unwrap();
        assert!(read(&path).unwrap_err().0.contains("not a ledger line"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
