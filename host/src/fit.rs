//! `rockjoint fit`: fits the ROM to a table of runs and saves it.
//!
//! With `--effects`, those effects; without, forward selection: starting from the
//! baseline, the effect `diagnose` finds missing is added, again and again, until none is.

use crate::io::output::write_atomic;
use crate::InputError;
use clap::Args;
use rockjoint_run::measurements::Table;
use rockjoint_run::rom_file::{HeldOut, Rom};
use rockjoint_run::rom_fit::{self, Fitted};
use rockjoint_run::rom_model::describe;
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
    /// Leave out of the fit the rows whose condition COLUMN (angle_deg, normal_stress_mpa,
    /// amplitude or cycles) has one of the values, and report the model's error on them
    /// (saved in the model's `held_out`), e.g. `normal_stress_mpa=3` or `cycles=200,500`.
    #[arg(long, value_name = "COLUMN=V[,V]")]
    pub hold_out: Option<String>,
    /// Replace an existing --out file.
    #[arg(long)]
    pub force: bool,
}

/// A `--hold-out` choice: the column and its values.
struct HoldOutChoice {
    column: &'static str,
    values: Vec<f64>,
}

const HOLD_OUT_COLUMNS: [&str; 4] = ["angle_deg", "normal_stress_mpa", "amplitude", "cycles"];

fn parse_hold_out(text: &str) -> Result<HoldOutChoice, InputError> {
    let err = |why: String| InputError(format!("--hold-out `{text}`: {why}"));
    let (name, list) = text
        .split_once('=')
        .ok_or_else(|| err("expected COLUMN=V[,V...]".into()))?;
    let column = HOLD_OUT_COLUMNS
        .iter()
        .copied()
        .find(|c| *c == name.trim())
        .ok_or_else(|| {
            err(format!(
                "the column must be one of {}",
                HOLD_OUT_COLUMNS.join(", ")
            ))
        })?;
    let values = list
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(format!("`{v}` is not a number")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(HoldOutChoice { column, values })
}

impl HoldOutChoice {
    fn holds(&self, o: &rockjoint_core::rom::Observation) -> bool {
        let c = &o.condition;
        let x = match self.column {
            "angle_deg" => c.angle_deg,
            "normal_stress_mpa" => c.normal_stress_mpa,
            "amplitude" => c.amplitude,
            _ => c.cycles,
        };
        // Table values are parsed from decimal text as the option's are: equal bits.
        self.values.contains(&x)
    }
}

/// The error of `rom` on the held-out rows `table`.
fn held_out_error(rom: &Rom, h: &HoldOutChoice, table: &Table) -> HeldOut {
    let errors: Vec<(f64, f64)> = table
        .rows
        .iter()
        .map(|r| {
            let o = &r.observation;
            let p = rockjoint_core::rom::model::predict(&rom.spec, &rom.params, &o.condition);
            (
                p.peak_mpa - o.peak_mpa,
                100.0 * (p.peak_mpa - o.peak_mpa) / o.peak_mpa,
            )
        })
        .collect();
    let n = errors.len().max(1) as f64;
    HeldOut {
        column: h.column.into(),
        values: h.values.clone(),
        rows: errors.len(),
        peak_rmse_mpa: (errors.iter().map(|e| e.0 * e.0).sum::<f64>() / n).sqrt(),
        peak_mean_abs_error_pct: errors.iter().map(|e| e.1.abs()).sum::<f64>() / n,
        peak_max_abs_error_pct: errors.iter().map(|e| e.1.abs()).fold(0.0, f64::max),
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
    let hold_out = args.hold_out.as_deref().map(parse_hold_out).transpose()?;
    let (fit_rows, held) = match &hold_out {
        None => (table, None),
        Some(h) => {
            let out: Vec<bool> = table.rows.iter().map(|r| h.holds(&r.observation)).collect();
            let held = table.subset(&out);
            let kept = table.subset(&out.iter().map(|o| !o).collect::<Vec<_>>());
            if held.rows.is_empty() || kept.rows.is_empty() {
                return Err(InputError(format!(
                    "--hold-out {}: leaves {} rows to fit and {} to hold out; both need some",
                    args.hold_out.as_deref().unwrap_or_default(),
                    kept.rows.len(),
                    held.rows.len()
                ))
                .into());
            }
            (kept, Some(held))
        }
    };
    let mut fitted = fit_table(&fit_rows, args.effects.as_deref())?;
    if let (Some(h), Some(held)) = (&hold_out, &held) {
        fitted.saved.held_out = Some(held_out_error(&fitted.rom, h, held));
    }
    write_atomic(
        &args.out,
        serde_json::to_string_pretty(&fitted.saved)?.as_bytes(),
    )?;
    println!("model: {}", describe(&fitted.rom.spec));
    print!("{}", fitted.saved.params_table());
    println!(
        "RMSE {:.3} MPa over {} data points; saved {}",
        fitted.rmse_mpa,
        fitted.points,
        args.out.display()
    );
    if let Some(h) = &fitted.saved.held_out {
        println!(
            "held out ({} in {:?}): {} rows, peak RMSE {:.3} MPa, error mean {:.1} %, largest {:.1} %",
            h.column, h.values, h.rows, h.peak_rmse_mpa, h.peak_mean_abs_error_pct, h.peak_max_abs_error_pct
        );
    }
    Ok(())
}

/// Fits the ROM with `effects` (comma-separated names), or those forward selection
/// chooses, to `table`, showing each effect selection adds on stderr.
pub fn fit_table(table: &Table, effects: Option<&str>) -> Result<Fitted, InputError> {
    let fitted = rom_fit::fit_table(table, effects, "--effects")?;
    for a in &fitted.added {
        eprintln!("adding {}: {}", a.effect, a.explanation);
    }
    Ok(fitted)
}
