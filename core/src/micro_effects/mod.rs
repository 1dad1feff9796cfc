//! DEM micro-effects: mechanisms the paper's bonded-particle model lacks, each one
//! [`MicroEffect`] in its own file and listed once in [`CATALOGUE`], as the ROM's effects
//! are ([`crate::rom::effects`]).
//!
//! The mechanism itself is computed where it acts (a contact law, the assembly); its
//! entry here is everything the tools need to know of it: its name and mechanism, how it
//! is switched on in the parameters ([`crate::params::EffectsParams`]), how its
//! parameters read, and which one `diagnose --model dem` fits over which values. The CLI
//! (`--effects`), sweep plans, the DEM-as-model and its search read the catalogue, so an
//! effect added to it needs no other registration.
//!
//! Invariant: an effect that is off leaves the base model's bits (its state is not hashed
//! while at rest), so the golden state hashes do not depend on which effects exist.

pub mod bond_fatigue;
pub mod interaction_range;
pub mod joint_dilation;
pub mod joint_wear;
pub mod rolling_resistance;
pub mod strength_scatter;

use crate::params::EffectsParams;

/// What `diagnose --model dem` tries for an effect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SearchValues {
    /// `points` log-spaced values over `[lo, hi]`, then the midpoints beside the best.
    Log { lo: f64, hi: f64, points: usize },
    /// Each named choice other than the current one ([`MicroEffect::choice`]); the value
    /// set is the choice's index.
    Choices(&'static [&'static str]),
}

/// The parameter a search fits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// The config key (`effects.NAME.PARAM`).
    pub param: &'static str,
    pub unit: &'static str,
    pub values: SearchValues,
}

/// A DEM micro-effect.
pub trait MicroEffect: Sync {
    /// Snake-case name (`--effects NAME`, `[effects.NAME]` in a config).
    fn name(&self) -> &'static str;
    /// The mechanism, one sentence.
    fn mechanism(&self) -> &'static str;
    /// Switches the effect on with its configured parameters. `Err` says why it cannot be
    /// switched on by name (an effect that is always on and configured otherwise).
    fn enable(&self, e: &mut EffectsParams) -> Result<(), &'static str>;
    /// Whether it acts in a run with these parameters.
    fn is_on(&self, e: &EffectsParams) -> bool;
    /// Its parameters as `key=value` pairs, for people and the ledger.
    fn describe(&self, e: &EffectsParams, out: &mut dyn core::fmt::Write) -> core::fmt::Result;
    /// The parameter `diagnose --model dem` fits, if any.
    fn search(&self) -> Option<Search>;
    /// Switches the effect on with its searched parameter at `value` (a choice's index for
    /// [`SearchValues::Choices`]).
    fn set(&self, e: &mut EffectsParams, value: f64);
    /// The current choice, for an effect searched over [`SearchValues::Choices`].
    fn choice(&self, _e: &EffectsParams) -> Option<usize> {
        None
    }
}

/// Every DEM micro-effect, in the order the tools list and search them.
pub static CATALOGUE: &[&dyn MicroEffect] = &[
    &bond_fatigue::BondFatigue,
    &joint_dilation::JointDilation,
    &strength_scatter::StrengthScatter,
    &joint_wear::JointWear,
    &rolling_resistance::RollingResistance,
    &interaction_range::InteractionRange,
];

/// The catalogue entry named `name`.
pub fn by_name(name: &str) -> Option<&'static dyn MicroEffect> {
    CATALOGUE.iter().copied().find(|e| e.name() == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Formats into a fixed buffer (the core has no allocator).
    struct Buf {
        bytes: [u8; 128],
        len: usize,
    }

    impl core::fmt::Write for Buf {
        fn write_str(&mut self, s: &str) -> core::fmt::Result {
            let end = self.len + s.len();
            if end > self.bytes.len() {
                return Err(core::fmt::Error);
            }
            self.bytes[self.len..end].copy_from_slice(s.as_bytes());
            self.len = end;
            Ok(())
        }
    }

    #[test]
    fn names_are_unique_and_found() {
        for (i, e) in CATALOGUE.iter().enumerate() {
            assert!(
                CATALOGUE[..i].iter().all(|o| o.name() != e.name()),
                "{}",
                e.name()
            );
            assert_eq!(by_name(e.name()).map(|f| f.name()), Some(e.name()));
        }
        assert!(by_name("no_such_effect").is_none());
    }

    /// Each effect's entry matches the parameters: switching it on makes it on, setting
    /// its searched parameter switches it on and changes what it describes.
    #[test]
    fn each_entry_acts_on_its_own_parameters() {
        for e in CATALOGUE {
            let base = EffectsParams::default();
            let mut on = base;
            match e.enable(&mut on) {
                Ok(()) => assert!(e.is_on(&on), "{}", e.name()),
                Err(why) => assert!(!why.is_empty()),
            }
            let Some(search) = e.search() else { continue };
            assert!(search.param.starts_with("effects."), "{}", search.param);
            let (mut pa, mut pb) = (base, base);
            match search.values {
                SearchValues::Log { lo, hi, points } => {
                    assert!(lo > 0.0 && hi > lo && points >= 2, "{}", e.name());
                    e.set(&mut pa, lo);
                    e.set(&mut pb, hi);
                    assert!(e.is_on(&pa) && e.is_on(&pb), "{}", e.name());
                }
                SearchValues::Choices(c) => {
                    assert!(c.len() >= 2);
                    e.set(&mut pa, 0.0);
                    e.set(&mut pb, (c.len() - 1) as f64);
                    assert_eq!(e.choice(&pa), Some(0), "{}", e.name());
                    assert_eq!(e.choice(&pb), Some(c.len() - 1), "{}", e.name());
                }
            }
            let text = |p: &EffectsParams| {
                let mut buf = Buf {
                    bytes: [0; 128],
                    len: 0,
                };
                e.describe(p, &mut buf).expect("fits 128 bytes");
                buf
            };
            let (ta, tb) = (text(&pa), text(&pb));
            assert_ne!(&ta.bytes[..ta.len], &tb.bytes[..tb.len], "{}", e.name());
        }
    }
}
