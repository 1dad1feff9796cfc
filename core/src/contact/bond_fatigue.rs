//! DEM micro-effect `bond_fatigue`: parallel bonds lose strength under repeated
//! sub-critical load (a Miner-type damage law, rate-independent, driven by load cycles).
//!
//! The base bond of [`super::parallel_bond`] is elastic up to its strength: a load cycle
//! below it leaves no trace, so pre-peak cycles break no bond however many there are.
//! Rock does not behave so (paper section 4.4: tensile cracks at the subordinate asperities
//! multiply from 20 to 500 cycles at 50 % of the peak). With fatigue, each of the two
//! strengths `K` of a bond (tensile `sigma_c A`, shear `tau_c A`, force units) degrades
//! while its load ratio `rho = L / K` rises above an endurance threshold `rho_e`:
//!
//! ```text
//! dK = -C K ((rho - rho_e) / (1 - rho_e)) d rho     for d rho > 0 and rho > rho_e
//!    = -C (L - rho_e K) dL / ((1 - rho_e) K)         (the same, in loads: dL = K d rho)
//! ```
//!
//! with `L` the bond's peak tensile load `-F_n + |M| R / I A` or its shear load `|F_s|`
//! (the two criteria of the base bond). Unloading does nothing. Integrated over a cycle
//! from below `rho_e` to `rho_max` the loss is `Delta K / K = C (rho_max - rho_e)^2 /
//! (2 (1 - rho_e))`, a Basquin-type S-N curve: loads below the threshold never fail, a
//! bond cycled to `rho_max` fails after roughly `(1 - rho_max) / (Delta K / K)` cycles (its
//! ratio grows as `K` falls, so a little sooner). Because the law is written in load
//! increments, not time, it counts cycles and does not depend on the loading rate (the
//! DEM's 0.2 m/s cycles last milliseconds, the lab's 5 s). As in Potyondy's parallel-bond
//! stress-corrosion model the weakened bond keeps its stiffness; only its strength goes.
//!
//! Parameters: `threshold` `rho_e` (2^16 fraction, default 0.5) and `rate` `C` (2^16
//! fraction, default 0.02 when switched on: `Delta K / K` = 0.09 C per cycle to
//! `rho_max` = 0.8). `rate = 0` is off: the bond update then never enters this module, and
//! the bits are those of the base DEM. Not from the paper (it reports the effect, not a
//! law); both are meant to be fitted (issue 4's hidden-effect test).
//!
//! Integer arithmetic: one division per bond and step, only while a bond is loading above
//! its threshold (a few bonds at a time near the joint).

use crate::units::FRACTION_SHIFT;

/// Fatigue constants of a run (in [`crate::world::Constants`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BondFatigue {
    /// Endurance threshold `rho_e` (2^16 fraction, in [0, 1)).
    pub threshold: i64,
    /// Rate `C` (2^16 fraction); 0 = off.
    pub rate: i64,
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

    /// The capacity after the load went from `before` to `now` (force units); `capacity`
    /// unchanged when unloading, below the threshold, or for an unbreakable bond.
    #[inline]
    pub fn degrade(&self, capacity: i64, before: i64, now: i64) -> i64 {
        if capacity <= 0 || capacity == i64::MAX || now <= before {
            return capacity;
        }
        let k = capacity as i128;
        let one = 1i128 << FRACTION_SHIFT;
        // Load above the threshold: L - rho_e K (force units).
        let excess = now as i128 - ((self.threshold as i128 * k) >> FRACTION_SHIFT);
        if excess <= 0 {
            return capacity;
        }
        // Only the part of the increment above the threshold counts.
        let d_load = (now as i128 - before as i128).min(excess);
        let denom = (one - self.threshold as i128).max(1) * k;
        // C (L - rho_e K) dL / ((1 - rho_e) K): numerator < 2^16 2^63 2^64 in magnitude.
        let loss = (self.rate as i128 * excess).saturating_mul(d_load) / denom;
        (k - loss).max(0) as i64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::FRACTION_ONE;

    fn fatigue(threshold: f64, rate: f64) -> BondFatigue {
        let f = |x: f64| (x * FRACTION_ONE as f64).round() as i64;
        BondFatigue {
            threshold: f(threshold),
            rate: f(rate),
        }
    }

    const MAX_CYCLES: usize = 400;

    /// Cycles a capacity between 0 and `rho_max` of its original value in 200 loading
    /// increments per cycle; returns the capacity after each cycle.
    fn cycle(
        f: &BondFatigue,
        mut k: i64,
        rho_max: f64,
        cycles: usize,
    ) -> heapless::Vec<i64, MAX_CYCLES> {
        let k0 = k;
        let steps = 200;
        let mut out = heapless::Vec::new();
        for _ in 0..cycles.min(MAX_CYCLES) {
            let mut before = 0i64;
            for s in 1..=steps {
                // The load path is set by the original capacity (displacement control).
                let now = (k0 as f64 * rho_max * s as f64 / steps as f64) as i64;
                k = f.degrade(k, before, now);
                before = now;
            }
            // Capacity: at most MAX_CYCLES pushes.
            let _ = out.push(k);
        }
        out
    }

    #[test]
    fn off_or_below_threshold_or_unloading_leaves_the_strength() {
        let k = 1i64 << 40;
        assert_eq!(BondFatigue::OFF.degrade(k, 0, k / 2), k);
        let f = fatigue(0.5, 0.05);
        assert_eq!(f.degrade(k, 0, k / 2 - 1), k, "below rho_e");
        assert_eq!(f.degrade(k, 3 * k / 4, k / 2 + k / 8), k, "unloading");
        assert_eq!(f.degrade(i64::MAX, 0, 1 << 62), i64::MAX, "unbreakable");
        assert!(f.degrade(k, k / 2, 3 * k / 4) < k);
        assert_eq!(
            cycle(&f, k, 0.45, 50).last(),
            Some(&k),
            "endurance below 0.5"
        );
    }

    #[test]
    fn loss_per_cycle_follows_the_integrated_law() {
        // Delta K / K = C (rho_max - rho_e)^2 / (2 (1 - rho_e)) on the first cycle.
        let (rho_e, c, rho_max) = (0.5, 0.02, 0.8);
        let k0 = 1i64 << 40;
        let ks = cycle(&fatigue(rho_e, c), k0, rho_max, 1);
        let loss = 1.0 - ks[0] as f64 / k0 as f64;
        let expected = c * (rho_max - rho_e) * (rho_max - rho_e) / (2.0 * (1.0 - rho_e));
        assert!(
            (loss - expected).abs() < 0.02 * expected,
            "{loss} vs {expected}"
        );
        // Higher amplitude, faster loss (the S-N curve).
        let hi = cycle(&fatigue(rho_e, c), k0, 0.9, 1)[0];
        assert!(hi < ks[0]);
    }

    #[test]
    fn repeated_cycles_bring_a_bond_to_failure() {
        // Cycled to 80 % of its original strength: it fails (capacity below the peak load)
        // after a finite number of cycles, roughly (1 - 0.8) / 0.0018 ~ 100.
        let k0 = 1i64 << 40;
        let ks = cycle(&fatigue(0.5, 0.02), k0, 0.8, 400);
        let peak = (0.8 * k0 as f64) as i64;
        let n = ks
            .iter()
            .position(|&k| k <= peak)
            .expect("fails within 400 cycles");
        assert!((40..130).contains(&n), "failed after {n} cycles");
        assert!(
            ks.windows(2).all(|w| w[1] <= w[0]),
            "strength never recovers"
        );
    }
}
