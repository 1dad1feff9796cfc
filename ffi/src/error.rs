//! Status codes, the last error message, and the guard every entry point runs under.

use rockjoint_core::error::Error as CoreError;
use rockjoint_run::{CheckpointError, RunError};
use std::cell::RefCell;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Outcome of a call.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum rj_status {
    Ok = 0,
    /// A required pointer was NULL.
    NullArgument = 1,
    /// An argument was out of range, misaligned or not UTF-8.
    InvalidArgument = 2,
    /// The configuration text did not parse or a parameter was out of range (the message
    /// names the line and field).
    InvalidConfig = 3,
    /// The simulation stopped for a reason none of the codes below names (the core was
    /// asked something in the wrong state); the handle keeps the state up to then.
    SimulationFailed = 4,
    /// The caller's buffer was too small (the required size is reported).
    BufferTooSmall = 5,
    /// A bug in rockjoint: a panic was caught at the boundary. The handle involved must
    /// only be freed.
    Panic = 6,
    /// Checkpoint bytes were refused: not a checkpoint (no header), or truncated or padded
    /// (the length the header announces is not the buffer's).
    InvalidCheckpoint = 7,
    /// A fixed-point quantity left its range: the simulation is unstable (timestep, load);
    /// the message names the quantity, the step and the particle or contact. The handle
    /// keeps the state up to then.
    Overflow = 8,
    /// The specimen needs more particles or contacts than its storage holds (the message
    /// says which and how many).
    CapacityExceeded = 9,
    /// A load target of the protocol was never reached (consolidation, a cyclic bound):
    /// the message says which and at which step.
    TargetNotReached = 10,
    /// The checkpoint was written by another format version (not damaged: a build of that
    /// version reads it).
    CheckpointVersion = 11,
    /// The checkpoint is damaged: its checksum, payload, counts, parameters or state hash
    /// do not agree (the message says which).
    CheckpointCorrupt = 12,
}

/// The status of an error of the core: one per family.
pub(crate) fn core_status(e: &CoreError) -> rj_status {
    match e {
        CoreError::InvalidParameter { .. } => rj_status::InvalidConfig,
        CoreError::CapacityExceeded { .. } => rj_status::CapacityExceeded,
        CoreError::Overflow { .. } => rj_status::Overflow,
        CoreError::TargetNotReached { .. } => rj_status::TargetNotReached,
        CoreError::InvalidState { .. } => rj_status::SimulationFailed,
    }
}

/// The status of refused checkpoint bytes.
pub(crate) fn checkpoint_status(e: &CheckpointError) -> rj_status {
    if e.is_version() {
        rj_status::CheckpointVersion
    } else if e.is_corrupt() {
        rj_status::CheckpointCorrupt
    } else {
        rj_status::InvalidCheckpoint
    }
}

/// The status of an error of the run library: the only place its families meet C's codes.
pub(crate) fn status_of(e: &RunError) -> rj_status {
    match e {
        RunError::Input(_) => rj_status::InvalidConfig,
        RunError::Core(c) => core_status(c),
        RunError::Test(f) => core_status(&f.error),
        RunError::Checkpoint(c) => checkpoint_status(c),
        RunError::Pool(_) => rj_status::InvalidArgument,
        RunError::Io { .. } | RunError::Encode(_) | RunError::Model(_) => {
            rj_status::SimulationFailed
        }
    }
}

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

/// A failed call: its status and message.
pub(crate) struct Failure {
    pub status: rj_status,
    pub message: String,
}

impl Failure {
    pub fn new(status: rj_status, message: impl Into<String>) -> Failure {
        Failure {
            status,
            message: message.into(),
        }
    }

    /// A run-library error as its status ([`status_of`]) and message, after `context`.
    pub fn of(context: &str, e: impl Into<RunError>) -> Failure {
        let e = e.into();
        Failure::new(status_of(&e), format!("{context}{e}"))
    }
}

/// Runs an entry point's body: its failure (or a panic) becomes a status and the thread's
/// last error message.
pub(crate) fn guard(body: impl FnOnce() -> Result<(), Failure>) -> rj_status {
    let failure = match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => return rj_status::Ok,
        Ok(Err(f)) => f,
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Failure::new(
                rj_status::Panic,
                format!("internal error (please report): {what}"),
            )
        }
    };
    LAST_ERROR.with(|e| *e.borrow_mut() = failure.message);
    failure.status
}

/// Copies the message of the last failed call on this thread into `buf` (`len` bytes,
/// NUL-terminated) and stores its length without the NUL in `*written` (may be NULL).
/// A message longer than `len - 1` is truncated and `RJ_STATUS_BUFFER_TOO_SMALL` returned;
/// `*written` is then the length needed. An empty string when no call has failed.
///
/// # Safety
/// `buf` must point to `len` writable bytes; `written` must be NULL or point to a `size_t`.
#[no_mangle]
pub unsafe extern "C" fn rj_last_error(
    buf: *mut c_char,
    len: usize,
    written: *mut usize,
) -> rj_status {
    // Not through `guard`: a failure here must not replace the message being read.
    let result = catch_unwind(AssertUnwindSafe(|| {
        if buf.is_null() {
            return rj_status::NullArgument;
        }
        if len == 0 {
            return rj_status::BufferTooSmall;
        }
        LAST_ERROR.with(|e| {
            let message = e.borrow();
            let bytes = message.as_bytes();
            let n = bytes.len().min(len - 1);
            // SAFETY: the caller gives `len` writable bytes at `buf`; n + 1 <= len.
            unsafe {
                std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf.cast::<u8>(), n);
                *buf.add(n) = 0;
                if !written.is_null() && written.is_aligned() {
                    *written = bytes.len();
                }
            }
            if n < bytes.len() {
                rj_status::BufferTooSmall
            } else {
                rj_status::Ok
            }
        })
    }));
    result.unwrap_or(rj_status::Panic)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rockjoint_core::error::Site;
    use rockjoint_core::units::Quantity;
    use rockjoint_run::TestFailure;

    /// Each family of the core's errors has its own code, whether it stops a test or a
    /// specimen build.
    #[test]
    fn each_error_family_has_its_status() {
        let cases = [
            (
                CoreError::Overflow {
                    quantity: Quantity::Force,
                    step: 7,
                    index: 3,
                    at: Site::Contact,
                },
                rj_status::Overflow,
            ),
            (
                CoreError::CapacityExceeded {
                    what: "contacts",
                    capacity: 8,
                    needed: 9,
                },
                rj_status::CapacityExceeded,
            ),
            (
                CoreError::TargetNotReached {
                    what: "consolidation",
                    step: 5,
                },
                rj_status::TargetNotReached,
            ),
            (
                CoreError::InvalidParameter {
                    name: "x",
                    reason: "y",
                },
                rj_status::InvalidConfig,
            ),
            (
                CoreError::InvalidState { reason: "z" },
                rj_status::SimulationFailed,
            ),
        ];
        for (error, status) in cases {
            assert_eq!(status_of(&RunError::Core(error)), status, "{error}");
            let stopped = RunError::Test(TestFailure { step: 11, error });
            assert_eq!(status_of(&stopped), status, "{error}");
            let f = Failure::of("advance: ", stopped);
            assert_eq!(f.message, format!("advance: stopped at step 11: {error}"));
        }
    }

    #[test]
    fn checkpoint_refusals_are_told_apart() {
        let version = CheckpointError::Version { found: 3, reads: 8 };
        assert_eq!(checkpoint_status(&version), rj_status::CheckpointVersion);
        assert_eq!(
            checkpoint_status(&CheckpointError::Checksum),
            rj_status::CheckpointCorrupt
        );
        assert_eq!(
            checkpoint_status(&CheckpointError::NotACheckpoint),
            rj_status::InvalidCheckpoint
        );
        let in_file = CheckpointError::File {
            path: "a.rjck".into(),
            reason: Box::new(CheckpointError::Counts),
        };
        assert_eq!(checkpoint_status(&in_file), rj_status::CheckpointCorrupt);
    }
}
