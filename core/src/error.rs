//! Errors as values. The core never panics on bad input; every failure is one of these.

use crate::units::Quantity;

/// Everything that can go wrong in the core.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    /// A parameter is out of its physical or numerical range.
    InvalidParameter {
        name: &'static str,
        reason: &'static str,
    },
    /// A caller-provided buffer is too small.
    CapacityExceeded {
        what: &'static str,
        capacity: usize,
        needed: usize,
    },
    /// A fixed-point quantity left its range. Never silent.
    Overflow {
        quantity: Quantity,
        step: u64,
        index: u32,
        at: Site,
    },
    /// An operation was asked of a world in the wrong state.
    InvalidState { reason: &'static str },
    /// A protocol's load target was never reached (`what` says which and why).
    TargetNotReached { what: &'static str, step: u64 },
}

/// Where an overflow was detected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Site {
    Contact,
    Particle,
    Boundary,
    Assembly,
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Error::InvalidParameter { name, reason } => {
                write!(f, "invalid parameter `{name}`: {reason}")
            }
            Error::CapacityExceeded {
                what,
                capacity,
                needed,
            } => {
                write!(
                    f,
                    "capacity exceeded: {what} needs {needed}, buffer holds {capacity}"
                )
            }
            Error::Overflow {
                quantity,
                step,
                index,
                at,
            } => write!(
                f,
                "fixed-point overflow of {quantity:?} at step {step} ({at:?} {index}): \
                 the simulation left the range of its integer units (unstable timestep or \
                 excessive load?)"
            ),
            Error::InvalidState { reason } => write!(f, "invalid state: {reason}"),
            Error::TargetNotReached { what, step } => {
                write!(f, "{what} (step {step})")
            }
        }
    }
}

impl core::error::Error for Error {}
