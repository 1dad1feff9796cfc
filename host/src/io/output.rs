//! Result directories and atomic file writes.
//!
//! A run writes into a directory that is new or empty (or, with `--force`, replaces its
//! files), each file atomically ([`rockjoint_run::files`]).

use crate::InputError;
use std::path::{Path, PathBuf};

/// A directory results go to.
pub struct OutputDir {
    path: PathBuf,
}

impl OutputDir {
    /// Checks that `path` may be written: absent, empty, or `force`. Creates nothing yet.
    pub fn check(path: &Path, force: bool) -> Result<Self, InputError> {
        if path.exists() {
            if !path.is_dir() {
                return Err(InputError(format!(
                    "--out {}: exists and is not a directory",
                    path.display()
                )));
            }
            let non_empty = std::fs::read_dir(path)
                .map_err(|e| InputError(format!("--out {}: {e}", path.display())))?
                .next()
                .is_some();
            if non_empty && !force {
                return Err(InputError(format!(
                    "--out {}: directory exists and is not empty (use --force to replace its results)",
                    path.display()
                )));
            }
        }
        Ok(OutputDir {
            path: path.to_path_buf(),
        })
    }

    /// Creates the directory (and parents).
    pub fn create(&self) -> anyhow::Result<()> {
        std::fs::create_dir_all(&self.path)?;
        Ok(())
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `name` atomically.
    pub fn write(&self, name: &str, bytes: &[u8]) -> anyhow::Result<PathBuf> {
        let target = self.path.join(name);
        write_atomic(&target, bytes)?;
        Ok(target)
    }
}

/// Writes a file through a temporary sibling and a rename
/// ([`rockjoint_run::files::write_atomic`]).
pub fn write_atomic(target: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    rockjoint_run::files::write_atomic(target, bytes)?;
    Ok(())
}
