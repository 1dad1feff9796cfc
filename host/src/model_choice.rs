//! Which model `compare` and `diagnose` score, and the residual trends they report.
//!
//! Without `--model`: the baseline plus `--effects`, calibrated to the measurements
//! themselves (the question is "can this model explain the data?"). With `--model
//! rom.json`: the ROM as fitted from DEM runs ("do the simulations predict the lab?");
//! `--calibrate` refits its parameters to the measurements, and `--effects` (which needs
//! `--calibrate`) adds effects to it.

use crate::InputError;
use clap::Args;
use rockjoint_run::measurements::Table;
use rockjoint_run::model_choice::{self, Chosen};
use rockjoint_run::rom_file;
use rockjoint_run::rom_model::effect_names;
use std::path::PathBuf;

/// Options naming the model and the data.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelArgs {
    /// Strength table (CSV, docs/measurements.md).
    #[arg(long, value_name = "FILE.csv")]
    pub measurements: PathBuf,
    /// Effects added to the baseline (comma-separated; see `rockjoint effects`); with
    /// --model dem, DEM micro-effects (bond_fatigue, joint_dilation, joint_wear).
    #[arg(long, value_name = "A,B")]
    pub effects: Option<String>,
    /// A ROM saved by `rockjoint fit` (used as it is unless --calibrate), or `dem`: the
    /// DEM itself runs every test of the table.
    #[arg(long, value_name = "rom.json|dem")]
    pub model: Option<PathBuf>,
    /// Refit the --model's parameters to the measurements.
    #[arg(long)]
    pub calibrate: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Options of `--model dem`.
    #[command(flatten)]
    pub dem: crate::dem_model::DemArgs,
}

impl ModelArgs {
    /// `--model dem`: the DEM is the model (a file named `dem` is `./dem`).
    pub fn is_dem(&self) -> bool {
        self.model.as_deref() == Some(std::path::Path::new(crate::dem_model::DEM))
    }

    /// The DEM's options are errors with a ROM.
    pub fn refuse_dem_options(&self) -> Result<(), InputError> {
        match self.dem.first_given() {
            Some(flag) => Err(InputError(format!(
                "{flag}: an option of --model dem (the ROM runs no simulation)"
            ))),
            None => Ok(()),
        }
    }

    pub fn table(&self) -> Result<Table, InputError> {
        Table::read(&self.measurements)
    }

    /// The model to score, calibrated or not as the options say.
    pub fn choose(&self, table: &Table) -> Result<Chosen, InputError> {
        let extra = effect_names(self.effects.as_deref());
        match &self.model {
            None => {
                if self.calibrate {
                    return Err(InputError(
                        "--calibrate: only with --model (without it the model is always calibrated)"
                            .into(),
                    ));
                }
                model_choice::calibrated(table, &extra, "--effects")
            }
            Some(path) => {
                let (rom, _) = rom_file::load(path)?;
                let file = path.display().to_string();
                if !extra.is_empty() && !self.calibrate {
                    return Err(InputError(
                        "--effects with --model: the added effects have no fitted parameters; add --calibrate".into(),
                    ));
                }
                if self.calibrate {
                    model_choice::recalibrated(&rom, &file, &extra, table, "--effects")
                } else {
                    Ok(model_choice::as_fitted(rom, &file, table))
                }
            }
        }
    }
}
