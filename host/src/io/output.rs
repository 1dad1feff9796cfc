//! Result directories and atomic file writes.
//!
//! A run writes into a directory that is new or empty (or, with `--force`, replaces its
//! files). Every file is written to a temporary name beside its target and renamed into
//! place, so a reader never sees half a file and an interrupted run never truncates an
//! earlier result.

use crate::UsageError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A directory results go to.
pub struct OutputDir {
    path: PathBuf,
}

impl OutputDir {
    /// Checks that `path` may be written: absent, empty, or `force`. Creates nothing yet.
    pub fn check(path: &Path, force: bool) -> Result<Self, UsageError> {
        if path.exists() {
            if !path.is_dir() {
                return Err(UsageError(format!(
                    "--out {}: exists and is not a directory",
                    path.display()
                )));
            }
            let non_empty = std::fs::read_dir(path)
                .map_err(|e| UsageError(format!("--out {}: {e}", path.display())))?
                .next()
                .is_some();
            if non_empty && !force {
                return Err(UsageError(format!(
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

/// Writes a file through a temporary sibling and a rename.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = target.parent().unwrap_or(Path::new("."));
    let name = target.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    // Process id and a per-process counter: threads writing the same target at once
    // (two runs of a sweep caching one packing) never share a temporary file.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(".{name}.tmp-{}-{n}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, target)?;
    Ok(())
}
