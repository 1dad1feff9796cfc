//! The run library's errors: one enum, [`RunError`], whose variants keep the core's typed
//! [`rockjoint_core::error::Error`] and the checkpoint codec's [`CheckpointError`] as they
//! are, so a caller (the CLI's exit code, the C ABI's status) can tell the families apart.

use rockjoint_core::error::Error as CoreError;
use std::path::PathBuf;

/// Bad input the user must fix: an argument, a configuration, a table, a saved model. The
/// message names the file, line and field where there is one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// A test the core stopped: the step it stopped at and why. What was computed up to it is
/// kept by the test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("stopped at step {step}: {error}")]
pub struct TestFailure {
    pub step: u64,
    pub error: CoreError,
}

/// Why checkpoint bytes were refused, or could not be written.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("not a rockjoint checkpoint (no RJCKPT01 header)")]
    NotACheckpoint,
    /// The header's version field holds no format version (versions are small numbers):
    /// the bytes only start like a checkpoint.
    #[error("not a rockjoint checkpoint (its header's version field, {0}, is no format version)")]
    Header(u32),
    #[error("checkpoint format version {found}; this build reads version {reads}")]
    Version { found: u32, reads: u32 },
    #[error("truncated or padded: the header announces {announced} payload bytes, the file has {actual}")]
    Length { announced: u64, actual: usize },
    #[error("corrupt: checksum mismatch")]
    Checksum,
    #[error("corrupt: the payload does not decode: {0}")]
    Payload(postcard::Error),
    #[error("corrupt: particle, contact and adjacency counts disagree")]
    Counts,
    #[error("corrupt: saved parameters invalid ({0})")]
    Params(CoreError),
    #[error("corrupt: saved cyclic spec invalid ({0})")]
    CyclicSpec(CoreError),
    #[error("corrupt: {particles} particles, more than the specimen's {capacity}")]
    TooManyParticles { particles: usize, capacity: usize },
    #[error("corrupt: more contacts than a specimen of this size can hold")]
    TooManyContacts,
    #[error("{0}")]
    Profile(CoreError),
    #[error("corrupt: the restored state hashes to {restored:016x}, saved as {saved:016x}")]
    StateHash { restored: u64, saved: u64 },
    #[error("encoding the checkpoint: {0}")]
    Encode(postcard::Error),
    #[error("reading checkpoint {}: {error}", path.display())]
    Read {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("writing checkpoint {}: {error}", path.display())]
    Write {
        path: PathBuf,
        error: std::io::Error,
    },
    /// A refusal of the file at `path`.
    #[error("checkpoint {}: {reason}", path.display())]
    File {
        path: PathBuf,
        reason: Box<CheckpointError>,
    },
}

impl CheckpointError {
    /// The refusal itself, without the file it was about.
    pub fn reason(&self) -> &CheckpointError {
        match self {
            CheckpointError::File { reason, .. } => reason.reason(),
            other => other,
        }
    }

    /// The bytes were written by another format version (not damaged).
    pub fn is_version(&self) -> bool {
        matches!(self.reason(), CheckpointError::Version { .. })
    }

    /// The bytes were damaged: they have the header but do not decode or do not agree with
    /// themselves (checksum, counts, parameters, state hash).
    pub fn is_corrupt(&self) -> bool {
        !matches!(
            self.reason(),
            CheckpointError::NotACheckpoint
                | CheckpointError::Header(_)
                | CheckpointError::Version { .. }
                | CheckpointError::Length { .. }
                | CheckpointError::Encode(_)
                | CheckpointError::Read { .. }
                | CheckpointError::Write { .. }
        )
    }
}

/// Everything that can go wrong in the run library.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Input(#[from] InputError),
    /// The core refused or failed outside a test (parameters, packing, assembly).
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A test stopped by the core.
    #[error(transparent)]
    Test(#[from] TestFailure),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error(transparent)]
    Pool(#[from] rayon::ThreadPoolBuildError),
    /// A file could not be written or read.
    #[error("{}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// A model could not predict: a simulation it needed failed (which test, and why).
    #[error("{0}")]
    Model(String),
    /// A result could not be serialised (a CSV writer's or encoder's error).
    #[error("{0}")]
    Encode(String),
}

impl RunError {
    /// The core's error, when the core is where it came from.
    pub fn core(&self) -> Option<&CoreError> {
        match self {
            RunError::Core(e) => Some(e),
            RunError::Test(f) => Some(&f.error),
            _ => None,
        }
    }

    /// Whether the user's input caused it (a bad parameter or file): what the CLI exits
    /// with code 2 for.
    pub fn is_input(&self) -> bool {
        matches!(self, RunError::Input(_))
    }
}

impl From<csv::Error> for RunError {
    fn from(e: csv::Error) -> Self {
        RunError::Encode(e.to_string())
    }
}
