//! `rockjoint`: DEM shear tests of rock joints with two-order triangular asperities.

use clap::{Parser, Subcommand};
use rockjoint::UsageError;

#[derive(Parser)]
#[command(
    name = "rockjoint",
    version,
    about = "Deterministic DEM of rock joints under CNL shear"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// CNL direct shear test of a two-order asperity joint (paper section 4.3).
    Shear(rockjoint::shear::ShearArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Shear(args) => rockjoint::shear::run(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        let usage = e.downcast_ref::<UsageError>().is_some();
        std::process::exit(if usage { 2 } else { 1 });
    }
}
