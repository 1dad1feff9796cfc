//! `rockjoint`: DEM shear tests of rock joints with two-order triangular asperities.

use clap::{Parser, Subcommand};
use rockjoint::InputError;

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
    Shear(rockjoint::shear::ShearArgs),
    /// Pre-peak cyclic shear under CNL, then monotonic shear (paper section 4.4).
    Cyclic(rockjoint::cyclic::CyclicArgs),
    /// The paper's programme: Table 2 direct cases and cyclic series, vs the measurements.
    Paper(rockjoint::paper::PaperArgs),
    /// Many runs from a plan (TOML) into one strength table; `sweep merge` joins shards.
    Sweep(rockjoint::sweep::SweepArgs),
    /// The catalogue of ROM effects, each explained.
    Effects,
    /// Model vs measurement: where does the model fail?
    Compare(rockjoint::compare::CompareArgs),
    /// Which physical effect is the model missing?
    Diagnose(rockjoint::diagnose::DiagnoseArgs),
    /// The error, model revision after model revision.
    Ledger(rockjoint::ledger::LedgerArgs),
    /// Fit the ROM to a table of runs and save it.
    Fit(rockjoint::fit::FitArgs),
    /// Predict peak and residual strength from a saved ROM.
    Predict(rockjoint::predict::PredictArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Shear(args) => rockjoint::shear::run(args),
        Command::Cyclic(args) => rockjoint::cyclic::run(args),
        Command::Paper(args) => rockjoint::paper::run(args),
        Command::Sweep(args) => rockjoint::sweep::run(args),
        Command::Effects => rockjoint::effects::run(),
        Command::Compare(args) => rockjoint::compare::run(args),
        Command::Diagnose(args) => rockjoint::diagnose::run(args),
        Command::Ledger(args) => rockjoint::ledger::run(args),
        Command::Fit(args) => rockjoint::fit::run(args),
        Command::Predict(args) => rockjoint::predict::run(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        let usage = e.downcast_ref::<InputError>().is_some()
            || e.downcast_ref::<rockjoint_run::RunError>()
                .is_some_and(|r| r.is_input());
        std::process::exit(if usage { 2 } else { 1 });
    }
}
