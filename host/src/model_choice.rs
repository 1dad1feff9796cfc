//! Which model `compare` and `diagnose` score, and the residual trends they report.
//!
//! Without `--model`: the baseline plus `--effects`, calibrated to the measurements
//! themselves (the question is "can this model explain the data?"). With `--model
//! rom.json`: the ROM as fitted from DEM runs ("do the simulations predict the lab?");
//! `--calibrate` refits its parameters to the measurements, and `--effects` (which needs
//! `--calibrate`) adds effects to it.

use crate::io::measurements::Table;
use crate::io::rom_file::{self, spec_from_names, Rom};
use crate::UsageError;
use clap::Args;
use rockjoint_core::diagnose::{trend, Trend};
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::fit::{fit, FitOptions, FitReport};
use rockjoint_core::rom::model::predict;
use rockjoint_core::rom::{ModelSpec, Params};
use std::path::PathBuf;

/// Options naming the model and the data.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelArgs {
    /// Strength table (CSV, DESIGN.md section 5).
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
pub fn calibrate(spec: &ModelSpec, start: &Params, table: &Table) -> Result<FitReport, UsageError> {
    let options = FitOptions {
        explore: *spec,
        ..FitOptions::default()
    };
    fit(spec, &table.observations(), start, &options)
        .map_err(|e| UsageError(format!("{}: {e}", table.path.display())))
}

impl ModelArgs {
    /// `--model dem`: the DEM is the model (a file named `dem` is `./dem`).
    pub fn is_dem(&self) -> bool {
        self.model.as_deref() == Some(std::path::Path::new(crate::dem_model::DEM))
    }

    /// The DEM's options are errors with a ROM.
    pub fn refuse_dem_options(&self) -> Result<(), UsageError> {
        match self.dem.first_given() {
            Some(flag) => Err(UsageError(format!(
                "{flag}: an option of --model dem (the ROM runs no simulation)"
            ))),
            None => Ok(()),
        }
    }

    pub fn table(&self) -> Result<Table, UsageError> {
        Table::read(&self.measurements)
    }

    /// The model to score, calibrated or not as the options say.
    pub fn choose(&self, table: &Table) -> Result<Chosen, UsageError> {
        let extra = effect_names(self.effects.as_deref());
        let data = table.path.display();
        match &self.model {
            None => {
                if self.calibrate {
                    return Err(UsageError(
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
                    return Err(UsageError(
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

/// Trends of the peak residuals `e` (one per row) against the four condition columns and
/// every numeric extra column; `in_model` says which columns the model reads.
pub fn trends_of(e: &[f64], in_model: impl Fn(&str) -> bool, table: &Table) -> Vec<CovariateTrend> {
    let conditions: [(&str, fn(&crate::io::measurements::Row) -> f64); 4] = [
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
