//! `rockjoint`: DEM shear tests of rock joints with two-order triangular asperities.

use clap::{Parser, Subcommand};
use rockjoint_cli::InputError;

#[derive(Parser)]
#[command(
    name = "rockjoint",
    version,
    about = "Deterministic DEM of rock joints under CNL shear, a reduced-order strength model, and model-vs-measurement diagnosis"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// CNL direct shear test of a two-order asperity joint (paper section 4.3).
    Shear(rockjoint_cli::shear::ShearArgs),
    /// Pre-peak cyclic shear under CNL, then monotonic shear (paper section 4.4).
    Cyclic(rockjoint_cli::cyclic::CyclicArgs),
    /// The paper's programme: Table 2 direct cases and cyclic series, vs the measurements.
    Paper(rockjoint_cli::paper::PaperArgs),
    /// Many runs from a plan (TOML) into one strength table; `sweep merge` joins shards.
    Sweep(rockjoint_cli::sweep::SweepArgs),
    /// Fit micro-parameters to laboratory targets (TOML) over many packings, and validate.
    Calibrate(rockjoint_cli::calibrate::CalibrateArgs),
    /// The catalogue of ROM effects, each explained.
    Effects,
    /// Model vs measurement: where does the model fail?
    Compare(rockjoint_cli::compare::CompareArgs),
    /// Which physical effect is the model missing?
    Diagnose(rockjoint_cli::diagnose::DiagnoseArgs),
    /// The error, model revision after model revision.
    Ledger(rockjoint_cli::ledger::LedgerArgs),
    /// Fit the ROM to a table of runs and save it.
    Fit(rockjoint_cli::fit::FitArgs),
    /// Predict peak and residual strength from a saved ROM.
    Predict(rockjoint_cli::predict::PredictArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Shear(args) => rockjoint_cli::shear::run(args),
        Command::Cyclic(args) => rockjoint_cli::cyclic::run(args),
        Command::Paper(args) => rockjoint_cli::paper::run(args),
        Command::Sweep(args) => rockjoint_cli::sweep::run(args),
        Command::Calibrate(args) => rockjoint_cli::calibrate::run(args),
        Command::Effects => rockjoint_cli::effects::run(),
        Command::Compare(args) => rockjoint_cli::compare::run(args),
        Command::Diagnose(args) => rockjoint_cli::diagnose::run(args),
        Command::Ledger(args) => rockjoint_cli::ledger::run(args),
        Command::Fit(args) => rockjoint_cli::fit::run(args),
        Command::Predict(args) => rockjoint_cli::predict::run(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        let usage = e.downcast_ref::<InputError>().is_some()
            || e.downcast_ref::<rockjoint_run::RunError>()
                .is_some_and(|r| r.is_input());
        std::process::exit(if usage { 2 } else { 1 });
    }
}
