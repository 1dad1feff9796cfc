//! The catalogue of effects, one file per effect. Register a new one in [`CATALOGUE`].

pub mod abrasion_hardening;
pub mod amplitude_sensitivity;
pub mod asperity_degradation;
pub mod cohesion;
pub mod normal_stress_sensitivity;
pub mod residual_friction;
pub mod shear_through;
pub mod unevenness;

use super::Effect;

/// Every effect the ROM knows, in the order they are applied (and their parameters laid
/// out). Append new effects at the end: saved models name their effects, so reordering is
/// harmless, but appending keeps diffs small.
pub static CATALOGUE: &[&dyn Effect] = &[
    &asperity_degradation::AsperityDegradation,
    &abrasion_hardening::AbrasionHardening,
    &amplitude_sensitivity::AmplitudeSensitivity,
    &normal_stress_sensitivity::NormalStressSensitivity,
    &shear_through::ShearThrough,
    &unevenness::Unevenness,
    &cohesion::Cohesion,
    &residual_friction::ResidualFriction,
];

/// The catalogue index of the effect called `name`.
pub fn index_of(name: &str) -> Option<usize> {
    CATALOGUE.iter().position(|e| e.name() == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rom::{Condition, Terms};

    #[test]
    fn names_are_unique_and_requirements_exist() {
        for (i, e) in CATALOGUE.iter().enumerate() {
            assert_eq!(index_of(e.name()), Some(i), "{} listed twice", e.name());
            for r in e.requires() {
                assert!(index_of(r).is_some(), "{} requires unknown {r}", e.name());
            }
            for c in e.reads() {
                assert!(
                    crate::rom::CONDITION_COLUMNS.contains(c),
                    "{} reads {c}",
                    e.name()
                );
            }
        }
    }

    /// Each effect declares the quantities its terms reach (the law of `crate::rom`):
    /// changing its parameters moves exactly those predictions.
    #[test]
    fn declared_quantities_are_the_ones_that_move() {
        use crate::rom::model::predict;
        use crate::rom::{ModelSpec, Params, Quantity};
        let c = Condition {
            angle_deg: 30.0,
            normal_stress_mpa: 2.5,
            amplitude: 0.8,
            cycles: 100.0,
        };
        let degrading = ModelSpec::BASELINE.with(index_of("asperity_degradation").unwrap());
        for (i, e) in CATALOGUE.iter().enumerate() {
            let base = if e.requires().is_empty() {
                ModelSpec::BASELINE
            } else {
                degrading.unwrap()
            };
            let spec = if base.contains(i) {
                base
            } else {
                base.with(i).unwrap()
            };
            let mut p = Params::defaults(&spec);
            p.values[1] = 0.5; // a residual fraction that lets i_1 reach the residual
            let before = predict(&spec, &p, &c);
            let mut moved = [false; 2];
            for (k, (owner, s)) in spec.layout().enumerate() {
                if owner == Some(i) {
                    let mut q = p;
                    q.values[k] = s.lower + 0.37 * (s.upper - s.lower);
                    let after = predict(&spec, &q, &c);
                    moved[0] |= after.peak_mpa != before.peak_mpa;
                    moved[1] |= after.residual_mpa != before.residual_mpa;
                }
            }
            let declared = [Quantity::Peak, Quantity::Residual].map(|q| e.acts_on().contains(&q));
            assert_eq!(moved, declared, "{}", e.name());
        }
    }

    #[test]
    fn defaults_are_inside_bounds_and_do_something() {
        let c = Condition {
            angle_deg: 30.0,
            normal_stress_mpa: 2.5,
            amplitude: 0.8,
            cycles: 100.0,
        };
        for e in CATALOGUE {
            let defaults: heapless::Vec<f64, 4> = e.params().iter().map(|p| p.default).collect();
            for p in e.params() {
                assert!(p.lower < p.upper, "{}.{}", e.name(), p.name);
                assert!(
                    (p.lower..=p.upper).contains(&p.default),
                    "{}.{}",
                    e.name(),
                    p.name
                );
                assert!(p.starts.iter().all(|s| (p.lower..=p.upper).contains(s)));
            }
            // With a degradation present (the sensitivities act on it), the default of
            // every effect changes at least one term.
            let mut base = Terms::baseline(&c);
            base.degradation_per_kcycle = 1.0;
            let mut t = base;
            e.apply(&defaults, &c, &mut t);
            assert_ne!(t, base, "{} at its defaults does nothing", e.name());
        }
    }
}
