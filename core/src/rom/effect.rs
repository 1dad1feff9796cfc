//! What an effect is: a named physical term of the ROM, with its parameters.
//!
//! An effect reads the test's [`Condition`] and its own parameters and adjusts the
//! [`Terms`] the strength law combines (see [`crate::rom`]). Effects only multiply or add
//! into their terms, so their order does not matter physically; they are applied in
//! catalogue order so that the floating-point bits do not depend on how a user lists them.
//!
//! To add an effect: write one file in `rom/effects/` with a unit struct implementing
//! [`Effect`], and add it to [`crate::rom::effects::CATALOGUE`]. Nothing else changes:
//! `effects`, `compare`, `diagnose`, `fit` and the ledger find it there.

use super::Condition;

/// The two strengths the ROM predicts, and the two columns a table measures them in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// Peak shear strength (`peak_mpa`).
    Peak,
    /// Residual shear strength (`residual_mpa`).
    Residual,
}

impl Quantity {
    /// Both, in report order.
    pub const ALL: [Quantity; 2] = [Quantity::Peak, Quantity::Residual];

    /// The name used in reports and JSON (`peak`, `residual`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Quantity::Peak => "peak",
            Quantity::Residual => "residual",
        }
    }

    /// The table column it is measured in.
    pub fn column(&self) -> &'static str {
        match self {
            Quantity::Peak => "peak_mpa",
            Quantity::Residual => "residual_mpa",
        }
    }

    /// Index into per-quantity arrays (`[peak, residual]`).
    pub fn index(&self) -> usize {
        *self as usize
    }
}

/// Names of the [`Condition`] fields as table columns (docs/measurements.md).
pub const CONDITION_COLUMNS: [&str; 4] = ["angle_deg", "normal_stress_mpa", "amplitude", "cycles"];

/// One parameter of an effect: name, unit, bounds and prior default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name, unique within the effect (`snake_case`, unit suffix where it has one).
    pub name: &'static str,
    /// Unit in words, for the catalogue (`"deg"`, `"MPa"`, `"-"`...).
    pub unit: &'static str,
    pub lower: f64,
    pub upper: f64,
    /// Prior default (where a fit starts; what an unfitted model uses).
    pub default: f64,
    /// Further starting values for the fit, to escape a poor local minimum.
    pub starts: &'static [f64],
}

/// The terms of the strength law (see [`crate::rom`]); the baseline values are those of
/// Patton's law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terms {
    /// Effective first-order asperity angle `i_1` (deg).
    pub asperity_angle_deg: f64,
    /// Extra angle of the second-order teeth `i_2` (deg).
    pub secondary_angle_deg: f64,
    /// Asperity degradation `k` per thousand cycles.
    pub degradation_per_kcycle: f64,
    /// Sensitivity `g` of the degradation rate to the test conditions.
    pub degradation_rate: f64,
    /// Hardening factor `H` on the peak strength.
    pub strength_factor: f64,
    /// Cohesion `c` added to the peak strength (MPa).
    pub cohesion_mpa: f64,
    /// Friction angle of the residual law `phi_r` (deg); `None`: the basic friction angle.
    pub residual_friction_deg: Option<f64>,
}

impl Terms {
    /// Patton's law for this condition: `i_1 = i_w`, nothing else.
    pub fn baseline(c: &Condition) -> Self {
        Terms {
            asperity_angle_deg: c.angle_deg,
            secondary_angle_deg: 0.0,
            degradation_per_kcycle: 0.0,
            degradation_rate: 1.0,
            strength_factor: 1.0,
            cohesion_mpa: 0.0,
            residual_friction_deg: None,
        }
    }
}

/// A named, documented term of the ROM.
pub trait Effect: Sync {
    /// Catalogue name (`snake_case`), as users type it in `--effects`.
    fn name(&self) -> &'static str;
    /// The physical mechanism, in one sentence a rock mechanician would write.
    fn mechanism(&self) -> &'static str;
    /// How its absence shows in the residuals of a model without it.
    fn signature(&self) -> &'static str;
    /// The condition columns it reads ([`CONDITION_COLUMNS`]), so a report can tell which
    /// columns the model uses.
    fn reads(&self) -> &'static [&'static str];
    /// Its parameters, in the order [`Effect::apply`] reads them.
    fn params(&self) -> &'static [ParamSpec];
    /// The strengths its terms reach ([`crate::rom`]'s law: `i_1`, `D` and `phi_r` enter
    /// the residual strength; `i_2`, `H` and `c` only the peak). A diagnosis credits an
    /// effect only for a misfit of a quantity it acts on. The default, both, is the
    /// permissive choice: declare it.
    fn acts_on(&self) -> &'static [Quantity] {
        &Quantity::ALL
    }
    /// Effects that must be in the model for this one to mean anything (by name).
    fn requires(&self) -> &'static [&'static str] {
        &[]
    }
    /// Adjusts the terms for one test; `p` holds this effect's parameters.
    fn apply(&self, p: &[f64], c: &Condition, t: &mut Terms);
}
