//! Unconfined (uniaxial) loading of the intact bonded material: compression, or direct
//! tension.
//!
//! The standard calibration tests of a bonded-particle model (Potyondy & Cundall 2004): the
//! uniaxial compressive strength and Young's modulus (the paper's sandstone: UCS 60.34 MPa,
//! E 13.63 GPa, section 2), and the tensile strength, whose ratio to the UCS a parallel-bond
//! material is known to get wrong (too strong in tension). An unjointed specimen
//! (`SpecimenParams::jointed = false`) sits between a fixed bottom platen and a top platen,
//! both bonded to it (the platens' discs are bonded to the block's like any neighbours, as
//! a direct-tension specimen is glued to its caps). The top platen moves at a constant
//! velocity (ramped up over `ramp_steps`): down in compression, up in tension. Every
//! `record_interval` of platen travel a [`StrainPoint`] is emitted with the axial reaction
//! averaged since the last point. The test ends at `max_travel`, or once the stress has
//! fallen below `(1 - POST_PEAK_DROP)` of its peak (the specimen has failed).
//!
//! Axial stress `sigma = R_y / (W t)`, axial strain `epsilon = travel / H`, both positive
//! in the sense of the loading (compressive in compression, tensile in tension).

use crate::error::Error;
use crate::exec::Executor;
use crate::store::Store;
use crate::units::convert;
use crate::world::World;

/// Relative stress drop after the peak that ends the test.
pub const POST_PEAK_DROP: f64 = 0.3;

/// Which way the top platen moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sense {
    /// Down: unconfined compression (the UCS).
    Compression,
    /// Up, pulling the block by its bonded platens: direct tension (the tensile strength).
    Tension,
}

impl Sense {
    /// +1 in compression, -1 in tension: the sign that makes travel and stress positive.
    fn sign(self) -> i64 {
        match self {
            Sense::Compression => 1,
            Sense::Tension => -1,
        }
    }
}

/// One row of the stress-strain curve (integer units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StrainPoint {
    pub step: u64,
    /// Platen travel in the loading's sense (length units).
    pub travel: i64,
    /// Mean axial reaction on the top platen over the interval, in the loading's sense
    /// (force units).
    pub force: i64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
}

/// What [`Uniaxial::advance`] stopped for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    Point(StrainPoint),
    Finished,
}

/// The uniaxial loading protocol.
#[derive(Clone, Copy, Debug)]
pub struct Uniaxial {
    sense: Sense,
    velocity: i64,
    ramp_steps: u64,
    record_interval: i64,
    max_travel: i64,
    steps: u64,
    next_record: i64,
    sum_force: i64,
    sum_steps: i64,
    peak_force: i64,
    done: bool,
}

impl Uniaxial {
    /// The loading's sense, platen velocity (m/s), recording interval and maximum travel
    /// (m), on a world whose timestep is `dt_s`.
    pub fn new(
        sense: Sense,
        velocity_m_s: f64,
        record_interval_m: f64,
        max_travel_m: f64,
        ramp_steps: u32,
        dt_s: f64,
    ) -> Result<Self, Error> {
        let bad = |name| Error::InvalidParameter {
            name,
            reason: "must be positive and in range",
        };
        let velocity = convert::length(velocity_m_s * dt_s)
            .filter(|v| *v > 0)
            .ok_or(bad("platen velocity"))?;
        Ok(Uniaxial {
            sense,
            velocity,
            ramp_steps: ramp_steps as u64,
            record_interval: convert::length(record_interval_m)
                .filter(|v| *v > 0)
                .ok_or(bad("record interval"))?,
            max_travel: convert::length(max_travel_m)
                .filter(|v| *v > 0)
                .ok_or(bad("maximum travel"))?,
            steps: 0,
            next_record: 0,
            sum_force: 0,
            sum_steps: 0,
            peak_force: 0,
            done: false,
        })
    }

    /// Runs until the next [`Event`].
    pub fn advance<S: Store, E: Executor>(
        &mut self,
        world: &mut World<S>,
        exec: &E,
    ) -> Result<Event, Error> {
        if self.done {
            return Ok(Event::Finished);
        }
        if self.next_record == 0 {
            self.next_record = self.record_interval;
        }
        world.state.frame.normal_load_on = false;
        world.state.frame.shear_velocity = 0;
        let sign = self.sense.sign();
        loop {
            let v = super::ramped(self.velocity, self.steps, self.ramp_steps);
            world.state.frame.imposed_vertical_velocity = -sign * v;
            world.step(exec)?;
            self.steps += 1;
            self.sum_force = self
                .sum_force
                .wrapping_add(sign * world.state.frame.reaction[1]);
            self.sum_steps += 1;
            let travel = -sign * world.state.frame.offset[1];
            if travel >= self.next_record {
                let force = self.sum_force / self.sum_steps.max(1);
                self.sum_force = 0;
                self.sum_steps = 0;
                while self.next_record <= travel {
                    self.next_record += self.record_interval;
                }
                self.peak_force = self.peak_force.max(force);
                // Before any load in the test's sense (a block pulled still holds the
                // packing's locked-in compression at first) there is no peak to fall from.
                let failed = self.peak_force > 0
                    && (force as f64) < (1.0 - POST_PEAK_DROP) * self.peak_force as f64;
                if travel >= self.max_travel || failed {
                    self.done = true;
                    world.state.frame.imposed_vertical_velocity = 0;
                }
                return Ok(Event::Point(StrainPoint {
                    step: world.state.step,
                    travel,
                    force,
                    cracks_tensile: world.state.cracks.tensile,
                    cracks_shear: world.state.cracks.shear,
                }));
            }
        }
    }
}
