//! The options of the DEM as the model of `compare` and `diagnose` (`--model dem`), into
//! the run library's [`DemModel`] (which runs the tests: [`rockjoint_run::dem_model`]).

use crate::args::SpecimenArgs;
use crate::InputError;
use clap::Args;
use rockjoint_run::dem_model::DemModel;
use std::path::PathBuf;

pub use rockjoint_run::dem_model::DEM;

/// Resolution of the DEM model unless `--resolution` says otherwise: a table has many
/// rows, and `paper` runs at coarse too (see docs/performance.md).
pub const DEFAULT_RESOLUTION: &str = "coarse";

/// Options of the DEM model (only with `--model dem`).
#[derive(Args, Debug, Clone, Default)]
pub struct DemArgs {
    /// With --model dem: coarse (default), graded, medium, paper or a radius factor.
    #[arg(long)]
    pub resolution: Option<String>,
    /// With --model dem: seed of the packing and the bond-strength scatter.
    #[arg(long)]
    pub seed: Option<u64>,
    /// With --model dem: run configuration (TOML), incl. the effects' parameters.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// With --model dem: shear displacement of every test, in mm (default 10).
    #[arg(long = "max-disp-mm", allow_negative_numbers = true)]
    pub max_disp_mm: Option<f64>,
    /// With --model dem: worker threads (default all cores; results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// With --model dem: where generated packings are cached.
    #[arg(long = "cache-dir")]
    pub cache_dir: Option<PathBuf>,
}

impl DemArgs {
    /// The first DEM option given, to refuse it without `--model dem`.
    pub fn first_given(&self) -> Option<&'static str> {
        [
            (self.resolution.is_some(), "--resolution"),
            (self.seed.is_some(), "--seed"),
            (self.config.is_some(), "--config"),
            (self.max_disp_mm.is_some(), "--max-disp-mm"),
            (self.threads.is_some(), "--threads"),
            (self.cache_dir.is_some(), "--cache-dir"),
        ]
        .iter()
        .find(|(given, _)| *given)
        .map(|(_, name)| *name)
    }

    /// The DEM model with the micro-effects `effects` switched on.
    pub fn model(&self, effects: &[&str]) -> Result<DemModel, InputError> {
        let sa = SpecimenArgs {
            angle: None,
            normal_stress: None,
            resolution: Some(
                self.resolution
                    .clone()
                    .unwrap_or_else(|| DEFAULT_RESOLUTION.into()),
            ),
            // A graded DEM model comes from its --config.
            band: None,
            band_margin_mm: None,
            seed: self.seed,
            config: self.config.clone(),
            threads: self.threads,
            packing_cache: crate::args::PackingCacheArgs {
                cache_dir: self.cache_dir.clone(),
                no_cache: false,
            },
            effects: None,
        };
        let (mut base, resolution) = sa.params()?;
        crate::args::set_max_disp(&mut base, self.max_disp_mm)?;
        DemModel::new(
            base,
            resolution,
            effects,
            self.config.clone(),
            self.threads.unwrap_or(0),
            sa.cache(),
        )
    }
}
