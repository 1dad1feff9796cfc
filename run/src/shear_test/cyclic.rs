//! A pre-peak cyclic shear test under CNL (paper section 4.4): the core's [`CyclicShear`]
//! protocol (consolidation, N cycles between a lower bound and A x the direct peak, then
//! monotonic shear) and its records.

use super::cycle_jump::CycleJumper;
use super::{at_step, Stop};
use crate::error::TestFailure;
use crate::results::{stress_curve, ShearResult};
use crate::specimen::Specimen;
use crate::store::VecStore;
use rockjoint_core::cracks::CrackEvent;
use rockjoint_core::exec::Executor;
use rockjoint_core::params::{CycleJump, RunParams};
use rockjoint_core::protocol::cyclic::{CycleRecord, CyclicShear, CyclicSpec, Event};
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::protocol::observe::mm;
use rockjoint_core::world::World;

/// a checkpoint ([`crate::checkpoint`]).
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug)]
pub struct CyclicRun {
    pub protocol: CyclicShear,
    pub curve: Vec<CurvePoint>,
    /// Per curve row: `true` in the monotonic stage.
    pub stages: Vec<bool>,
    pub cycles: Vec<CycleRecord>,
    pub cracks: Vec<CrackEvent>,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
    /// State hash when cycling ended.
    pub hash_after_cycling: Option<u64>,
    /// The cycle jump, with `loading.cycle_jump = "auto"` ([`super::cycle_jump`]).
    pub jumper: Option<CycleJumper>,
}

impl CyclicRun {
    /// A fresh run of `cyclic` on a specimen whose timestep is `dt_s`.
    pub fn new(
        p: &RunParams,
        cyclic: &CyclicSpec,
        dt_s: f64,
    ) -> Result<Self, rockjoint_core::error::Error> {
        Ok(CyclicRun {
            protocol: CyclicShear::new(p, cyclic, dt_s)?,
            curve: vec![],
            stages: vec![],
            cycles: vec![],
            cracks: vec![],
            consolidation_steps: 0,
            consolidation_converged: false,
            hash_after_cycling: None,
            jumper: (p.loading.cycle_jump == CycleJump::Auto).then(CycleJumper::default),
        })
    }

    /// Steps the protocol until cycling ends (when `pause_after_cycling`), the test
    /// finishes, or the simulation fails. `progress` gets (completed cycles, displacement
    /// in mm).
    pub fn drive<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
        pause_after_cycling: bool,
        progress: impl FnMut(u32, f64),
    ) -> Stop {
        self.drive_until(world, exec, pause_after_cycling, u64::MAX, progress)
    }

    /// As [`CyclicRun::drive`], and also pauses ([`Stop::Paused`]) at the first event at
    /// or after step `pause_step`.
    pub fn drive_until<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
        pause_after_cycling: bool,
        pause_step: u64,
        mut progress: impl FnMut(u32, f64),
    ) -> Stop {
        loop {
            match self.next_event(world, exec) {
                Err(e) => return Stop::Failed(e),
                Ok(Event::Point { point, .. }) => {
                    progress(self.protocol.completed_cycles(), mm(point.shear_disp))
                }
                Ok(Event::Cycle(_)) => progress(
                    self.protocol.completed_cycles(),
                    mm(world.state.frame.offset[0]),
                ),
                Ok(Event::CyclingDone) if pause_after_cycling => return Stop::CyclingDone,
                Ok(Event::Finished) => return Stop::Finished,
                Ok(Event::Consolidated { .. } | Event::CyclingDone) => {}
            }
            if world.state.step >= pause_step {
                return Stop::Paused;
            }
        }
    }

    /// Runs the protocol to its next event and records it (curve row, cycle, cracks, the
    /// state hash when cycling ends). A failure says at which step.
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
                if let Some(j) = &mut self.jumper {
                    j.start(world);
                }
            }
            Event::Point { point, monotonic } => {
                self.curve.push(point);
                self.stages.push(monotonic);
            }
            Event::Cycle(record) => {
                self.cycles.push(record);
                if let Some(j) = &mut self.jumper {
                    let jumped = j.after_cycle(&record, world, &mut self.protocol);
                    at_step(jumped, world)?;
                }
            }
            Event::CyclingDone => self.hash_after_cycling = Some(world.state_hash()),
            Event::Finished => {}
        }
        Ok(event)
    }

    /// The result once driven to the end (or failure): the strength is that of the
    /// monotonic stage after cycling.
    pub fn finish(self, world: &mut World<VecStore>, p: &RunParams, stop: Stop) -> CyclicResult {
        let monotonic = stress_curve(
            self.curve
                .iter()
                .zip(&self.stages)
                .filter(|(_, &m)| m)
                .map(|(c, _)| c),
            p,
        );
        let consolidation = (self.consolidation_steps, self.consolidation_converged);
        CyclicResult {
            run: ShearResult::new(
                self.curve,
                self.cracks,
                consolidation,
                &monotonic,
                world,
                stop.failure(),
            ),
            stages: self.stages,
            cycles: self.cycles,
            hash_after_cycling: self.hash_after_cycling,
            jumps: self.jumper.map(|j| j.jumps).unwrap_or_default(),
        }
    }
}

/// Everything a cyclic run produced.
pub struct CyclicResult {
    pub run: ShearResult,
    /// Curve rows with `true` for the monotonic stage.
    pub stages: Vec<bool>,
    /// The simulated cycles (with a cycle jump, not every count has a row).
    pub cycles: Vec<CycleRecord>,
    pub hash_after_cycling: Option<u64>,
    /// The cycle jumps made (none unless `loading.cycle_jump = "auto"`).
    pub jumps: Vec<super::cycle_jump::Jump>,
}

impl CyclicResult {
    /// Cycles completed, simulated or jumped (the last one is always simulated).
    pub fn cycles_completed(&self) -> u32 {
        self.cycles.last().map_or(0, |c| c.cycle)
    }

    /// The cracks formed up to the end of the last cycle (those the paper's Figs. 11-16
    /// show), without the monotonic stage's.
    pub fn cracks_after_cycling(&self) -> Vec<CrackEvent> {
        let end = self.cycles.last().map_or(0, |c| c.step);
        self.run
            .cracks
            .iter()
            .filter(|e| e.step <= end)
            .copied()
            .collect()
    }

    /// The cracks up to the end of the last cycle by where they are: at the subordinate
    /// asperities, at the primary ones (Figs. 11-15 place them so) and in the bulk; none
    /// before a cycle ends.
    pub fn cycling_cracks_by_region(&self) -> Option<[u64; 3]> {
        self.cycles.last()?;
        let mut by_region = [0u64; 3];
        for e in self.cracks_after_cycling() {
            by_region[e.region as usize] += 1;
        }
        Some(by_region)
    }
}

/// Runs the whole cyclic protocol on a specimen (no checkpoint).
pub fn run_cyclic<E: Executor>(
    spec: &mut Specimen,
    p: &RunParams,
    cyclic: &CyclicSpec,
    exec: &E,
    progress: impl FnMut(u32, f64),
) -> Result<CyclicResult, rockjoint_core::error::Error> {
    let mut run = CyclicRun::new(p, cyclic, spec.assembly.timestep_s)?;
    let stop = run.drive(&mut spec.world, exec, false, progress);
    Ok(run.finish(&mut spec.world, p, stop))
}
