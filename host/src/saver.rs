//! Saving a run's state into its output directory: the checkpoint a `--resume` continues
//! from.

use crate::io::output::OutputDir;
use rockjoint_core::params::RunParams;
use rockjoint_run::checkpoint::Checkpoint;
use rockjoint_run::shear_test::ShearTest;
use rockjoint_run::specimen::Specimen;

/// Where and how often a run saves its state.
pub struct Saver<'a> {
    pub out: &'a OutputDir,
    pub params: &'a RunParams,
    pub resolution: &'a str,
    /// `--checkpoint-every`.
    pub every: Option<u64>,
}

impl Saver<'_> {
    /// Saves `test` on `spec` as `name` in the output directory.
    pub fn save(&self, spec: &mut Specimen, name: &str, test: ShearTest) -> anyhow::Result<()> {
        self.out.create()?;
        Checkpoint::capture(spec, self.params, self.resolution, test)
            .save(&self.out.path().join(name))?;
        Ok(())
    }
}
