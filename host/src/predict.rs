//! `rockjoint predict`: peak and residual strength from a saved ROM.

use crate::InputError;
use clap::Args;
use rockjoint_core::rom::model::predict;
use rockjoint_core::rom::Condition;
use rockjoint_run::rom_file;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PredictArgs {
    /// A model saved by `rockjoint fit`.
    #[arg(long, value_name = "rom.json")]
    pub rom: PathBuf,
    /// Primary asperity angle (deg).
    #[arg(long)]
    pub angle: f64,
    /// Normal stress (MPa).
    #[arg(long = "normal-stress")]
    pub normal_stress: f64,
    /// Cyclic amplitude, fraction of the direct peak (0 for direct shear).
    #[arg(long, default_value_t = 0.0)]
    pub amplitude: f64,
    /// Number of pre-peak cycles.
    #[arg(long, default_value_t = 0.0)]
    pub cycles: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &PredictArgs) -> anyhow::Result<()> {
    let (rom, _) = rom_file::load(&args.rom)?;
    let c = Condition {
        angle_deg: args.angle,
        normal_stress_mpa: args.normal_stress,
        amplitude: args.amplitude,
        cycles: args.cycles,
    };
    c.validate().map_err(|e| {
        let flag = match e.field {
            "angle_deg" => "--angle",
            "normal_stress_mpa" => "--normal-stress",
            "amplitude" => "--amplitude",
            _ => "--cycles",
        };
        InputError(format!("{flag}: {}", e.reason))
    })?;
    let p = predict(&rom.spec, &rom.params, &c);
    if args.json {
        println!(
            "{}",
            serde_json::json!({"peak_mpa": p.peak_mpa, "residual_mpa": p.residual_mpa})
        );
    } else {
        println!(
            "peak {:.3} MPa, residual {:.3} MPa ({} deg, {} MPa, A = {}, N = {})",
            p.peak_mpa, p.residual_mpa, args.angle, args.normal_stress, args.amplitude, args.cycles
        );
    }
    Ok(())
}
