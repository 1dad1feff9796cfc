//! `rockjoint ledger`: the error, model revision after model revision.

use crate::io::output::write_atomic;
use crate::io::plot;
use clap::Args;
use rockjoint_run::ledger;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct LedgerArgs {
    /// Ledger file [default: rockjoint-ledger.csv in the current directory].
    #[arg(long, value_name = "FILE")]
    pub ledger: Option<PathBuf>,
    /// Where to draw the error per revision [default: the ledger's name with .svg].
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

pub fn run(args: &LedgerArgs) -> anyhow::Result<()> {
    let path = args
        .ledger
        .clone()
        .unwrap_or_else(|| PathBuf::from(ledger::DEFAULT_NAME));
    if !path.exists() {
        return Err(crate::InputError(format!(
            "{}: no ledger yet (every `rockjoint compare` appends to one; --ledger names another)",
            path.display()
        ))
        .into());
    }
    let entries = ledger::read(&path)?;
    println!(
        "{:>3}  {:<20}  {:<16}  {:<44} {:>9} {:>7}",
        "rev", "time (UTC)", "data", "effects", "RMSE MPa", "MAPE %"
    );
    let mut last: Option<f64> = None;
    for (i, e) in entries.iter().enumerate() {
        let data = std::path::Path::new(&e.data_file)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let change = last
            .map(|l| format!("  ({:+.0} %)", 100.0 * (e.rmse_mpa - l) / l))
            .unwrap_or_default();
        println!(
            "{:>3}  {:<20}  {:<16}  {:<44} {:>9.3} {:>7.1}{change}",
            i + 1,
            e.time_utc,
            data,
            e.effects,
            e.rmse_mpa,
            e.mape_pct
        );
        last = Some(e.rmse_mpa);
    }
    let svg_path = args
        .plot
        .clone()
        .unwrap_or_else(|| path.with_extension("svg"));
    let rmse: Vec<f64> = entries.iter().map(|e| e.rmse_mpa).collect();
    let labels: Vec<String> = entries.iter().map(|e| format!("  {}", e.effects)).collect();
    let svg = plot::revisions(
        "RMSE per model revision",
        "RMSE of peak strength (MPa)",
        &rmse,
        &labels,
    )?;
    write_atomic(&svg_path, svg.as_bytes())?;
    println!("plot: {}", svg_path.display());
    Ok(())
}
