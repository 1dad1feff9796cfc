//! A direct shear test under CNL (paper section 4.3): the core's [`DirectShear`] protocol
//! and its records.

use super::{at_step, Stop};
use crate::error::TestFailure;
use crate::results::{stress_curve, ShearResult};
use crate::specimen::Specimen;
use crate::store::VecStore;
use rockjoint_core::cracks::CrackEvent;
use rockjoint_core::exec::Executor;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::direct::{CurvePoint, DirectShear, Event};
use rockjoint_core::protocol::observe::mm;
use rockjoint_core::world::World;

/// Runs the direct shear protocol on a specimen, reporting progress in mm.
pub fn run_direct<E: Executor>(
    spec: &mut Specimen,
    p: &RunParams,
    exec: &E,
    progress: impl FnMut(f64),
) -> Result<ShearResult, rockjoint_core::error::Error> {
    let mut run = DirectRun::new(p, spec.assembly.timestep_s)?;
    let stop = run.drive(&mut spec.world, exec, u64::MAX, progress);
    Ok(run.finish(&mut spec.world, p, stop))
}

/// A direct shear run in progress: the protocol and what it has produced so far.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug)]
pub struct DirectRun {
    pub protocol: DirectShear,
    pub curve: Vec<CurvePoint>,
    pub cracks: Vec<CrackEvent>,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
}

impl DirectRun {
    /// A fresh run on a specimen whose timestep is `dt_s`.
    pub fn new(p: &RunParams, dt_s: f64) -> Result<Self, rockjoint_core::error::Error> {
        Ok(DirectRun {
            protocol: DirectShear::new(p, dt_s)?,
            curve: vec![],
            cracks: vec![],
            consolidation_steps: 0,
            consolidation_converged: false,
        })
    }

    /// Runs the protocol to its next event and records it (curve row, cracks). A failure
    /// says at which step; what was computed up to it is kept.
    pub fn next_event<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
    ) -> Result<Event, TestFailure> {
        let event = at_step(self.protocol.advance(world, exec), world);
        world.drain_cracks(|e| self.cracks.push(*e));
        let event = event?;
        match event {
            Event::Consolidated { steps, converged } => {
                self.consolidation_steps = steps;
                self.consolidation_converged = converged;
            }
            Event::Point(pt) => self.curve.push(pt),
            Event::Finished => {}
        }
        Ok(event)
    }

    /// Steps the protocol until the test finishes, the simulation fails, or (then
    /// [`Stop::Paused`]) the first event at or after step `pause_step`. `progress` gets the
    /// shear displacement in mm.
    pub fn drive<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
        pause_step: u64,
        mut progress: impl FnMut(f64),
    ) -> Stop {
        loop {
            match self.next_event(world, exec) {
                Err(e) => return Stop::Failed(e),
                Ok(Event::Finished) => return Stop::Finished,
                Ok(Event::Point(pt)) => progress(mm(pt.shear_disp)),
                Ok(Event::Consolidated { .. }) => {}
            }
            if world.state.step >= pause_step {
                return Stop::Paused;
            }
        }
    }

    /// The result once driven to the end (or failure).
    pub fn finish(self, world: &mut World<VecStore>, p: &RunParams, stop: Stop) -> ShearResult {
        let tau = stress_curve(self.curve.iter(), p);
        let consolidation = (self.consolidation_steps, self.consolidation_converged);
        ShearResult::new(
            self.curve,
            self.cracks,
            consolidation,
            &tau,
            world,
            stop.failure(),
        )
    }
}
