//! The cycle jump (`loading.cycle_jump = "auto"`, `--cycle-jump auto`): skipping cycles
//! whose loops have settled, by extrapolating what they change.
//!
//! The cycle-jump method of fatigue simulation (Lemaitre & Doghri 1994; Van Paepegem et
//! al. 2001): when the response has become periodic, the slowly varying damage state is
//! extrapolated over `k` cycles at once, then cycling resumes from the extrapolated state.
//! Here, after every simulated cycle `n + 1`:
//!
//! 1. **Settled?** Cycle `n + 1` repeats cycle `n`: both were simulated, one after the
//!    other; neither end of its displacement range moved by more than
//!    [`SETTLED_FRACTION`] of the range; it made no crack.
//! 2. **How far?** The discs' wear damage grew by `dD_i` in cycle `n + 1`
//!    (`contact::joint_wear`); `k` is the largest count with `k max_i dD_i <=`
//!    [`DAMAGE_STEP`] (no disc's damage moves by more than that in a jump), at most the
//!    cycles left but the last (the last asked-for cycle is always simulated), and a jump
//!    needs `k >=` [`MIN_JUMP`]. Without wear nothing changes from cycle to cycle, and a
//!    settled loop jumps to the last cycle.
//! 3. **Jump**: every disc's damage grows by `k dD_i` (capped at 1), the joint's frictional
//!    work by `k` times the cycle's, and the protocol counts `k` cycles as done
//!    ([`rockjoint_core::protocol::cyclic::CyclicShear::jump`]); the frame, the contacts and
//!    every other state are those at the end of cycle `n + 1`, where a settled loop returns.
//!    Two cycles are simulated before the next jump.
//!
//! What is not extrapolated: bond fatigue (its per-bond cycle counters follow each cycle's
//! load peaks), so with `bond_fatigue` on no cycle is skipped. Integer arithmetic on the
//! integer state: the same bits on any thread count, and across a resume (the jump's
//! state is part of the run, saved in checkpoints).

use rockjoint_core::contact::joint_wear::{accumulate, DAMAGE_ONE};
use rockjoint_core::protocol::cyclic::{CycleRecord, CyclicShear};
use rockjoint_core::store::Store;
use rockjoint_core::world::World;

/// A settled loop: each end of the displacement range within this fraction of the range
/// of the cycle before (1/50: 2 %).
pub const SETTLED_FRACTION_DIVISOR: i64 = 50;
/// [`SETTLED_FRACTION_DIVISOR`] as a fraction, for the docs.
pub const SETTLED_FRACTION: f64 = 1.0 / SETTLED_FRACTION_DIVISOR as f64;
/// The most any disc's damage may grow in one jump (1 % of its strength).
pub const DAMAGE_STEP: u64 = DAMAGE_ONE / 100;
/// The fewest cycles worth a jump.
pub const MIN_JUMP: u32 = 2;

/// One jump: after simulated cycle `after_cycle`, `skipped` cycles counted as done.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Jump {
    pub after_cycle: u32,
    pub skipped: u32,
}

/// What the jump needs to remember between cycles.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, Default, PartialEq, Eq)]
pub struct CycleJumper {
    /// The discs' wear damage when the current cycle began.
    wear_at_start: Vec<u64>,
    /// The last simulated cycle, if the one after it may be compared with it.
    last: Option<CycleRecord>,
    /// The jumps made.
    pub jumps: Vec<Jump>,
}

/// Whether `next` repeats `prev` (module docs, step 1).
pub fn settled(prev: &CycleRecord, next: &CycleRecord) -> bool {
    let range = (next.disp_max - next.disp_min).max(0);
    let tol = range / SETTLED_FRACTION_DIVISOR;
    let cracks = |c: &CycleRecord| c.cracks_tensile + c.cracks_shear;
    prev.cycle + 1 == next.cycle
        && (next.disp_min - prev.disp_min).abs() <= tol
        && (next.disp_max - prev.disp_max).abs() <= tol
        && cracks(next) == cracks(prev)
}

/// Cycles a jump may skip given the largest damage step of one cycle (module docs, step 2;
/// before the cap by the cycles left).
pub fn cycles_for(max_damage_per_cycle: u64) -> u32 {
    DAMAGE_STEP
        .checked_div(max_damage_per_cycle)
        .map_or(u32::MAX, |k| k.min(u32::MAX as u64) as u32)
}

impl CycleJumper {
    /// Cycling begins (or resumes after more cycles were asked for): the wear now is the
    /// start of the next cycle.
    pub fn start<S: Store>(&mut self, world: &mut World<S>) {
        let n = world.state.particles as usize;
        self.wear_at_start = world.store.slices().wear[..n].to_vec();
    }

    /// After simulated cycle `record`: jumps if the loops have settled (module docs).
    /// Returns the jump made.
    pub fn after_cycle<S: Store>(
        &mut self,
        record: &CycleRecord,
        world: &mut World<S>,
        protocol: &mut CyclicShear,
    ) -> Result<Option<Jump>, rockjoint_core::error::Error> {
        let n = world.state.particles as usize;
        let prev = self.last.replace(*record);
        let fatigue = world.constants.fatigue.is_on();
        let s = world.store.slices();
        let now = &mut s.wear[..n];
        let start = core::mem::replace(&mut self.wear_at_start, now.to_vec());
        let Some(prev) = prev else { return Ok(None) };
        if fatigue || start.len() != n || !settled(&prev, record) {
            return Ok(None);
        }
        let grown: Vec<u64> = now
            .iter()
            .zip(&start)
            .map(|(d, d0)| d.saturating_sub(*d0))
            .collect();
        let largest = grown.iter().copied().max().unwrap_or(0);
        let left = protocol
            .cycles()
            .saturating_sub(protocol.completed_cycles() + 1);
        let k = cycles_for(largest).min(left);
        if k < MIN_JUMP {
            return Ok(None);
        }
        for (d, g) in now.iter_mut().zip(&grown) {
            *d = accumulate(*d, g.saturating_mul(k as u64));
        }
        let skipped = protocol.jump(k)?;
        world.state.joint_work = world
            .state
            .joint_work
            .saturating_add(record.joint_work.saturating_mul(skipped as u64));
        self.wear_at_start = world.store.slices().wear[..n].to_vec();
        self.last = None;
        let jump = Jump {
            after_cycle: record.cycle,
            skipped,
        };
        self.jumps.push(jump);
        Ok(Some(jump))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(cycle: u32, min: i64, max: i64, cracks: u64) -> CycleRecord {
        CycleRecord {
            cycle,
            step: 0,
            disp_min: min,
            disp_max: max,
            normal_disp: 0,
            force_max: 0,
            force_min: 0,
            cracks_tensile: cracks,
            cracks_shear: 0,
            joint_work: 0,
        }
    }

    #[test]
    fn a_loop_is_settled_when_it_repeats_the_one_before() {
        let a = record(4, 100, 10_100, 2);
        // 2 % of the 10,000 range either end: settled; one more unit: not.
        assert!(settled(&a, &record(5, 300, 10_300, 2)));
        assert!(!settled(&a, &record(5, 301, 10_100, 2)));
        assert!(!settled(&a, &record(5, 100, 9_899, 2)));
        // A crack in the cycle, or cycles not one after the other: not settled.
        assert!(!settled(&a, &record(5, 100, 10_100, 3)));
        assert!(!settled(&a, &record(6, 100, 10_100, 2)));
    }

    #[test]
    fn the_jump_keeps_each_discs_damage_step_within_the_bound() {
        assert_eq!(cycles_for(0), u32::MAX);
        assert_eq!(cycles_for(DAMAGE_STEP), 1);
        assert_eq!(cycles_for(DAMAGE_STEP / 10), 10);
        assert_eq!(cycles_for(DAMAGE_STEP / 10 + 1), 9);
        assert!(cycles_for(DAMAGE_STEP / 7) as u64 * (DAMAGE_STEP / 7) <= DAMAGE_STEP);
    }
}
