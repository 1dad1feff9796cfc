//! A ROM fitted to a strength table: with the effects named, or those forward selection
//! chooses. Forward selection starts from the baseline (Patton's law) and adds the effect,
//! or the set of effects, [`crate::diagnosis`] finds missing, again and again, until none
//! is (peak and residual strength judged apart; weak evidence adds nothing); every
//! parameter is then fitted by least squares ([`crate::rom_model::calibrate`]).

use crate::diagnosis;
use crate::error::InputError;
use crate::measurements::Table;
use crate::rom_file::{spec_from_names, Provenance, Rom, SavedRom};
use crate::rom_model::{calibrate, effect_names};
use rockjoint_core::diagnose::VerdictKind;
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::{ModelSpec, Params};

/// One effect forward selection added, and the verdict's reason.
#[derive(Clone, Debug)]
pub struct Added {
    pub effect: &'static str,
    pub explanation: String,
}

/// Forward selection with [`diagnosis`] until no effect is missing: the model and the
/// effects added, in order.
pub fn select(table: &Table) -> Result<(ModelSpec, Vec<Added>), InputError> {
    let mut spec = ModelSpec::BASELINE;
    let mut added = Vec::new();
    loop {
        let r = diagnosis::report_with(&spec, None, "forward selection", table)?;
        let found: Vec<usize> = if r.verdict.kind == VerdictKind::MissingEffect.as_str() {
            r.verdict
                .effects
                .iter()
                .filter_map(|name| spec.index_of(name))
                .filter(|&i| !spec.contains(i))
                .collect()
        } else {
            Vec::new()
        };
        if found.is_empty() {
            return Ok((spec, added));
        }
        // A set named together is added together.
        for i in found {
            added.push(Added {
                effect: CATALOGUE[i].name(),
                explanation: r.verdict.explanation.clone(),
            });
            spec = spec
                .with(i)
                .map_err(|e| InputError(format!("{}: {e}", table.path.display())))?;
        }
    }
}

/// A ROM fitted to a table.
pub struct Fitted {
    pub rom: Rom,
    /// What `rom.json` holds (the model, its parameters, the table it was fitted to).
    pub saved: SavedRom,
    pub rmse_mpa: f64,
    /// Data points fitted (peak and residual strengths).
    pub points: usize,
    /// The effects forward selection added (none when they were named).
    pub added: Vec<Added>,
}

/// Fits the ROM with `effects` (comma-separated names; `what` names the option in an
/// error), or those forward selection chooses, to `table`.
pub fn fit_table(table: &Table, effects: Option<&str>, what: &str) -> Result<Fitted, InputError> {
    let (spec, added) = match effects {
        Some(list) => (spec_from_names(effect_names(Some(list)), what)?, Vec::new()),
        None => select(table)?,
    };
    let fitted = calibrate(&spec, &Params::defaults(&spec), table)?;
    let rom = Rom {
        spec,
        params: fitted.params,
    };
    let saved = rom.to_saved(Some(Provenance {
        file: table.path.display().to_string(),
        hash: table.hash.clone(),
        rows: table.rows.len(),
        rmse_mpa: fitted.rmse(),
    }));
    Ok(Fitted {
        rom,
        saved,
        rmse_mpa: fitted.rmse(),
        points: fitted.points,
        added,
    })
}
