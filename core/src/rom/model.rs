//! A model: which effects are on, the parameter vector, and the prediction.

use super::effects::CATALOGUE;
use super::{Condition, InvalidObservation, ParamSpec, Terms};

/// Most parameters a model may have (baseline plus every effect; room for user effects).
pub const MAX_PARAMS: usize = 24;

/// Steepest total angle the law uses (deg): `tan` is capped there so that no parameter
/// set makes a prediction infinite (Patton's law means nothing near 90 deg anyway).
pub const MAX_TOTAL_ANGLE_DEG: f64 = 88.0;

/// The baseline's own parameters (Patton's law and its residual).
pub static BASELINE: &[ParamSpec] = &[
    ParamSpec {
        name: "basic_friction_deg",
        unit: "deg",
        lower: 0.0,
        upper: 60.0,
        // Typical basic friction angle of sandstone (Barton & Choubey 1977: 25-35 deg).
        default: 30.0,
        starts: &[],
    },
    ParamSpec {
        name: "residual_angle_fraction",
        unit: "- (of the surviving asperity angle)",
        lower: 0.0,
        upper: 1.0,
        default: 0.1,
        starts: &[],
    },
];

/// Index of `residual_angle_fraction` in every parameter vector.
pub const RESIDUAL_FRACTION: usize = 1;

/// Errors of the ROM and its fit, as values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RomError {
    /// No observations.
    EmptyTable,
    /// Row `row` (0-based) of the table breaks a rule.
    InvalidObservation {
        row: usize,
        error: InvalidObservation,
    },
    /// Fewer data points than free parameters plus two.
    TooFewData { points: usize, params: usize },
    /// The model has more parameters than [`MAX_PARAMS`].
    TooManyParams { needed: usize },
    /// A catalogue index out of range.
    UnknownEffect { index: usize },
    /// A parameter vector of the wrong length or outside its bounds.
    InvalidParams { index: usize },
}

impl core::fmt::Display for RomError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RomError::EmptyTable => write!(f, "the table has no rows"),
            RomError::InvalidObservation { row, error } => write!(f, "row {row}: {error}"),
            RomError::TooFewData { points, params } => write!(
                f,
                "{points} data points cannot determine {params} parameters (need at least {})",
                params + 2
            ),
            RomError::TooManyParams { needed } => {
                write!(
                    f,
                    "the model needs {needed} parameters, at most {MAX_PARAMS} fit"
                )
            }
            RomError::UnknownEffect { index } => write!(f, "no effect number {index}"),
            RomError::InvalidParams { index } => {
                write!(
                    f,
                    "parameter {index} is missing, not finite or out of its bounds"
                )
            }
        }
    }
}

impl core::error::Error for RomError {}

/// A list of effects a model draws from: [`CATALOGUE`] unless a program brings its own.
pub type Catalogue = &'static [&'static dyn super::Effect];

/// Which effects are in the model: a set of indices into its catalogue.
#[derive(Clone, Copy)]
pub struct ModelSpec {
    catalogue: Catalogue,
    bits: u32,
}

impl PartialEq for ModelSpec {
    fn eq(&self, other: &Self) -> bool {
        core::ptr::eq(self.catalogue, other.catalogue) && self.bits == other.bits
    }
}

impl Eq for ModelSpec {}

impl core::fmt::Debug for ModelSpec {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let mut l = f.debug_list();
        for i in self.effects() {
            l.entry(&self.catalogue[i].name());
        }
        l.finish()
    }
}

impl Default for ModelSpec {
    fn default() -> Self {
        Self::BASELINE
    }
}

impl ModelSpec {
    /// Patton's law alone, over the built-in [`CATALOGUE`].
    pub const BASELINE: ModelSpec = ModelSpec {
        catalogue: CATALOGUE,
        bits: 0,
    };

    /// Patton's law alone, over another catalogue (at most 32 effects): how a program
    /// tries effects of its own without changing this crate (see docs/extending-rom.md).
    pub const fn baseline_in(catalogue: Catalogue) -> ModelSpec {
        ModelSpec { catalogue, bits: 0 }
    }

    /// The catalogue this model draws from.
    pub fn catalogue(&self) -> Catalogue {
        self.catalogue
    }

    /// The same effects, none of them: Patton's law over this model's catalogue.
    pub fn baseline(&self) -> ModelSpec {
        ModelSpec::baseline_in(self.catalogue)
    }

    /// This model with catalogue effect `index` added.
    pub fn with(self, index: usize) -> Result<Self, RomError> {
        if index >= self.catalogue.len() || index >= 32 {
            return Err(RomError::UnknownEffect { index });
        }
        let spec = ModelSpec {
            catalogue: self.catalogue,
            bits: self.bits | 1 << index,
        };
        if spec.param_count() > MAX_PARAMS {
            return Err(RomError::TooManyParams {
                needed: spec.param_count(),
            });
        }
        Ok(spec)
    }

    /// This model with the effect called `name` added; `None` for an unknown name.
    pub fn with_name(self, name: &str) -> Option<Result<Self, RomError>> {
        self.index_of(name).map(|i| self.with(i))
    }

    /// Index of the effect called `name` in this model's catalogue.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.catalogue.iter().position(|e| e.name() == name)
    }

    pub fn contains(&self, index: usize) -> bool {
        index < 32 && self.bits & (1 << index) != 0
    }

    /// Catalogue indices of the effects, in catalogue order.
    pub fn effects(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.catalogue.len()).filter(|&i| self.contains(i))
    }

    /// True when every effect that `index` requires is in this model.
    pub fn admits(&self, index: usize) -> bool {
        self.catalogue.get(index).is_some_and(|e| {
            e.requires()
                .iter()
                .all(|r| self.index_of(r).is_some_and(|j| self.contains(j)))
        })
    }

    /// True when every effect's requirements are in the model (a model a fit may take).
    pub fn is_complete(&self) -> bool {
        self.effects().all(|i| self.admits(i))
    }

    /// Length of the parameter vector.
    pub fn param_count(&self) -> usize {
        BASELINE.len()
            + self
                .effects()
                .map(|i| self.catalogue[i].params().len())
                .sum::<usize>()
    }

    /// The parameters in vector order, each with the effect it belongs to (`None`: baseline).
    pub fn layout(&self) -> impl Iterator<Item = (Option<usize>, &'static ParamSpec)> + '_ {
        BASELINE.iter().map(|p| (None, p)).chain(
            self.effects()
                .flat_map(|i| self.catalogue[i].params().iter().map(move |p| (Some(i), p))),
        )
    }
}

/// A parameter vector for a [`ModelSpec`] (see [`ModelSpec::layout`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    pub values: [f64; MAX_PARAMS],
    pub len: usize,
}

impl Params {
    /// The prior defaults.
    pub fn defaults(spec: &ModelSpec) -> Self {
        let mut p = Params {
            values: [0.0; MAX_PARAMS],
            len: 0,
        };
        for (k, (_, s)) in spec.layout().take(MAX_PARAMS).enumerate() {
            p.values[k] = s.default;
            p.len = k + 1;
        }
        p
    }

    /// From a slice in layout order, checked against the bounds.
    pub fn from_slice(spec: &ModelSpec, values: &[f64]) -> Result<Self, RomError> {
        let n = spec.param_count();
        if n > MAX_PARAMS {
            return Err(RomError::TooManyParams { needed: n });
        }
        if values.len() != n {
            return Err(RomError::InvalidParams {
                index: values.len().min(n),
            });
        }
        let mut p = Params {
            values: [0.0; MAX_PARAMS],
            len: n,
        };
        for (k, ((_, s), &v)) in spec.layout().zip(values).enumerate() {
            if !(v.is_finite() && s.lower <= v && v <= s.upper) {
                return Err(RomError::InvalidParams { index: k });
            }
            p.values[k] = v;
        }
        Ok(p)
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

/// Peak and residual strength predicted for one condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    pub peak_mpa: f64,
    pub residual_mpa: f64,
}

/// The strength law of [`crate::rom`] for one condition. `params` must belong to `spec`
/// (as made by [`Params::defaults`], [`Params::from_slice`] or a fit).
#[inline]
pub fn predict(spec: &ModelSpec, params: &Params, c: &Condition) -> Prediction {
    let p = params.as_slice();
    let mut t = Terms::baseline(c);
    let mut at = BASELINE.len();
    for i in spec.effects() {
        let e = spec.catalogue[i];
        let n = e.params().len();
        if let Some(own) = p.get(at..at + n) {
            e.apply(own, c, &mut t);
        }
        at += n;
    }
    let basic = p.first().copied().unwrap_or(BASELINE[0].default);
    let r = p
        .get(RESIDUAL_FRACTION)
        .copied()
        .unwrap_or(BASELINE[1].default);
    let surviving = libm::exp(-t.degradation_per_kcycle * t.degradation_rate * c.cycles / 1000.0);
    let tan_deg = |a: f64| libm::tan(a.min(MAX_TOTAL_ANGLE_DEG).to_radians());
    let asperity = surviving * (t.asperity_angle_deg + t.secondary_angle_deg);
    Prediction {
        peak_mpa: t.strength_factor * c.normal_stress_mpa * tan_deg(basic + asperity)
            + t.cohesion_mpa,
        residual_mpa: c.normal_stress_mpa
            * tan_deg(
                t.residual_friction_deg.unwrap_or(basic) + r * surviving * t.asperity_angle_deg,
            ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rom::effects::index_of;

    fn at(angle_deg: f64, normal_stress_mpa: f64, cycles: f64) -> Condition {
        Condition {
            angle_deg,
            normal_stress_mpa,
            amplitude: 0.5,
            cycles,
        }
    }

    #[test]
    fn baseline_is_pattons_law() {
        let spec = ModelSpec::BASELINE;
        let p = Params::from_slice(&spec, &[16.7, 0.0]).unwrap();
        for (i, s) in [(10.0, 1.0), (20.0, 3.0)] {
            let got = predict(&spec, &p, &at(i, s, 50.0));
            let want = s * libm::tan((16.7f64 + i).to_radians());
            assert!((got.peak_mpa - want).abs() < 1e-12, "{got:?} vs {want}");
            let res = s * libm::tan(16.7f64.to_radians());
            assert!((got.residual_mpa - res).abs() < 1e-12);
        }
    }

    #[test]
    fn degradation_then_hardening_gives_a_rise_then_a_fall() {
        let spec = ModelSpec::BASELINE
            .with(index_of("asperity_degradation").unwrap())
            .unwrap()
            .with(index_of("abrasion_hardening").unwrap())
            .unwrap();
        // Layout: basic friction, residual fraction, decay, hardening, hardening cycles.
        let p = Params::from_slice(&spec, &[30.0, 0.1, 1.0, 0.2, 10.0]).unwrap();
        let peak = |n| predict(&spec, &p, &at(30.0, 2.0, n)).peak_mpa;
        assert!(peak(30.0) > peak(0.0), "abrasion hardens first");
        assert!(peak(2000.0) < peak(30.0), "wear wins later");
    }

    #[test]
    fn layout_follows_the_catalogue_and_bounds_are_checked() {
        let spec = ModelSpec::BASELINE
            .with(index_of("cohesion").unwrap())
            .unwrap()
            .with(index_of("shear_through").unwrap())
            .unwrap();
        let names: heapless::Vec<&str, 8> = spec.layout().map(|(_, p)| p.name).collect();
        assert_eq!(
            names.as_slice(),
            [
                "basic_friction_deg",
                "residual_angle_fraction",
                "transition_stress_mpa",
                "cohesion_mpa",
                "bridge_cycles"
            ]
        );
        assert_eq!(
            Params::from_slice(&spec, &[30.0, 0.1, 60.0, -1.0, 10.0]),
            Err(RomError::InvalidParams { index: 3 })
        );
        assert!(Params::from_slice(&spec, &[30.0]).is_err());
        assert_eq!(
            ModelSpec::BASELINE.with(99),
            Err(RomError::UnknownEffect { index: 99 })
        );
    }

    #[test]
    fn sensitivities_need_a_degradation() {
        let amp = index_of("amplitude_sensitivity").unwrap();
        assert!(!ModelSpec::BASELINE.admits(amp));
        let deg = ModelSpec::BASELINE
            .with(index_of("asperity_degradation").unwrap())
            .unwrap();
        assert!(deg.admits(amp));
    }

    #[test]
    fn extreme_parameters_stay_finite() {
        let mut spec = ModelSpec::BASELINE;
        for i in 0..CATALOGUE.len() {
            spec = spec.with(i).unwrap();
        }
        for pick in [0usize, 1] {
            let values: heapless::Vec<f64, MAX_PARAMS> = spec
                .layout()
                .map(|(_, s)| if pick == 0 { s.lower } else { s.upper })
                .collect();
            let p = Params::from_slice(&spec, &values).unwrap();
            for c in [at(89.0, 1000.0, 1e9), at(0.0, 1e-6, 0.0)] {
                let got = predict(&spec, &p, &c);
                assert!(got.peak_mpa.is_finite() && got.residual_mpa.is_finite());
            }
        }
    }
}
