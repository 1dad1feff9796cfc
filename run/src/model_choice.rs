//! The ROM a comparison scores against a strength table, with its parameters for this data:
//!
//! - [`calibrated`]: the baseline plus named effects, fitted to the measurements themselves
//!   (the question is "can this model explain the data?");
//! - [`as_fitted`]: a saved ROM as it was fitted, e.g. from DEM runs ("do the simulations
//!   predict the lab?");
//! - [`recalibrated`]: a saved ROM, with effects added, refitted to the measurements from
//!   its own parameters.

use crate::error::InputError;
use crate::measurements::Table;
use crate::rom_file::{spec_from_names, Rom};
use crate::rom_model::{calibrate, describe};
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::fit::FitReport;
use rockjoint_core::rom::Params;

/// The model chosen, with its parameters for this data.
#[derive(Clone, Debug)]
pub struct Chosen {
    pub rom: Rom,
    /// `calibrated`, `rom:<file>` or `rom:<file>+calibrated`.
    pub source: String,
    /// A sentence for people.
    pub description: String,
    /// The fit, when the parameters were fitted to this data.
    pub fit: Option<FitReport>,
}

/// The baseline plus `effects` (`what` names them in an error), calibrated to `table`.
pub fn calibrated(table: &Table, effects: &[&str], what: &str) -> Result<Chosen, InputError> {
    let spec = spec_from_names(effects.iter().copied(), what)?;
    let fitted = calibrate(&spec, &Params::defaults(&spec), table)?;
    Ok(Chosen {
        rom: Rom {
            spec,
            params: fitted.params,
        },
        source: "calibrated".into(),
        description: format!(
            "{}, calibrated to {} ({} rows)",
            describe(&spec),
            table.path.display(),
            table.rows.len()
        ),
        fit: Some(fitted),
    })
}

/// The ROM saved in `file`, as fitted (not calibrated to `table`).
pub fn as_fitted(rom: Rom, file: &str, table: &Table) -> Chosen {
    let description = format!(
        "{} from {file}, as fitted (not calibrated to {})",
        describe(&rom.spec),
        table.path.display()
    );
    Chosen {
        rom,
        source: format!("rom:{file}"),
        description,
        fit: None,
    }
}

/// The ROM saved in `file` with `extra` effects added (`what` names them in an error),
/// refitted to `table` starting from its own parameters.
pub fn recalibrated(
    rom: &Rom,
    file: &str,
    extra: &[&str],
    table: &Table,
    what: &str,
) -> Result<Chosen, InputError> {
    let mut names: Vec<&str> = rom.spec.effects().map(|i| CATALOGUE[i].name()).collect();
    names.extend(extra);
    let spec = spec_from_names(names, what)?;
    let start = rockjoint_core::diagnose::select::extend(&rom.spec, &rom.params, &spec);
    let fitted = calibrate(&spec, &start, table)?;
    Ok(Chosen {
        rom: Rom {
            spec,
            params: fitted.params,
        },
        source: format!("rom:{file}+calibrated"),
        description: format!(
            "{} from {file}, recalibrated to {} ({} rows)",
            describe(&spec),
            table.path.display(),
            table.rows.len()
        ),
        fit: Some(fitted),
    })
}
