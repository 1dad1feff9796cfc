//! `rockjoint diagnose`: which physical effect is the model missing?
//!
//! The current model is the baseline plus `--effects`, a `--model` ROM (refitted from its
//! parameters), or `--model dem`. The report (candidates ranked by AICc and 10-fold
//! cross-validated RMSE, peak and residual strength judged apart against the noise floor,
//! column terms, the verdict and its decision path) is the run library's
//! ([`rockjoint_run::diagnosis`]) for a ROM and [`rockjoint_run::dem_model::search`]'s for the
//! DEM; this module reads the options and prints it.

use crate::model_choice::ModelArgs;
use crate::InputError;
use clap::Args;
use rockjoint_core::diagnose;
use rockjoint_core::rom::effects::CATALOGUE;
use rockjoint_core::rom::{ModelSpec, Params};
use rockjoint_run::diagnosis::{report_full, Report};
use rockjoint_run::measurements::Table;
use rockjoint_run::rom_file::{self, spec_from_names};
use rockjoint_run::rom_model::effect_names;

#[derive(Args, Debug)]
pub struct DiagnoseArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The measurements' scatter, in % of the strength (one standard deviation), when
    /// you know it [default: from replicate tests, else from the residuals of the best fit].
    #[arg(long, value_name = "PCT")]
    pub noise_pct: Option<f64>,
}

fn current(args: &ModelArgs) -> Result<(ModelSpec, Option<Params>, String), InputError> {
    let extra = effect_names(args.effects.as_deref());
    match &args.model {
        None => Ok((
            spec_from_names(extra, "--effects")?,
            None,
            "calibrated".into(),
        )),
        Some(path) => {
            let (rom, _) = rom_file::load(path)?;
            let mut all: Vec<&str> = rom.spec.effects().map(|i| CATALOGUE[i].name()).collect();
            all.extend(extra);
            let spec = spec_from_names(all, "--effects")?;
            let start = diagnose::select::extend(&rom.spec, &rom.params, &spec);
            Ok((
                spec,
                Some(start),
                format!(
                    "from {}, recalibrated (diagnose always refits)",
                    path.display()
                ),
            ))
        }
    }
}

/// Pooled standard deviation of peak strength within groups of identical conditions.
pub fn report(args: &ModelArgs, table: &Table) -> Result<Report, InputError> {
    report_noise(args, None, table)
}

/// Diagnoses `table` with the model named by `args`; `noise_pct`: the scatter if known.
pub fn report_noise(
    args: &ModelArgs,
    noise_pct: Option<f64>,
    table: &Table,
) -> Result<Report, InputError> {
    let (spec, start, how) = current(args)?;
    report_full(&spec, start.as_ref(), &how, table, noise_pct)
}

/// Diagnoses `table` with the DEM (`--model dem`, [`rockjoint_run::dem_model::search`]).
pub fn dem_report(args: &ModelArgs, table: &Table) -> anyhow::Result<Report> {
    dem_report_noise(args, None, table)
}

/// [`dem_report`] with a known scatter (`--noise-pct`).
pub fn dem_report_noise(
    args: &ModelArgs,
    noise_pct: Option<f64>,
    table: &Table,
) -> anyhow::Result<Report> {
    rockjoint_run::diagnosis::noise_fraction(noise_pct)?;
    let names = rockjoint_run::rom_model::effect_names(args.effects.as_deref());
    let model = args.dem.model(&names)?;
    let bar = crate::progress::SimulationBar::new("diagnose --model dem");
    let r = rockjoint_run::dem_model::search::report(&model, table, noise_pct, &bar)?;
    bar.0.finish_and_clear();
    Ok(r)
}

/// `rockjoint diagnose`: the report of the model the arguments name, printed or as JSON.
pub fn run(args: &DiagnoseArgs) -> anyhow::Result<()> {
    let table = args.model.table()?;
    let r = if args.model.is_dem() {
        dem_report_noise(&args.model, args.noise_pct, &table)?
    } else {
        args.model.refuse_dem_options()?;
        report_noise(&args.model, args.noise_pct, &table)?
    };
    if args.model.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!("current model: {}", r.model.description);
    println!(
        "  RMSE {:.3} MPa, cross-validated {:.3} MPa",
        r.model.rmse_mpa, r.model.cv_rmse_mpa
    );
    println!();
    println!(
        "{:<28} {:>9} {:>9} {:>9} {:>8}  significant",
        "candidate effect", "RMSE", "CV RMSE", "dAICc", "CV rank"
    );
    for c in &r.candidates {
        println!(
            "{:<28} {:>9.3} {:>9.3} {:>9.1} {:>8}  {}{}",
            c.effect,
            c.rmse_mpa,
            c.cv_rmse_mpa,
            c.delta_ic,
            c.cv_rank,
            if c.significant { "yes" } else { "no" },
            c.fitted.as_ref().map_or(String::new(), |f| format!(
                "  (fitted {} = {})",
                f.param, f.label
            ))
        );
    }
    if !r.decision.is_empty() {
        println!();
        println!("how it was decided:");
        for line in &r.decision {
            println!("  {line}");
        }
    }
    if !r.column_terms.is_empty() {
        println!();
        println!(
            "{:<24} {:<9} {:>9} {:>9} {:>9}  size",
            "column term", "strength", "RMSE", "CV RMSE", "dAICc"
        );
        for c in &r.column_terms {
            println!(
                "{:<24} {:<9} {:>9.3} {:>9} {:>9.1}  {}",
                c.column,
                c.quantity,
                c.rmse_mpa,
                c.cv_rmse_mpa.map_or("-".into(), |v| format!("{v:.3}")),
                c.delta_ic,
                c.size
            );
        }
    }
    for note in &r.columns_skipped {
        println!("  skipped: {note}");
    }
    println!();
    println!("verdict: {}", r.verdict.explanation);
    if args.model.is_dem() {
        let fitted = r
            .candidates
            .iter()
            .find(|c| Some(&c.effect) == r.verdict.effect.as_ref())
            .and_then(|c| c.fitted.as_ref());
        if let (Some(e), Some(f)) = (&r.verdict.effect, fitted) {
            let (section, key) = f.param.rsplit_once('.').unwrap_or(("effects", &f.param));
            let value = if f.label.parse::<f64>().is_ok() {
                f.label.clone()
            } else {
                format!("\"{}\"", f.label)
            };
            let mut list = r.model.effects.clone();
            if e != "strength_scatter" {
                list.push(e.clone());
            }
            println!(
                "next: put `[{section}] {key} = {value}` in the config and run\n  rockjoint compare --measurements {} --model dem{} --config CONFIG.toml",
                args.model.measurements.display(),
                if list.is_empty() { String::new() } else { format!(" --effects {}", list.join(",")) }
            );
        }
        return Ok(());
    }
    // What to type next: the model with every effect named (a set is added together);
    // weak evidence names what to measure, not what to add.
    if r.verdict.kind == "missing_effect" && !r.verdict.effects.is_empty() {
        let mut list = r.model.effects.clone();
        list.extend(r.verdict.effects.iter().cloned());
        println!(
            "next: rockjoint compare --measurements {} --effects {}",
            args.model.measurements.display(),
            list.join(",")
        );
    }
    Ok(())
}
