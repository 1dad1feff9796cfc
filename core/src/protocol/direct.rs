//! Direct shear under constant normal load (paper section 4.3).
//!
//! 1. **Consolidation**: the upper frame is loaded by `sigma_n W t` and free to move
//!    vertically, not horizontally, until the normal reaction is within 1 % of the load and
//!    the frame has stopped settling (vertical motion under 0.05 um per 200-step window);
//!    at most `max_consolidation_steps`.
//! 2. **Shearing**: the upper frame moves right at the shear velocity (ramped up over
//!    `ramp_steps`), the CNL keeps acting. Every `record_interval` of shear displacement a
//!    [`CurvePoint`] is emitted, with the reaction averaged over the steps since the last
//!    point (a running mean filters the elastic-wave noise of an explicit scheme).
//! 3. Done at `max_disp`.
//!
//! The protocol is a state machine the caller drives ([`DirectShear::advance`] returns at
//! each event), so a host loop can interleave its own I/O, progress and checkpoints.

use crate::error::Error;
use crate::exec::Executor;
use crate::params::RunParams;
use crate::store::Store;
use crate::units::convert;
use crate::world::World;

/// Steps per consolidation window.
pub const CONSOLIDATION_WINDOW: u64 = 200;
/// Normal-force tolerance of consolidation: 1 / 100 of the load.
pub const CONSOLIDATION_FORCE_DIVISOR: i128 = 100;
/// Vertical settling per window below which consolidation is complete (m).
pub const CONSOLIDATION_SETTLE_M: f64 = 0.05e-6;

/// Where the test is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Stage {
    Consolidating,
    Shearing,
    Done,
}

/// One row of the shear curve (integer units; see [`crate::protocol::observe`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CurvePoint {
    pub step: u64,
    /// Shear displacement (length units).
    pub shear_disp: i64,
    /// Dilation, upward positive (length units).
    pub normal_disp: i64,
    /// Mean horizontal force the frame applies, over the interval (force units).
    pub shear_force: i64,
    /// Mean normal reaction over the interval (force units).
    pub normal_force: i64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
}

/// The running mean of the frame's reaction between two curve rows (shared by the
/// direct and cyclic protocols).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RowMean {
    /// Sums of the shear force the frame applies (`-R_x`) and of the normal reaction.
    sum_force: [i64; 2],
    steps: i64,
}

impl RowMean {
    /// Adds the reaction of the step just taken.
    pub fn add<S: Store>(&mut self, world: &World<S>) {
        let r = world.state.frame.reaction;
        self.sum_force[0] = self.sum_force[0].wrapping_add(-r[0]);
        self.sum_force[1] = self.sum_force[1].wrapping_add(r[1]);
        self.steps += 1;
    }

    /// The row at the world's current state (displacements from `origin`), and a fresh mean.
    pub fn take<S: Store>(&mut self, world: &World<S>, origin: [i64; 2]) -> CurvePoint {
        let n = self.steps.max(1);
        let off = world.state.frame.offset;
        let point = CurvePoint {
            step: world.state.step,
            shear_disp: off[0] - origin[0],
            normal_disp: off[1] - origin[1],
            shear_force: self.sum_force[0] / n,
            normal_force: self.sum_force[1] / n,
            cracks_tensile: world.state.cracks.tensile,
            cracks_shear: world.state.cracks.shear,
        };
        *self = RowMean::default();
        point
    }
}

/// What [`DirectShear::advance`] stopped for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// Consolidation finished after this many steps (converged or hit the cap).
    Consolidated { steps: u64, converged: bool },
    /// A curve row.
    Point(CurvePoint),
    /// The test reached its maximum displacement.
    Finished,
}

/// The direct shear protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct DirectShear {
    pub stage: Stage,
    shear_velocity: i64,
    max_disp: i64,
    record_interval: i64,
    ramp_steps: u64,
    max_consolidation_steps: u64,
    /// Frame offset when shearing began.
    origin: [i64; 2],
    next_record: i64,
    shear_steps: u64,
    consolidation_steps: u64,
    row: RowMean,
    settle_tolerance: i64,
}

impl DirectShear {
    /// A protocol for these parameters, on a world whose timestep is `dt_s`.
    pub fn new(p: &RunParams, dt_s: f64) -> Result<Self, Error> {
        let l = &p.loading;
        let bad = |name| Error::InvalidParameter {
            name,
            reason: "out of the fixed-point range",
        };
        Ok(DirectShear {
            stage: Stage::Consolidating,
            shear_velocity: convert::length(l.shear_velocity_m_s * dt_s)
                .ok_or(bad("loading.shear_velocity_m_s"))?,
            max_disp: convert::length(l.max_disp_m).ok_or(bad("loading.max_disp_m"))?,
            record_interval: convert::length(l.record_interval_m)
                .ok_or(bad("loading.record_interval_m"))?
                .max(1),
            ramp_steps: l.ramp_steps as u64,
            max_consolidation_steps: l.max_consolidation_steps as u64,
            origin: [0, 0],
            next_record: 0,
            shear_steps: 0,
            consolidation_steps: 0,
            row: RowMean::default(),
            settle_tolerance: convert::length(CONSOLIDATION_SETTLE_M).unwrap_or(1),
        })
    }

    /// Displacement per step at full speed (length units).
    pub fn shear_velocity(&self) -> i64 {
        self.shear_velocity
    }

    /// Runs until the next [`Event`].
    pub fn advance<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
    ) -> Result<Event, Error> {
        match self.stage {
            Stage::Consolidating => self.consolidate(world, exec),
            Stage::Shearing => self.shear(world, exec),
            Stage::Done => Ok(Event::Finished),
        }
    }

    fn consolidate<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
    ) -> Result<Event, Error> {
        world.state.frame.shear_velocity = 0;
        world.state.frame.normal_load_on = true;
        let load = world.state.frame.normal_load as i128;
        let mut windows = 0u32;
        loop {
            let y0 = world.state.frame.offset[1];
            let mut sum = 0i64;
            for _ in 0..CONSOLIDATION_WINDOW {
                world.step(exec)?;
                sum = sum.wrapping_add(world.state.frame.reaction[1]);
            }
            self.consolidation_steps += CONSOLIDATION_WINDOW;
            windows += 1;
            let mean = sum as i128 / CONSOLIDATION_WINDOW as i128;
            let settle = (world.state.frame.offset[1] - y0).abs();
            // Integer test of |mean - load| <= load / CONSOLIDATION_FORCE_DIVISOR.
            let converged = windows >= 5
                && (mean - load).abs() * CONSOLIDATION_FORCE_DIVISOR <= load
                && settle <= self.settle_tolerance;
            if converged || self.consolidation_steps >= self.max_consolidation_steps {
                self.stage = Stage::Shearing;
                self.origin = world.state.frame.offset;
                self.next_record = self.record_interval;
                return Ok(Event::Consolidated {
                    steps: self.consolidation_steps,
                    converged,
                });
            }
        }
    }

    fn shear<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
    ) -> Result<Event, Error> {
        loop {
            let v = super::ramped(self.shear_velocity, self.shear_steps, self.ramp_steps);
            world.state.frame.shear_velocity = v;
            world.step(exec)?;
            self.shear_steps += 1;
            self.row.add(world);
            let disp = world.state.frame.offset[0] - self.origin[0];
            if disp >= self.next_record {
                let point = self.row.take(world, self.origin);
                while self.next_record <= disp {
                    self.next_record += self.record_interval;
                }
                if disp >= self.max_disp {
                    self.stage = Stage::Done;
                    world.state.frame.shear_velocity = 0;
                }
                return Ok(Event::Point(point));
            }
        }
    }
}
