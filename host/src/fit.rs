//! `rockjoint fit`: fits the ROM to a table of runs and saves it.
//!
//! With `--effects`, those effects; without, forward selection: starting from the
//! baseline, the effect `diagnose` finds missing is added, again and again, until none is.

use crate::io::output::write_atomic;
use crate::InputError;
use clap::Args;
use rockjoint_core::diagnose::VerdictKind;
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::{ModelSpec, Params};
use rockjoint_run::measurements::Table;
use rockjoint_run::rom_file::{spec_from_names, Provenance, Rom};
use rockjoint_run::rom_model::{calibrate, describe, effect_names};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct FitArgs {
    /// Table of runs (the measurement CSV format; `rockjoint sweep` writes one).
    #[arg(long, value_name = "TABLE.csv")]
    pub runs: PathBuf,
    /// Where to save the model.
    #[arg(long, value_name = "rom.json")]
    pub out: PathBuf,
    /// Effects of the model (comma-separated) [default: chosen by forward selection].
    #[arg(long, value_name = "A,B")]
    pub effects: Option<String>,
    /// Replace an existing --out file.
    #[arg(long)]
    pub force: bool,
}

/// Forward selection with `diagnose` until no effect is missing (its verdict, peak and
/// residual strength judged apart).
pub fn select(table: &Table) -> Result<ModelSpec, InputError> {
    let mut spec = ModelSpec::BASELINE;
    loop {
        let r = rockjoint_run::diagnosis::report_with(&spec, None, "forward selection", table)?;
        let found = (r.verdict.kind == VerdictKind::MissingEffect.as_str())
            .then_some(r.verdict.effect.as_deref())
            .flatten()
            .and_then(|name| spec.index_of(name));
        match found {
            Some(i) => {
                eprintln!("adding {}: {}", CATALOGUE[i].name(), r.verdict.explanation);
                spec = spec
                    .with(i)
                    .map_err(|e| InputError(format!("{}: {e}", table.path.display())))?;
            }
            None => return Ok(spec),
        }
    }
}

pub fn run(args: &FitArgs) -> anyhow::Result<()> {
    if args.out.exists() && !args.force {
        return Err(InputError(format!(
            "--out {}: exists (use --force to replace it)",
            args.out.display()
        ))
        .into());
    }
    let table = Table::read(&args.runs)?;
    let spec = match &args.effects {
        Some(list) => spec_from_names(effect_names(Some(list)), "--effects")?,
        None => select(&table)?,
    };
    let fitted = calibrate(&spec, &Params::defaults(&spec), &table)?;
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
    write_atomic(&args.out, serde_json::to_string_pretty(&saved)?.as_bytes())?;
    println!("model: {}", describe(&spec));
    print!("{}", saved.params_table());
    println!(
        "RMSE {:.3} MPa over {} data points; saved {}",
        fitted.rmse(),
        fitted.points,
        args.out.display()
    );
    Ok(())
}
