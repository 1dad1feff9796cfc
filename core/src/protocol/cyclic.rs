//! Pre-peak cyclic shear under constant normal load (docs/design.md; paper sections 2
//! and 4.4, Fig. 3).
//!
//! 1. **Consolidation**, exactly as for direct shear ([`super::direct`]).
//! 2. **Cycling**: the upper frame moves forward at the shear velocity until the shear
//!    stress reaches the upper bound `A tau_peak`, then backward at the same speed until
//!    it falls to the lower bound (`0`, or `-A tau_peak` with [`LowerBound::Reverse`]);
//!    `N` such cycles. The paper reverses +0.2 m/s to -0.2 m/s at once
//!    ([`Reversal::Instant`]); by default ([`Reversal::Smooth`]) the velocity swings over
//!    `ramp_steps / REVERSAL_RAMP_DIVISOR` steps (500 by default, about one wave transit
//!    of the specimen), so a reversal does not launch a shock wave of twice the shear
//!    velocity, while the frame overshoots a bound by only `v` times half the swing (5.5
//!    um at medium resolution).
//! 3. **Monotonic** shear forward until the frame is `max_disp` from where consolidation
//!    left it; post-cycling peak and residual strength come from this stage.
//!
//! The stress that triggers a reversal is the frame's horizontal force smoothed by an
//! exponential moving average, `F <- F + (F_now - F) 2^-k`, with `2^k dt` close to
//! [`TRIGGER_SMOOTHING_S`]: the elastic-wave noise of an explicit scheme would otherwise
//! reverse the frame on a spike. The curve gets a row every `record_interval` of frame
//! *travel* (path length), and [`CYCLING_RECORD_DIVISOR`] times as often while cycling,
//! so the loops of the cycles (a fraction of a millimetre each) appear in it; each row
//! averages the force over the steps since the previous row, as in direct shear.
//!
//! The frame cannot stop at once: the moving average lags and the swing takes time, so at
//! full speed it would overshoot a bound (by ~15 % of the amplitude at coarse resolution).
//! Like the load-controlled machine of the paper approaching its set point, the frame
//! slows down near a bound: within the last [`APPROACH_BAND_DIVISOR`]th of the force
//! range its speed is `v sqrt(gap / band)` (at least `v / MIN_SPEED_DIVISOR`), `gap` being
//! the distance of the smoothed force to the bound. On a linear stress-displacement branch
//! that is a uniform deceleration: the band takes twice the steps it would at full speed
//! (a speed proportional to `gap` would approach the bound exponentially, ~4x). Measured
//! at coarse resolution (15 deg, 1 MPa, A = 0.5): the upper extreme of the smoothed stress
//! is 0.4 % above its bound, the swing past the zero bound 0.07 MPa (4 % of the
//! amplitude); a cycle of 0.16 mm of travel takes 1.2x the steps it would at full speed.
//! A cycle runs from one lower reversal to the next, so the swing past the lower bound
//! that ended cycle `k` is in the extremes of cycle `k + 1`.
//!
//! With [`Reversal::Instant`] every change of the frame velocity in this protocol (the
//! start of cycling, each reversal, the start of monotonic shear) is a jump from one step
//! to the next, and the frame runs at full speed up to a bound (no approach band): the
//! paper's machine. The trigger is the same moving average, so the frame overshoots a
//! bound by what the average lags and the specimen carries on after the jump.
//!
//! A bound that is never reached is an error, not an endless loop: loading that carries
//! the frame to `max_disp` without reaching `A tau_peak` (the specimen is weaker than the
//! peak it was given), or unloading that travels `max_disp` back without reaching the
//! lower bound.
//!
//! One state machine (consolidation, loading, unloading, monotonic shear) in one file:
//! its states and transitions read together.

use super::direct::{CurvePoint, DirectShear, Event as DirectEvent, RowMean};
use crate::error::Error;
use crate::exec::Executor;
use crate::params::{Reversal, RunParams};
use crate::store::Store;
use crate::units::{convert, isqrt_u128};
use crate::world::World;

/// Target time constant of the trigger's moving average (s): about the P-wave transit time
/// through the 120 mm specimen, `h / sqrt(E / rho)` = 0.12 m / 2,210 m/s = 54 us with the
/// sandstone's 13.63 GPa and 2,780 kg/m^3 (paper section 2).
pub const TRIGGER_SMOOTHING_S: f64 = 50e-6;
/// The velocity swings from `+v` to `-v` (or back) over `ramp_steps / 4` steps.
pub const REVERSAL_RAMP_DIVISOR: u32 = 4;
/// Rows are this many times denser during the cycles than in the monotonic stage.
pub const CYCLING_RECORD_DIVISOR: i64 = 4;
/// The approach band is this fraction of the force range `upper - lower`.
pub const APPROACH_BAND_DIVISOR: i64 = 4;
/// Slowest approach: `v / 16`.
pub const MIN_SPEED_DIVISOR: i64 = 16;
/// Largest shift of the moving average (2^16 steps), so that it still follows the load.
const MAX_SMOOTHING_SHIFT: u32 = 16;

/// Where a reversal stops unloading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LowerBound {
    /// Unload to zero shear stress (the paper's scheme, Fig. 3).
    Zero,
    /// Unload through zero to `-A tau_peak` (fully reversed cycles).
    Reverse,
}

impl LowerBound {
    pub fn name(self) -> &'static str {
        match self {
            LowerBound::Zero => "zero",
            LowerBound::Reverse => "reverse",
        }
    }
}

/// What the cyclic stage does.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CyclicSpec {
    /// Amplitude `A` as a fraction of the direct peak strength, in (0, 1).
    pub amplitude: f64,
    /// Direct peak shear strength of this specimen (Pa), from a direct run or the user.
    pub direct_peak_pa: f64,
    /// Number of cycles `N` (0 = direct shear after consolidation).
    pub cycles: u32,
    pub lower_bound: LowerBound,
}

impl CyclicSpec {
    /// Checks the spec; every bad value is named.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.amplitude.is_finite() && self.amplitude > 0.0 && self.amplitude < 1.0) {
            return Err(Error::InvalidParameter {
                name: "amplitude",
                reason: "must be in (0, 1): a fraction of the direct peak strength",
            });
        }
        if !(self.direct_peak_pa.is_finite() && self.direct_peak_pa > 0.0) {
            return Err(Error::InvalidParameter {
                name: "direct_peak",
                reason: "must be a finite stress > 0: with a peak <= 0 the upper bound \
                         A x peak is never above the lower bound",
            });
        }
        Ok(())
    }
}

/// One completed cycle (integer units, as [`CurvePoint`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CycleRecord {
    /// 1-based.
    pub cycle: u32,
    /// Step at which the cycle ended (the lower bound was reached).
    pub step: u64,
    /// Smallest and largest shear displacement of the cycle (length units).
    pub disp_min: i64,
    pub disp_max: i64,
    /// Dilation at the end of the cycle (length units).
    pub normal_disp: i64,
    /// Largest and smallest smoothed shear force of the cycle (force units): the upper
    /// reversal, and the swing past the previous lower reversal (see the module docs).
    pub force_max: i64,
    pub force_min: i64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    /// Frictional work dissipated at the smooth joint's contacts during the cycle (energy
    /// units, [`crate::units::ENERGY_SHIFT`]): zero when the cycle's loop is elastic.
    pub joint_work: u64,
}

/// Stage of a cyclic test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Stage {
    Consolidating,
    /// Cycle `cycle` (1-based), moving forward (`loading`) or back.
    Cycling {
        cycle: u32,
        loading: bool,
    },
    /// The last cycle ended; the next call reports [`Event::CyclingDone`].
    Cycled,
    Monotonic,
    Done,
}

/// What [`CyclicShear::advance`] stopped for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    Consolidated {
        steps: u64,
        converged: bool,
    },
    /// A curve row (`monotonic`: of the post-cycling stage).
    Point {
        point: CurvePoint,
        monotonic: bool,
    },
    /// A cycle ended.
    Cycle(CycleRecord),
    /// The `N` cycles are done; monotonic shear begins (the point to checkpoint).
    CyclingDone,
    Finished,
}

/// The pre-peak cyclic protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CyclicShear {
    pub stage: Stage,
    consolidation: DirectShear,
    cycles: u32,
    shear_velocity: i64,
    /// Change of the frame velocity per step at a reversal.
    velocity_step: i64,
    /// Whether the frame slows within the approach band of a bound.
    approach: bool,
    upper_force: i64,
    lower_force: i64,
    max_disp: i64,
    record_interval: i64,
    smoothing_shift: u32,
    origin: [i64; 2],
    smoothed_force: i64,
    /// Travel since the last curve row, and the mean reaction over it.
    travel: i64,
    row: RowMean,
    /// Frame position where the current half-cycle began.
    half_start: i64,
    cycle_min: i64,
    cycle_max: i64,
    cycle_force_min: i64,
    cycle_force_max: i64,
    /// The world's joint work when the current cycle began.
    cycle_work_start: u64,
    /// The current cycle has not taken a step yet (a cycle jump may happen now).
    fresh_cycle: bool,
    /// Cycles completed.
    completed: u32,
    /// Steps taken in the monotonic stage.
    monotonic_steps: u64,
}

impl CyclicShear {
    /// A cyclic protocol for these parameters, on a world whose timestep is `dt_s`.
    pub fn new(p: &RunParams, spec: &CyclicSpec, dt_s: f64) -> Result<Self, Error> {
        spec.validate()?;
        let consolidation = DirectShear::new(p, dt_s)?;
        let area_m2 = p.specimen.width_m * p.specimen.thickness_m;
        let upper_force = convert::force(spec.amplitude * spec.direct_peak_pa * area_m2).ok_or(
            Error::InvalidParameter {
                name: "direct_peak",
                reason: "out of the fixed-point force range",
            },
        )?;
        let lower_force = match spec.lower_bound {
            LowerBound::Zero => 0,
            LowerBound::Reverse => -upper_force,
        };
        if upper_force <= lower_force {
            return Err(Error::InvalidParameter {
                name: "amplitude",
                reason: "A x peak rounds to no force: the lower bound can never be left",
            });
        }
        let v = consolidation.shear_velocity();
        let steps = (TRIGGER_SMOOTHING_S / dt_s).max(1.0);
        let smoothing_shift = (libm::round(libm::log2(steps)) as u32).min(MAX_SMOOTHING_SHIFT);
        let bad = |name| Error::InvalidParameter {
            name,
            reason: "out of the fixed-point range",
        };
        let (velocity_step, approach) = match p.loading.reversal {
            Reversal::Smooth => (
                (2 * v / (p.loading.ramp_steps / REVERSAL_RAMP_DIVISOR).max(1) as i64).max(1),
                true,
            ),
            // +v to -v in one step.
            Reversal::Instant => ((2 * v).max(1), false),
        };
        Ok(CyclicShear {
            stage: Stage::Consolidating,
            consolidation,
            cycles: spec.cycles,
            shear_velocity: v,
            velocity_step,
            approach,
            upper_force,
            lower_force,
            max_disp: convert::length(p.loading.max_disp_m).ok_or(bad("loading.max_disp_m"))?,
            record_interval: convert::length(p.loading.record_interval_m)
                .ok_or(bad("loading.record_interval_m"))?
                .max(1),
            smoothing_shift,
            origin: [0, 0],
            smoothed_force: 0,
            travel: 0,
            row: RowMean::default(),
            half_start: 0,
            cycle_min: 0,
            cycle_max: 0,
            cycle_force_min: 0,
            cycle_force_max: 0,
            cycle_work_start: 0,
            fresh_cycle: false,
            completed: 0,
            monotonic_steps: 0,
        })
    }

    /// Cycles completed so far.
    pub fn completed_cycles(&self) -> u32 {
        self.completed
    }

    /// Cycles asked for.
    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    /// Continues cycling to `total` cycles from where cycling ended ([`Event::CyclingDone`],
    /// before the monotonic stage took a step): the same bits as a run asked for `total`
    /// cycles from the start. This is how a saved state at `N` cycles grows into `N' > N`.
    pub fn extend_cycles<S: Store>(&mut self, total: u32, world: &World<S>) -> Result<(), Error> {
        if self.stage != Stage::Monotonic
            || self.monotonic_steps != 0
            || self.completed != self.cycles
        {
            return Err(Error::InvalidState {
                reason: "more cycles can only follow the end of cycling, before monotonic shear",
            });
        }
        if total <= self.completed {
            return Err(Error::InvalidParameter {
                name: "cycles",
                reason: "must be more than the cycles already done",
            });
        }
        self.cycles = total;
        self.start_cycle(
            world.state.frame.offset[0] - self.origin[0],
            world.state.joint_work,
        );
        self.stage = Stage::Cycling {
            cycle: self.completed + 1,
            loading: true,
        };
        Ok(())
    }

    /// A cycle jump: counts the next `cycles` cycles as done without simulating them, at
    /// the start of a cycle (after [`Event::Cycle`], before the next step), and leaves at
    /// least the last asked-for cycle to simulate. The world is the caller's to
    /// extrapolate over the skipped cycles (what the cycles wear or fatigue); their
    /// loops are taken to repeat the last one, so the frame stays where the cycle starts.
    /// Returns the cycles skipped (`cycles`, or fewer near the end).
    pub fn jump(&mut self, cycles: u32) -> Result<u32, Error> {
        let Stage::Cycling {
            cycle,
            loading: true,
        } = self.stage
        else {
            return Err(Error::InvalidState {
                reason: "a cycle jump needs a cycle that has not started",
            });
        };
        if !self.fresh_cycle || cycle != self.completed + 1 {
            return Err(Error::InvalidState {
                reason: "a cycle jump needs a cycle that has not started",
            });
        }
        // The cycle `cycle` and those after it up to the last but one may be skipped.
        let skip = cycles.min(self.cycles.saturating_sub(cycle));
        self.completed += skip;
        self.stage = Stage::Cycling {
            cycle: cycle + skip,
            loading: true,
        };
        Ok(skip)
    }

    /// Runs until the next [`Event`].
    pub fn advance<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
    ) -> Result<Event, Error> {
        match self.stage {
            Stage::Consolidating => match self.consolidation.advance(world, exec)? {
                DirectEvent::Consolidated { steps, converged } => {
                    self.origin = world.state.frame.offset;
                    self.stage = if self.cycles > 0 {
                        self.start_cycle(0, world.state.joint_work);
                        Stage::Cycling {
                            cycle: 1,
                            loading: true,
                        }
                    } else {
                        Stage::Monotonic
                    };
                    Ok(Event::Consolidated { steps, converged })
                }
                // Consolidation only ever ends with `Consolidated`.
                _ => Err(Error::InvalidState {
                    reason: "consolidation ended without its event",
                }),
            },
            Stage::Cycling { cycle, loading } => self.cycle(world, exec, cycle, loading),
            Stage::Cycled => {
                self.stage = Stage::Monotonic;
                Ok(Event::CyclingDone)
            }
            Stage::Monotonic => self.monotonic(world, exec),
            Stage::Done => Ok(Event::Finished),
        }
    }

    fn start_cycle(&mut self, at: i64, joint_work: u64) {
        self.half_start = at;
        self.cycle_work_start = joint_work;
        self.fresh_cycle = true;
        self.cycle_min = at;
        self.cycle_max = at;
        self.cycle_force_min = i64::MAX;
        self.cycle_force_max = i64::MIN;
    }

    /// One step with the frame velocity moved toward `target`; returns a curve row when
    /// one is due.
    fn step<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
        target: i64,
    ) -> Result<Option<CurvePoint>, Error> {
        let v = world.state.frame.shear_velocity;
        let dv = (target - v).clamp(-self.velocity_step, self.velocity_step);
        world.state.frame.shear_velocity = v + dv;
        let before = world.state.frame.offset[0];
        world.step(exec)?;
        let force = -world.state.frame.reaction[0];
        self.smoothed_force += (force - self.smoothed_force) >> self.smoothing_shift;
        self.row.add(world);
        self.travel += (world.state.frame.offset[0] - before).abs();
        let interval = match self.stage {
            Stage::Cycling { .. } => (self.record_interval / CYCLING_RECORD_DIVISOR).max(1),
            _ => self.record_interval,
        };
        if self.travel < interval {
            return Ok(None);
        }
        self.travel = 0;
        Ok(Some(self.row.take(world, self.origin)))
    }

    fn cycle<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
        cycle: u32,
        mut loading: bool,
    ) -> Result<Event, Error> {
        let v = self.shear_velocity as i128;
        let band = ((self.upper_force - self.lower_force) / APPROACH_BAND_DIVISOR).max(1) as i128;
        self.fresh_cycle = false;
        loop {
            let gap = if loading {
                self.upper_force - self.smoothed_force
            } else {
                self.smoothed_force - self.lower_force
            } as i128;
            // v sqrt(gap / band) with the ratio in 2^32 units (its root in 2^16): gap is
            // clamped to band (< 2^63), so nothing leaves u128 / i128 for any velocity.
            let ratio = ((gap.clamp(0, band) as u128) << 32) / band as u128;
            let root = isqrt_u128(ratio) as i128;
            let speed = if self.approach {
                ((v * root) >> 16).clamp(v / MIN_SPEED_DIVISOR as i128, v) as i64
            } else {
                self.shear_velocity
            };
            let target = if loading { speed } else { -speed };
            let row = self.step(world, exec, target)?;
            let disp = world.state.frame.offset[0] - self.origin[0];
            let f = self.smoothed_force;
            self.cycle_min = self.cycle_min.min(disp);
            self.cycle_max = self.cycle_max.max(disp);
            self.cycle_force_min = self.cycle_force_min.min(f);
            self.cycle_force_max = self.cycle_force_max.max(f);
            if loading && f >= self.upper_force {
                // Reverse now; the stage remembers it if this call returns with a row.
                loading = false;
                self.stage = Stage::Cycling { cycle, loading };
                self.half_start = disp;
            } else if !loading && f <= self.lower_force {
                let record = CycleRecord {
                    cycle,
                    step: world.state.step,
                    disp_min: self.cycle_min,
                    disp_max: self.cycle_max,
                    normal_disp: world.state.frame.offset[1] - self.origin[1],
                    force_max: self.cycle_force_max,
                    force_min: self.cycle_force_min,
                    cracks_tensile: world.state.cracks.tensile,
                    cracks_shear: world.state.cracks.shear,
                    joint_work: world.state.joint_work.saturating_sub(self.cycle_work_start),
                };
                self.completed = cycle;
                if cycle < self.cycles {
                    self.start_cycle(disp, world.state.joint_work);
                    self.stage = Stage::Cycling {
                        cycle: cycle + 1,
                        loading: true,
                    };
                } else {
                    self.stage = Stage::Cycled;
                }
                // A row due on this step is dropped with the cycle event; the next row
                // starts a fresh interval (rows are samples of a running mean).
                return Ok(Event::Cycle(record));
            } else if loading && disp >= self.max_disp {
                return Err(Error::TargetNotReached {
                    what: "cyclic upper bound A x peak: the frame reached max_disp while \
                           loading (the specimen is weaker than the given direct peak)",
                    step: world.state.step,
                });
            } else if !loading && self.half_start - disp >= self.max_disp {
                return Err(Error::TargetNotReached {
                    what: "cyclic lower bound: the frame travelled max_disp back without \
                           the shear stress falling to it",
                    step: world.state.step,
                });
            }
            if let Some(point) = row {
                return Ok(Event::Point {
                    point,
                    monotonic: false,
                });
            }
        }
    }

    fn monotonic<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
    ) -> Result<Event, Error> {
        loop {
            let row = self.step(world, exec, self.shear_velocity)?;
            self.monotonic_steps += 1;
            let disp = world.state.frame.offset[0] - self.origin[0];
            if disp >= self.max_disp {
                self.stage = Stage::Done;
                world.state.frame.shear_velocity = 0;
            }
            if let Some(point) = row {
                return Ok(Event::Point {
                    point,
                    monotonic: true,
                });
            }
            if self.stage == Stage::Done {
                return Ok(Event::Finished);
            }
        }
    }
}
