//! Saved ROMs (`rom.json`): the effects, the fitted parameters by name, and where they
//! came from. Versioned: a file of another format version, a corrupt file, an unknown
//! effect or a missing or out-of-bounds parameter is refused with a message saying which.

use crate::error::InputError;
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::{ModelSpec, Params};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of every saved ROM.
pub const FORMAT: &str = "rockjoint-rom";
/// Version of the file layout and of the strength law; bump when either changes.
pub const VERSION: u32 = 1;

/// One parameter as saved.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SavedParam {
    /// `baseline` or the effect's name.
    pub owner: String,
    pub name: String,
    pub unit: String,
    pub value: f64,
}

/// The table a ROM was fitted to.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Provenance {
    pub file: String,
    pub hash: String,
    pub rows: usize,
    pub rmse_mpa: f64,
}

/// A saved ROM.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SavedRom {
    pub format: String,
    pub version: u32,
    pub effects: Vec<String>,
    pub params: Vec<SavedParam>,
    pub fitted_on: Option<Provenance>,
    /// The model's error on rows of the table it was not fitted on (`fit --hold-out`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_out: Option<HeldOut>,
}

/// How a ROM predicts the rows left out of its fit: those whose condition `column` has
/// one of `values`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct HeldOut {
    pub column: String,
    pub values: Vec<f64>,
    pub rows: usize,
    /// Of the peak strength: root mean square error, mean and largest error relative to
    /// the row's peak.
    pub peak_rmse_mpa: f64,
    pub peak_mean_abs_error_pct: f64,
    pub peak_max_abs_error_pct: f64,
}

/// A model ready to predict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rom {
    pub spec: ModelSpec,
    pub params: Params,
}

impl Rom {
    pub fn to_saved(&self, fitted_on: Option<Provenance>) -> SavedRom {
        SavedRom {
            format: FORMAT.into(),
            version: VERSION,
            effects: self
                .spec
                .effects()
                .map(|i| CATALOGUE[i].name().to_string())
                .collect(),
            params: self
                .spec
                .layout()
                .zip(self.params.as_slice())
                .map(|((owner, s), &value)| SavedParam {
                    owner: owner.map_or("baseline", |i| CATALOGUE[i].name()).into(),
                    name: s.name.into(),
                    unit: s.unit.into(),
                    value,
                })
                .collect(),
            fitted_on,
            held_out: None,
        }
    }
}

/// Model spec from effect names, with a message naming an unknown one.
pub fn spec_from_names<'a>(
    names: impl IntoIterator<Item = &'a str>,
    what: &str,
) -> Result<ModelSpec, InputError> {
    let mut spec = ModelSpec::BASELINE;
    for name in names {
        spec = match spec.with_name(name) {
            Some(Ok(s)) => s,
            Some(Err(e)) => return Err(InputError(format!("{what}: {e}"))),
            None => {
                let known: Vec<&str> = CATALOGUE.iter().map(|e| e.name()).collect();
                return Err(InputError(format!(
                    "{what}: unknown effect `{name}` (known: {}; `rockjoint effects` explains them)",
                    known.join(", ")
                )));
            }
        };
    }
    for i in spec.effects() {
        if !spec.admits(i) {
            return Err(InputError(format!(
                "{what}: `{}` needs {} in the model too",
                CATALOGUE[i].name(),
                CATALOGUE[i].requires().join(", ")
            )));
        }
    }
    Ok(spec)
}

impl SavedRom {
    /// One line per parameter: `owner.name  value  unit`.
    pub fn params_table(&self) -> String {
        self.params
            .iter()
            .map(|p| {
                format!(
                    "  {:<44} {:>12.4}  {}\n",
                    format!("{}.{}", p.owner, p.name),
                    p.value,
                    p.unit
                )
            })
            .collect()
    }

    /// Checks the file's version and contents and builds the model.
    pub fn to_rom(&self, file: &str) -> Result<Rom, InputError> {
        if self.format != FORMAT {
            return Err(InputError(format!(
                "{file}: not a rockjoint ROM (format `{}`, expected `{FORMAT}`)",
                self.format
            )));
        }
        if self.version != VERSION {
            return Err(InputError(format!(
                "{file}: ROM format version {} but this rockjoint reads version {VERSION}; refit it with `rockjoint fit`",
                self.version
            )));
        }
        let spec = spec_from_names(self.effects.iter().map(|s| s.as_str()), file)?;
        let mut values = Vec::new();
        for (owner, s) in spec.layout() {
            let owner = owner.map_or("baseline", |i| CATALOGUE[i].name());
            let saved = self
                .params
                .iter()
                .find(|p| p.owner == owner && p.name == s.name)
                .ok_or_else(|| {
                    InputError(format!("{file}: parameter `{owner}.{}` is missing", s.name))
                })?;
            if !(saved.value.is_finite() && s.lower <= saved.value && saved.value <= s.upper) {
                return Err(InputError(format!(
                    "{file}: parameter `{owner}.{}` = {} is outside [{}, {}]",
                    s.name, saved.value, s.lower, s.upper
                )));
            }
            values.push(saved.value);
        }
        if self.params.len() != values.len() {
            return Err(InputError(format!(
                "{file}: {} parameters saved, the model has {}",
                self.params.len(),
                values.len()
            )));
        }
        let params =
            Params::from_slice(&spec, &values).map_err(|e| InputError(format!("{file}: {e}")))?;
        Ok(Rom { spec, params })
    }
}

/// Reads a ROM file.
pub fn load(path: &Path) -> Result<(Rom, SavedRom), InputError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("{file}: cannot read: {e}")))?;
    parse(&text, &file)
}

/// Reads a ROM from the text of a ROM file; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<(Rom, SavedRom), InputError> {
    let saved: SavedRom = serde_json::from_str(text)
        .map_err(|e| InputError(format!("{file}: not a valid ROM file: {e}")))?;
    Ok((saved.to_rom(file)?, saved))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rom() -> Rom {
        let spec = spec_from_names(["shear_through"], "test").unwrap();
        Rom {
            spec,
            params: Params::from_slice(&spec, &[31.0, 0.2, 12.0]).unwrap(),
        }
    }

    #[test]
    fn round_trip_and_refusals() {
        let saved = rom().to_saved(None);
        assert_eq!(saved.to_rom("f").unwrap(), rom());
        let mut v = saved.clone();
        v.version = 99;
        assert!(v.to_rom("f").unwrap_err().0.contains("version 99"));
        let mut v = saved.clone();
        v.effects.push("telekinesis".into());
        assert!(v
            .to_rom("f")
            .unwrap_err()
            .0
            .contains("unknown effect `telekinesis`"));
        let mut v = saved.clone();
        v.params[2].value = -5.0;
        assert!(v.to_rom("f").unwrap_err().0.contains("outside"));
        let mut v = saved;
        v.params.pop();
        assert!(v.to_rom("f").unwrap_err().0.contains("is missing"));
    }

    #[test]
    fn requirements_are_checked() {
        let e = spec_from_names(["amplitude_sensitivity"], "--effects").unwrap_err();
        assert!(e.0.contains("needs asperity_degradation"), "{}", e.0);
    }
}
