//! A shear test on a specimen, driven event by event: a direct test (CNL, paper section
//! 4.3) or a pre-peak cyclic one (section 4.4). [`ShearTest`] is what the CLI, the C ABI
//! and a checkpoint hold; [`direct::DirectRun`] and [`cyclic::CyclicRun`] are its two
//! kinds, each a core protocol with the records it has produced so far (curve rows,
//! cycles, cracks).
//!
//! A test never loses what it computed: when the core stops it (overflow, capacity, a
//! load target never reached) the records up to then are kept and the failure says at
//! which step ([`TestFailure`]).

pub mod cycle_jump;
pub mod cyclic;
pub mod direct;

use crate::error::TestFailure;
use crate::store::VecStore;
use rockjoint_core::exec::Executor;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::{CycleRecord, CyclicSpec};
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::store::Store;
use rockjoint_core::world::World;

pub use cyclic::{CyclicResult, CyclicRun};
pub use direct::DirectRun;

/// Why a test's `drive` returned.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The step asked to pause at was reached (at the first event at or after it): the
    /// point to write a periodic checkpoint.
    Paused,
    /// The cycles are done, the monotonic stage not begun: the point to checkpoint.
    CyclingDone,
    Finished,
    /// The simulation failed (what was computed is kept).
    Failed(TestFailure),
}

impl Stop {
    /// The failure, for a test the core stopped.
    pub fn failure(self) -> Option<TestFailure> {
        match self {
            Stop::Failed(f) => Some(f),
            _ => None,
        }
    }
}

/// The step at which a run checkpointed every `every` steps pauses next: the next multiple
/// of `every` after `step` (never, without `every`). Multiples, so that a resumed run
/// checkpoints where the uninterrupted one did.
pub fn next_pause(step: u64, every: Option<u64>) -> u64 {
    match every {
        Some(n) if n > 0 => (step / n).saturating_add(1).saturating_mul(n),
        _ => u64::MAX,
    }
}

/// A protocol's step result, its error said with the step it happened at.
pub(crate) fn at_step<T, S: Store>(
    event: Result<T, rockjoint_core::error::Error>,
    world: &World<S>,
) -> Result<T, TestFailure> {
    event.map_err(|error| TestFailure {
        step: world.state.step,
        error,
    })
}

/// A direct or cyclic test in progress. Saved whole in a checkpoint
/// ([`crate::checkpoint`]); the variants' order and fields are part of its format.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug)]
// A program holds one or a few tests, each with a world of megabytes: the variants' size
// difference (a few hundred bytes) does not matter, and boxing would change nothing else.
#[allow(clippy::large_enum_variant)]
pub enum ShearTest {
    Direct(DirectRun),
    Cyclic {
        spec: CyclicSpec,
        /// Where the direct peak came from (`direct run`, `--peak-mpa`, `C caller`).
        peak_source: String,
        run: CyclicRun,
    },
}

/// What [`ShearTest::next_event`] stopped for: the direct protocol's events and the
/// cyclic one's, in one type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TestEvent {
    /// Consolidation under the normal load ended; shearing begins.
    Consolidated { steps: u64, converged: bool },
    /// A curve row; `monotonic` in the monotonic stage after cycling (never for a direct
    /// test, which has no cycling before it).
    Point { point: CurvePoint, monotonic: bool },
    /// A cycle ended (cyclic tests).
    Cycle(CycleRecord),
    /// The cycles are done; monotonic shear begins (cyclic tests).
    CyclingDone,
    /// The test reached its shear displacement.
    Finished,
}

impl ShearTest {
    /// A direct test on a specimen whose timestep is `dt_s`.
    pub fn direct(p: &RunParams, dt_s: f64) -> Result<Self, rockjoint_core::error::Error> {
        Ok(ShearTest::Direct(DirectRun::new(p, dt_s)?))
    }

    /// A cyclic test on a specimen whose timestep is `dt_s`.
    pub fn cyclic(
        p: &RunParams,
        spec: CyclicSpec,
        peak_source: &str,
        dt_s: f64,
    ) -> Result<Self, rockjoint_core::error::Error> {
        Ok(ShearTest::Cyclic {
            run: CyclicRun::new(p, &spec, dt_s)?,
            spec,
            peak_source: peak_source.to_string(),
        })
    }

    /// `direct` or `cyclic`: which subcommand resumes it.
    pub fn kind(&self) -> &'static str {
        match self {
            ShearTest::Direct(_) => "direct",
            ShearTest::Cyclic { .. } => "cyclic",
        }
    }

    /// Runs the protocol to its next event and records it. A failure says at which step;
    /// what was computed up to it is kept.
    pub fn next_event<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
    ) -> Result<TestEvent, TestFailure> {
        use rockjoint_core::protocol::{cyclic::Event as C, direct::Event as D};
        Ok(match self {
            ShearTest::Direct(run) => match run.next_event(world, exec)? {
                D::Consolidated { steps, converged } => {
                    TestEvent::Consolidated { steps, converged }
                }
                D::Point(point) => TestEvent::Point {
                    point,
                    monotonic: false,
                },
                D::Finished => TestEvent::Finished,
            },
            ShearTest::Cyclic { run, .. } => match run.next_event(world, exec)? {
                C::Consolidated { steps, converged } => {
                    TestEvent::Consolidated { steps, converged }
                }
                C::Point { point, monotonic } => TestEvent::Point { point, monotonic },
                C::Cycle(c) => TestEvent::Cycle(c),
                C::CyclingDone => TestEvent::CyclingDone,
                C::Finished => TestEvent::Finished,
            },
        })
    }
}
