//! The options the commands share: the specimen's (`--angle`, `--resolution`, `--config`,
//! `--effects`, ...) and a single run's (`--out`, `--max-disp-mm`, `--checkpoint-every`),
//! checked here into the run library's [`RunParams`].

use crate::InputError;
use clap::Args;
use rockjoint_core::params::{CycleJump, Reversal, RunParams};
use rockjoint_run::options::{self, Field, OptionError, SpecimenOptions};
use rockjoint_run::packing_cache::PackingCache;
use std::path::PathBuf;

/// Options shared by the commands that build a specimen.
#[derive(Args, Debug, Clone)]
pub struct SpecimenArgs {
    /// Primary asperity angle i_w in degrees, 0 <= a < 75 (0 = planar joint).
    #[arg(long, allow_negative_numbers = true)]
    pub angle: Option<f64>,
    /// Constant normal stress in MPa (> 0).
    #[arg(long = "normal-stress", allow_negative_numbers = true)]
    pub normal_stress: Option<f64>,
    /// coarse (~1/16 of the paper's 20,316 particles), graded (coarse with a medium band about
    /// the joint), medium (~1/4), paper, or a radius factor.
    #[arg(long)]
    pub resolution: Option<String>,
    /// A graded specimen: finer discs in a band about the joint (its teeth and a margin),
    /// at this resolution (medium, paper, or a radius factor no larger than --resolution's);
    /// none for a uniform specimen.
    #[arg(long)]
    pub band: Option<String>,
    /// The fine band's margin beyond the teeth on each side, in mm (default 5).
    #[arg(long = "band-margin-mm")]
    pub band_margin_mm: Option<f64>,
    /// Seed of the packing and of the bond-strength scatter.
    #[arg(long)]
    pub seed: Option<u64>,
    /// TOML file with any parameter of docs/design.md (defaults: the calibrated set,
    /// docs/calibration.md; the paper's Tables 3-4: data/paper-parameters.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub packing_cache: PackingCacheArgs,
    /// DEM micro-effects to switch on, comma separated: bond_fatigue, joint_dilation,
    /// joint_wear (parameters in the config's [effects.NAME]).
    #[arg(long, value_delimiter = ',')]
    pub effects: Option<Vec<String>>,
}

/// Where generated packings are kept (`rockjoint_run::packing_cache`).
#[derive(Args, Debug, Clone, Default)]
pub struct PackingCacheArgs {
    /// Where generated packings are cached (default: ~/.cache/rockjoint).
    #[arg(long = "cache-dir")]
    pub cache_dir: Option<PathBuf>,
    /// Do not read or write the packing cache.
    #[arg(long = "no-cache")]
    pub no_cache: bool,
}

impl PackingCacheArgs {
    /// The cache these options name; none with `--no-cache`.
    pub fn open(&self) -> Option<PackingCache> {
        (!self.no_cache).then(|| {
            PackingCache::new(
                self.cache_dir
                    .clone()
                    .unwrap_or_else(PackingCache::default_dir),
            )
        })
    }
}

/// How a cyclic test reverses (`--reversal`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ReversalArg {
    /// The velocity swings over ramp_steps / 4 steps and the frame slows near a bound.
    Smooth,
    /// The paper's (section 4.4): +v to -v from one step to the next.
    Instant,
}

/// Whether settled cycles may be skipped (`--cycle-jump`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CycleJumpArg {
    /// Every cycle simulated (the reference).
    Off,
    /// Once a cycle repeats the one before, extrapolate the discs' wear over as many
    /// cycles as keep each disc's damage step within 1 % (docs/cli.md).
    Auto,
}

/// Which direct peak the cyclic amplitude A is a fraction of (`--amplitude-of`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AmplitudeOf {
    /// The simulated specimen's own direct peak (a direct run of the same packing first).
    Specimen,
    /// The lab's mean peak of the case (the bundled Table 2), as the paper's text has it.
    Lab,
}

impl AmplitudeOf {
    pub fn name(self) -> &'static str {
        match self {
            AmplitudeOf::Specimen => "specimen",
            AmplitudeOf::Lab => "lab",
        }
    }
}

/// Options of the cyclic protocol shared by `cyclic` and `paper`.
#[derive(Args, Debug, Clone, Default)]
pub struct CyclicProtocolArgs {
    /// How the frame reverses at a bound: smooth (the default: no stress wave) or instant
    /// (the paper's). Overrides the config's `loading.reversal`.
    #[arg(long, value_enum)]
    pub reversal: Option<ReversalArg>,
    /// The direct peak A refers to: specimen (its own direct run, the default) or lab (the
    /// measured mean of its case in Table 2).
    #[arg(long = "amplitude-of", value_enum)]
    pub amplitude_of: Option<AmplitudeOf>,
    /// Skip settled cycles by extrapolation: off (every cycle simulated; the default of
    /// `cyclic`) or auto (the default of `paper`). Overrides the config's
    /// `loading.cycle_jump`.
    #[arg(long = "cycle-jump", value_enum)]
    pub cycle_jump: Option<CycleJumpArg>,
}

impl CyclicProtocolArgs {
    /// Sets `loading.reversal` from `--reversal` and `loading.cycle_jump` from
    /// `--cycle-jump` (the config's or the default otherwise).
    pub fn apply(&self, p: &mut RunParams) {
        if let Some(r) = self.reversal {
            p.loading.reversal = match r {
                ReversalArg::Smooth => Reversal::Smooth,
                ReversalArg::Instant => Reversal::Instant,
            };
        }
        if let Some(j) = self.cycle_jump {
            p.loading.cycle_jump = match j {
                CycleJumpArg::Off => CycleJump::Off,
                CycleJumpArg::Auto => CycleJump::Auto,
            };
        }
    }

    /// `--amplitude-of`, specimen when not given.
    pub fn amplitude_of(&self) -> AmplitudeOf {
        self.amplitude_of.unwrap_or(AmplitudeOf::Specimen)
    }

    /// The options given (for [`refuse_with_resume`]).
    pub fn given(&self) -> Vec<(bool, &'static str)> {
        vec![
            (self.reversal.is_some(), "--reversal"),
            (self.amplitude_of.is_some(), "--amplitude-of"),
            (self.cycle_jump.is_some(), "--cycle-jump"),
        ]
    }
}

/// The lab's mean direct peak (MPa) of the case at this angle and normal stress in the
/// bundled Table 2; an error naming the cases it has otherwise.
pub fn lab_peak_mpa(p: &RunParams) -> Result<f64, InputError> {
    let (angle, sigma) = (p.specimen.angle_deg, p.loading.normal_stress_pa * 1e-6);
    let cases = crate::table2::table2_cases();
    cases
        .iter()
        .find(|c| (c.angle_deg - angle).abs() < 1e-9 && (c.normal_stress_mpa - sigma).abs() < 1e-9)
        .map(|c| c.measured_mpa)
        .ok_or_else(|| {
            let have: Vec<String> = cases
                .iter()
                .map(|c| format!("{} deg / {} MPa", c.angle_deg, c.normal_stress_mpa))
                .collect();
            InputError(format!(
                "--amplitude-of lab: Table 2 has no direct peak at {angle} deg / {sigma} MPa \
                 (it has {}); give --peak-mpa or --amplitude-of specimen",
                have.join(", ")
            ))
        })
}

/// Switches on the named DEM micro-effects (`--effects`).
pub fn apply_effects(p: &mut RunParams, names: &[String]) -> Result<(), InputError> {
    rockjoint_run::config::apply_effects(p, names)
        .map_err(|e| InputError(format!("--effects: {e}")))
}

/// Options shared by the commands that run one test into a directory.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Shear displacement at which the test stops, in mm (default 10).
    #[arg(long = "max-disp-mm", allow_negative_numbers = true)]
    pub max_disp_mm: Option<f64>,
    /// Output directory (must be new or empty unless --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace the results in an existing non-empty --out directory.
    #[arg(long)]
    pub force: bool,
    /// Save the whole state to `checkpoint-latest.rjck` in --out every this many steps
    /// (at the first curve row past each multiple), to resume an interrupted run with
    /// --resume.
    #[arg(long = "checkpoint-every")]
    pub checkpoint_every: Option<u64>,
}

/// Name of the periodic checkpoint (`--checkpoint-every`), replaced at each save.
pub const LATEST_CHECKPOINT_FILE: &str = "checkpoint-latest.rjck";

impl RunArgs {
    /// `--checkpoint-every`, checked.
    pub fn checkpoint_every(&self) -> Result<Option<u64>, InputError> {
        match self.checkpoint_every {
            Some(0) => Err(InputError(
                "--checkpoint-every: must be at least 1 step".into(),
            )),
            n => Ok(n),
        }
    }
}

/// Refuses, with `--resume`, the options whose values come from the checkpoint.
pub fn refuse_with_resume(given: &[(bool, &str)], allowed: &str) -> Result<(), InputError> {
    match given.iter().find(|(g, _)| *g) {
        Some((_, flag)) => Err(InputError(format!(
            "{flag}: not allowed with --resume (the test's parameters come from the \
             checkpoint; only {allowed} apply)"
        ))),
        None => Ok(()),
    }
}

impl SpecimenArgs {
    /// The specimen options given (for [`refuse_with_resume`]; not --threads).
    pub fn given(&self) -> Vec<(bool, &'static str)> {
        vec![
            (self.angle.is_some(), "--angle"),
            (self.normal_stress.is_some(), "--normal-stress"),
            (self.resolution.is_some(), "--resolution"),
            (self.band.is_some(), "--band"),
            (self.band_margin_mm.is_some(), "--band-margin-mm"),
            (self.seed.is_some(), "--seed"),
            (self.config.is_some(), "--config"),
            (self.effects.is_some(), "--effects"),
        ]
    }
}

/// The flag that sets each option, to name it in an error.
fn flag(field: Field) -> &'static str {
    match field {
        Field::Angle => "--angle",
        Field::NormalStress => "--normal-stress",
        Field::Resolution => "--resolution",
        Field::Band => "--band",
        Field::BandMargin => "--band-margin-mm",
        Field::Threads => "--threads",
        Field::Effects => "--effects",
        Field::MaxDisp => "--max-disp-mm",
        Field::Config => "--config",
    }
}

/// A bad option as the CLI reports it: the flag, then the reason (a configuration file's
/// error names the file itself).
pub fn option_error(e: OptionError) -> InputError {
    match e.field {
        Field::Config => InputError(e.reason),
        f => InputError(format!("{}: {}", flag(f), e.reason)),
    }
}

/// Parses `--resolution`.
pub fn parse_resolution(s: &str) -> Result<(f64, String), InputError> {
    options::parse_resolution(s).map_err(option_error)
}

/// The parameter set `--resolution` starts from, and its name.
pub fn resolution_base(s: &str) -> Result<(RunParams, String), InputError> {
    options::resolution_base(s).map_err(option_error)
}

impl SpecimenArgs {
    /// The run parameters: defaults, then `--config`, then the flags
    /// ([`SpecimenOptions::params`]).
    pub fn params(&self) -> Result<(RunParams, String), InputError> {
        SpecimenOptions {
            angle_deg: self.angle,
            normal_stress_mpa: self.normal_stress,
            resolution: self.resolution.clone(),
            band: self.band.clone(),
            band_margin_mm: self.band_margin_mm,
            seed: self.seed,
            config: self.config.clone(),
            effects: self.effects.clone(),
            max_disp_mm: None,
            threads: self.threads,
        }
        .params()
        .map_err(option_error)
    }

    pub fn cache(&self) -> Option<PackingCache> {
        self.packing_cache.open()
    }
}

/// Applies `--max-disp-mm`.
pub fn set_max_disp(p: &mut RunParams, max_disp_mm: Option<f64>) -> Result<(), InputError> {
    options::set_max_disp(p, max_disp_mm).map_err(option_error)
}
