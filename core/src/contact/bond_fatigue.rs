//! DEM micro-effect `bond_fatigue`: parallel bonds lose strength under repeated
//! sub-critical load (Miner-type damage per load cycle, rate-independent).
//!
//! The base bond of [`super::parallel_bond`] is elastic up to its strength: a load cycle
//! below it leaves no trace, so pre-peak cycles break no bond however many there are.
//! Rock does not behave so (paper section 4.4: tensile cracks at the subordinate asperities
//! multiply from 20 to 500 cycles at 50 % of the peak). With fatigue, every bond counts its
//! load cycles and each one costs it strength. The load ratio of a bond is the larger of
//! its two criteria, `rho = max(L_t / K_t, L_s / K_s)`, with `L_t = -F_n + |M| R / I A` and
//! `L_s = |F_s|` its peak tensile and shear loads and `K_t = sigma_c A`, `K_s = tau_c A`
//! its strengths (force units). A cycle is an excursion of the load above the endurance
//! threshold `rho_e`: it begins when `rho` rises through `rho_e` and is counted when `rho`
//! falls back below `rho_e - h`, `h` the reversal band (a level-crossing count, ASTM E1049;
//! the band keeps load jitter around `rho_e` from counting, and the load redistribution
//! while a loaded asperity fails does not count as long as the bond stays loaded). Each
//! counted cycle, with `rho_p` the highest ratio of its excursion, takes from both
//! strengths
//!
//! ```text
//! Delta K / K = (C / 2) s^2,    s = (rho_p - rho_e) / (1 - rho_e)   for rho_p > rho_e
//! ```
//!
//! (0 below the endurance threshold `rho_e`): a Basquin-type S-N curve in the normalised
//! over-stress `s`. A bond cycled to a constant load `rho_p K_0` fails after roughly
//! `(1 - rho_p) / ((C / 2) s^2)` cycles (a little sooner, as its ratio grows while `K`
//! falls). A single loading to failure is not a cycle: the direct shear strength of an
//! unbroken specimen is the base model's, up to the damage of the load reversals the test
//! itself makes (the unloading after the peak). Because cycles are counted, not time, the
//! law does not depend on the loading rate (the DEM's 0.2 m/s cycles last milliseconds, the
//! lab's 5 s). As in Potyondy's parallel-bond stress-corrosion model the weakened bond keeps
//! its stiffness; only its strength goes.
//!
//! Parameters: `threshold` `rho_e` (default 0.5) and `rate` `C` (default 0.02 when switched
//! on: 0.36 % per cycle at `rho_p` = 0.8, failure after ~55 such cycles), both 2^16
//! fractions; the band `h` is [`REVERSAL_BAND`]. `rate = 0` is off: the bond update then
//! never enters this module, its counter stays at rest and the bits are those of the base
//! DEM. Not from the paper (it reports the effect, not a law); both parameters are meant to
//! be fitted (`diagnose --model dem`).
//!
//! Integer arithmetic: two divisions per bond and step while the effect is on.

use crate::units::{FRACTION_ONE, FRACTION_SHIFT};

/// Reversal band `h` (2^16 fraction of a bond's strength, 0.05): an excursion ends when
/// the load ratio is this far below the threshold. Meant to sit above the load jitter of
/// the damped dynamic relaxation and far below the swing of a pre-peak cycle, which
/// unloads the joint completely (a constant, not fitted; not measured per bond).
pub const REVERSAL_BAND: i32 = (FRACTION_ONE / 20) as i32;

/// Fatigue constants of a run (in [`crate::world::Constants`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BondFatigue {
    /// Endurance threshold `rho_e` (2^16 fraction, in [0, 1)).
    pub threshold: i64,
    /// Rate `C` (2^16 fraction); 0 = off.
    pub rate: i64,
}

/// A bond's cycle counter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CycleCounter {
    /// The highest load ratio of the current excursion above the threshold (2^16
    /// fraction); 0 between excursions.
    pub peak: i32,
}

impl CycleCounter {
    /// Not in an excursion (always so in the base DEM).
    pub fn at_rest(&self) -> bool {
        self.peak == 0
    }
}

/// `load / capacity` as a 2^16 fraction in [0, 2^16]; 0 for an unbreakable bond.
#[inline]
fn ratio(load: i64, capacity: i64) -> i32 {
    if load <= 0 || capacity <= 0 || capacity == i64::MAX {
        return 0;
    }
    let r = ((load as i128) << FRACTION_SHIFT) / capacity as i128;
    r.min(FRACTION_ONE as i128) as i32
}

impl BondFatigue {
    /// Off: the base DEM.
    pub const OFF: BondFatigue = BondFatigue {
        threshold: 0,
        rate: 0,
    };

    /// True when the effect acts.
    #[inline(always)]
    pub fn is_on(&self) -> bool {
        self.rate != 0
    }

    /// One step of a bond with strengths `capacity` ([tensile, shear], force units) under
    /// `load` (the same order): advances its counter and returns the strengths after it.
    #[inline]
    pub fn step(&self, counter: &mut CycleCounter, capacity: [i64; 2], load: [i64; 2]) -> [i64; 2] {
        let rho = ratio(load[0], capacity[0]).max(ratio(load[1], capacity[1]));
        if rho as i64 > self.threshold {
            counter.peak = counter.peak.max(rho);
            return capacity;
        }
        if counter.at_rest() || rho as i64 > self.threshold - REVERSAL_BAND as i64 {
            return capacity;
        }
        // Back below the threshold: the excursion to `peak` was one cycle.
        let loss = self.loss(counter.peak);
        *counter = CycleCounter::default();
        capacity.map(|k| {
            if k <= 0 || k == i64::MAX {
                k
            } else {
                k - ((k as i128 * loss as i128) >> FRACTION_SHIFT) as i64
            }
        })
    }

    /// `Delta K / K` of a cycle to the load ratio `peak` (2^16 fractions).
    pub fn loss(&self, peak: i32) -> i64 {
        let over = peak as i64 - self.threshold;
        if over <= 0 {
            return 0;
        }
        // s = over / (1 - rho_e) in [0, 1]; (C / 2) s^2, all 2^16 fractions.
        let s = (over << FRACTION_SHIFT) / (FRACTION_ONE - self.threshold).max(1);
        let s2 = (s * s) >> FRACTION_SHIFT;
        ((self.rate * s2) >> (FRACTION_SHIFT + 1)).min(FRACTION_ONE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fatigue(threshold: f64, rate: f64) -> BondFatigue {
        let f = |x: f64| (x * FRACTION_ONE as f64).round() as i64;
        BondFatigue {
            threshold: f(threshold),
            rate: f(rate),
        }
    }

    const MAX_CYCLES: usize = 400;

    /// Cycles a bond's tensile load between 0 and `rho_max` of its original strength in
    /// 100 increments up and 100 down, with a +-`noise` ripple (fraction of the strength)
    /// on every increment; returns the tensile strength after each cycle.
    fn cycle(
        f: &BondFatigue,
        k0: i64,
        rho_max: f64,
        noise: f64,
        cycles: usize,
    ) -> heapless::Vec<i64, MAX_CYCLES> {
        let mut caps = [k0, 2 * k0];
        let mut counter = CycleCounter::default();
        let mut out = heapless::Vec::new();
        for _ in 0..cycles.min(MAX_CYCLES) {
            for s in (0..=100).chain((0..100).rev()) {
                // The load path is set by the original strength (displacement control).
                let ripple = if s % 2 == 0 { noise } else { -noise };
                let rho = (rho_max * s as f64 / 100.0 + ripple).max(0.0);
                let load = (k0 as f64 * rho) as i64;
                caps = f.step(&mut counter, caps, [load, 0]);
            }
            // Capacity: at most MAX_CYCLES pushes.
            let _ = out.push(caps[0]);
        }
        out
    }

    #[test]
    fn below_threshold_or_a_single_loading_leaves_the_strength() {
        let k = 1i64 << 40;
        let f = fatigue(0.5, 0.05);
        assert_eq!(cycle(&f, k, 0.45, 0.0, 50).last(), Some(&k), "endurance");
        // Loading alone counts no cycle, however high, nor does a dip that stays above the
        // threshold, nor one that ends inside the band below it.
        let mut c = CycleCounter::default();
        let mut caps = [k, k];
        for s in (0..=100).chain((60..100).rev()).chain(60..=100) {
            caps = f.step(&mut c, caps, [k * s / 101, 0]);
        }
        for rho in [0.6, 0.47, 0.6, 0.46] {
            caps = f.step(&mut c, caps, [(rho * k as f64) as i64, 0]);
        }
        assert_eq!(caps, [k, k]);
        assert!(!c.at_rest(), "still in the excursion");
        // Unbreakable bonds (capacity i64::MAX) stay so.
        let mut c = CycleCounter::default();
        for load in [0, 1 << 62, 0, 1 << 62, 0] {
            assert_eq!(f.step(&mut c, [i64::MAX; 2], [load, load]), [i64::MAX; 2]);
        }
    }

    #[test]
    fn loss_per_cycle_follows_the_law_on_both_strengths() {
        // Delta K / K = (C / 2) ((rho_p - rho_e) / (1 - rho_e))^2 on the first cycle.
        let (rho_e, c, rho_max) = (0.5, 0.02, 0.8);
        let k0 = 1i64 << 40;
        let f = fatigue(rho_e, c);
        let ks = cycle(&f, k0, rho_max, 0.0, 1);
        let loss = 1.0 - ks[0] as f64 / k0 as f64;
        let s = (rho_max - rho_e) / (1.0 - rho_e);
        let expected = 0.5 * c * s * s;
        assert!(
            (loss - expected).abs() < 0.01 * expected,
            "{loss} vs {expected}"
        );
        // The shear strength loses the same fraction.
        let mut counter = CycleCounter::default();
        let mut caps = [k0, 3 * k0];
        for rho in [0.0, 0.4, 0.8, 0.4, 0.0] {
            caps = f.step(&mut counter, caps, [(rho * k0 as f64) as i64, 0]);
        }
        let shear_loss = 1.0 - caps[1] as f64 / (3 * k0) as f64;
        assert!((shear_loss - loss).abs() < 1e-4, "{shear_loss} vs {loss}");
        // Higher amplitude, faster loss (the S-N curve).
        assert!(cycle(&f, k0, 0.9, 0.0, 1)[0] < ks[0]);
    }

    #[test]
    fn ripple_inside_the_band_is_not_a_cycle() {
        let k0 = 1i64 << 40;
        let f = fatigue(0.5, 0.02);
        // A cycle to 0.8 with a +-2 % ripple on every increment costs what one clean cycle
        // to its highest load (0.82) costs: the ripple itself counts for nothing.
        let clean = cycle(&f, k0, 0.82, 0.0, 1)[0];
        let rippled = cycle(&f, k0, 0.8, 0.02, 1)[0];
        let (a, b) = ((k0 - clean) as f64, (k0 - rippled) as f64);
        assert!((a - b).abs() < 0.01 * a, "clean {a}, rippled {b}");
        // Swings across the threshold and the band are counted, each as a cycle.
        let mut counter = CycleCounter::default();
        let mut caps = [k0, k0];
        for i in 0..20 {
            let rho = if i % 2 == 0 { 0.9 } else { 0.4 };
            caps = f.step(&mut counter, caps, [(rho * k0 as f64) as i64, 0]);
        }
        // Ten cycles, each at the ratio of the same load to the weakened strength.
        let mut expected = k0 as f64;
        for _ in 0..10 {
            let s = (0.9 * k0 as f64 / expected - 0.5) / 0.5;
            expected *= 1.0 - 0.5 * 0.02 * s * s;
        }
        assert!(
            (caps[0] as f64 - expected).abs() < 1e-3 * (k0 as f64 - expected),
            "{} vs {expected}",
            caps[0]
        );
    }

    #[test]
    fn repeated_cycles_bring_a_bond_to_failure() {
        // Cycled to 80 % of its original strength: it fails (strength below the peak load)
        // after a finite number of cycles, roughly (1 - 0.8) / 0.0036 ~ 55.
        let k0 = 1i64 << 40;
        let ks = cycle(&fatigue(0.5, 0.02), k0, 0.8, 0.0, 400);
        let peak = (0.8 * k0 as f64) as i64;
        let n = ks
            .iter()
            .position(|&k| k <= peak)
            .expect("fails within 400 cycles");
        assert!((30..60).contains(&n), "failed after {n} cycles");
        assert!(
            ks.windows(2).all(|w| w[1] <= w[0]),
            "strength never recovers"
        );
    }
}
