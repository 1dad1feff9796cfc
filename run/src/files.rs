//! Atomic file writes: every file goes to a temporary name beside its target and is
//! renamed into place, so a reader never sees half a file and an interrupted run never
//! truncates an earlier result.

use std::io::Write;
use std::path::Path;

/// Writes a file through a temporary sibling and a rename.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> std::io::Result<()> {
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
    std::fs::rename(&tmp, target)
}
