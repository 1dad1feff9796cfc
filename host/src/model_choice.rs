//! Which model `compare` and `diagnose` score, and the residual trends they report.
//!
//! Without `--model`: the baseline plus `--effects`, calibrated to the measurements
//! themselves (the question is "can this model explain the data?"). With `--model
//! rom.json`: the ROM as fitted from DEM runs ("do the simulations predict the lab?");
//! `--calibrate` refits its parameters to the measurements, and `--effects` (which needs
//! `--calibrate`) adds effects to it.

use crate::InputError;
use clap::Args;
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::fit::FitReport;
use rockjoint_core::rom::Params;
use rockjoint_run::measurements::Table;
use rockjoint_run::rom_file::{self, spec_from_names, Rom};
use rockjoint_run::rom_model::{calibrate, describe, effect_names};
use std::path::PathBuf;

/// Options naming the model and the data.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelArgs {
    /// Strength table (CSV, docs/measurements.md).
    #[arg(long, value_name = "FILE.csv")]
    pub measurements: PathBuf,
    /// Effects added to the baseline (comma-separated; see `rockjoint effects`); with
    /// --model dem, DEM micro-effects (bond_fatigue, joint_dilation).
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
        let data = table.path.display();
        match &self.model {
            None => {
                if self.calibrate {
                    return Err(InputError(
                        "--calibrate: only with --model (without it the model is always calibrated)"
                            .into(),
                    ));
                }
                let spec = spec_from_names(extra, "--effects")?;
                let fitted = calibrate(&spec, &Params::defaults(&spec), table)?;
                Ok(Chosen {
                    rom: Rom {
                        spec,
                        params: fitted.params,
                    },
                    source: "calibrated".into(),
                    description: format!(
                        "{}, calibrated to {data} ({} rows)",
                        describe(&spec),
                        table.rows.len()
                    ),
                    fit: Some(fitted),
                })
            }
            Some(path) => {
                let (rom, _) = rom_file::load(path)?;
                let file = path.display();
                if !extra.is_empty() && !self.calibrate {
                    return Err(InputError(
                        "--effects with --model: the added effects have no fitted parameters; add --calibrate".into(),
                    ));
                }
                let mut names: Vec<&str> =
                    rom.spec.effects().map(|i| CATALOGUE[i].name()).collect();
                names.extend(extra);
                let spec = spec_from_names(names, "--effects")?;
                if !self.calibrate {
                    return Ok(Chosen {
                        rom,
                        source: format!("rom:{file}"),
                        description: format!(
                            "{} from {file}, as fitted (not calibrated to {data})",
                            describe(&spec)
                        ),
                        fit: None,
                    });
                }
                let start = rockjoint_core::diagnose::select::extend(&rom.spec, &rom.params, &spec);
                let fitted = calibrate(&spec, &start, table)?;
                Ok(Chosen {
                    rom: Rom {
                        spec,
                        params: fitted.params,
                    },
                    source: format!("rom:{file}+calibrated"),
                    description: format!(
                        "{} from {file}, recalibrated to {data} ({} rows)",
                        describe(&spec),
                        table.rows.len()
                    ),
                    fit: Some(fitted),
                })
            }
        }
    }
}
