//! The free parameters as a point of the search: named fields of [`RunParams`], set by
//! name, and a map from the optimiser's unbounded coordinates onto their bounds.
//!
//! A field is named by its TOML path (`material.bond_tensile_strength_pa`), the same key a
//! `--config` file sets, so a targets file and a config speak one language. Only real
//! fields are free (integers and switches are not searched).
//!
//! Nelder-Mead searches an unbounded space; each coordinate `u` is folded onto `[0, 1]`
//! by a triangle wave (`u mod 2`, reflected above 1) and then onto the parameter's bounds,
//! linearly or on a log scale. The fold is continuous, so a simplex that steps over a bound
//! sees the objective mirrored there instead of a flat plateau (as clamping would give).

use rockjoint_core::params::RunParams;
use serde::Deserialize;

/// Which stage fits a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    Intact,
    Joint,
}

impl Stage {
    pub fn name(self) -> &'static str {
        match self {
            Stage::Intact => "intact",
            Stage::Joint => "joint",
        }
    }
}

/// A free micro-parameter: a dotted field of [`RunParams`], its bounds and its start.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FreeParameter {
    pub name: String,
    pub min: f64,
    pub max: f64,
    /// Where the search starts (default: the base configuration's value, clamped).
    pub start: f64,
    pub stage: Stage,
    /// Searched on a log scale (moduli, strengths spanning a decade).
    pub log: bool,
    /// Fields scaled by the same factor as this one (`value / base value`): a strength's
    /// scatter, or the particle modulus with the bond modulus.
    pub scale_with: Vec<String>,
}

fn as_table(p: &RunParams) -> Result<toml::Table, String> {
    toml::Table::try_from(p).map_err(|e| format!("parameters do not serialise: {e}"))
}

/// The value of the real field `name` (`section.field`).
pub fn field_value(p: &RunParams, name: &str) -> Result<f64, String> {
    let table = as_table(p)?;
    let mut node: &toml::Value = &toml::Value::Table(table);
    for part in name.split('.') {
        node = node
            .as_table()
            .and_then(|t| t.get(part))
            .ok_or_else(|| unknown(name))?;
    }
    match node {
        toml::Value::Float(v) => Ok(*v),
        toml::Value::Table(_) => Err(format!("`{name}` is a section, not a parameter")),
        _ => Err(format!(
            "`{name}` is not a real-valued parameter (only real parameters can be free)"
        )),
    }
}

fn unknown(name: &str) -> String {
    format!(
        "unknown parameter `{name}` (a real field of the configuration, e.g. \
         material.bond_tensile_strength_pa; docs/design.md lists them)"
    )
}

/// Sets the real field `name` to `value`.
pub fn set_field(p: &mut RunParams, name: &str, value: f64) -> Result<(), String> {
    field_value(p, name)?;
    let mut table = as_table(p)?;
    let parts: Vec<&str> = name.split('.').collect();
    let (leaf, path) = parts.split_last().ok_or_else(|| unknown(name))?;
    let mut node = &mut table;
    for part in path {
        node = node
            .get_mut(*part)
            .and_then(|v| v.as_table_mut())
            .ok_or_else(|| unknown(name))?;
    }
    node.insert((*leaf).to_string(), toml::Value::Float(value));
    *p = table
        .try_into()
        .map_err(|e| format!("`{name}` = {value}: {e}"))?;
    Ok(())
}

/// Folds an unbounded coordinate onto `[0, 1]` (a triangle wave of period 2).
pub fn fold(u: f64) -> f64 {
    let t = u.rem_euclid(2.0);
    if t > 1.0 {
        2.0 - t
    } else {
        t
    }
}

impl FreeParameter {
    /// The value at the unit coordinate `t` in `[0, 1]`; the start's own coordinate gives
    /// the start exactly (the map and its inverse round), so the search's first point is
    /// the base configuration itself, with its cached packings and runs.
    pub fn at_unit(&self, t: f64) -> f64 {
        if t == self.unit_of(self.start) {
            return self.start;
        }
        if self.log {
            (self.min.ln() + t * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + t * (self.max - self.min)
        }
    }

    /// The unit coordinate of `value` (inverse of [`FreeParameter::at_unit`]).
    pub fn unit_of(&self, value: f64) -> f64 {
        let t = if self.log {
            (value.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (value - self.min) / (self.max - self.min)
        };
        t.clamp(0.0, 1.0)
    }
}

/// The parameter values at the optimiser's point `u`.
pub fn values_at(free: &[FreeParameter], u: &[f64]) -> Vec<f64> {
    free.iter()
        .zip(u)
        .map(|(f, &x)| f.at_unit(fold(x)))
        .collect()
}

/// `base` with the free parameters set to `values`, and each one's `scale_with` fields
/// scaled by `value / base value`.
pub fn apply(
    base: &RunParams,
    free: &[FreeParameter],
    values: &[f64],
) -> Result<RunParams, String> {
    let mut p = *base;
    for (f, &v) in free.iter().zip(values) {
        let b = field_value(base, &f.name)?;
        set_field(&mut p, &f.name, v)?;
        for other in &f.scale_with {
            let o = field_value(base, other)?;
            // b != 0 is checked when the targets file is read.
            set_field(&mut p, other, o * v / b)?;
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn free(name: &str, min: f64, max: f64, log: bool) -> FreeParameter {
        FreeParameter {
            name: name.into(),
            min,
            max,
            start: min,
            stage: Stage::Intact,
            log,
            scale_with: vec![],
        }
    }

    #[test]
    fn fields_are_read_and_set_by_their_config_names() {
        let mut p = RunParams {
            material: rockjoint_core::params::MaterialParams::paper(),
            ..RunParams::default()
        };
        assert_eq!(
            field_value(&p, "material.joint_friction"),
            Ok(0.3),
            "Table 4"
        );
        set_field(&mut p, "loading.shear_velocity_m_s", 0.05).unwrap();
        assert_eq!(p.loading.shear_velocity_m_s, 0.05);
        set_field(&mut p, "effects.bond_fatigue.rate", 0.1).unwrap();
        assert_eq!(p.effects.bond_fatigue.rate, 0.1);
        set_field(&mut p, "effects.joint_wear.coefficient", 1e-2).unwrap();
        assert_eq!(p.effects.joint_wear.coefficient, 1e-2);
        for bad in [
            "material.frction",
            "material",
            "specimen.seed",
            "material.bonds_unbreakable",
            "",
        ] {
            assert!(field_value(&p, bad).is_err(), "{bad}");
            assert!(set_field(&mut p, bad, 1.0).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_fold_is_continuous_and_inside_the_bounds() {
        for (u, t) in [
            (0.0, 0.0),
            (0.5, 0.5),
            (1.0, 1.0),
            (1.25, 0.75),
            (-0.25, 0.25),
            (2.5, 0.5),
        ] {
            assert!((fold(u) - t).abs() < 1e-12, "{u}");
        }
        let mut f = free("material.bond_modulus_pa", 1e9, 100e9, true);
        assert!((f.at_unit(0.5) - 10e9).abs() < 1.0, "geometric midpoint");
        f.start = 13.5e9;
        assert_eq!(f.at_unit(f.unit_of(13.5e9)), 13.5e9, "the start exactly");
        assert!((f.at_unit(f.unit_of(30e9)) - 30e9).abs() < 1.0);
        let g = free("material.joint_friction", 0.1, 0.5, false);
        assert!((g.at_unit(0.5) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn scale_with_keeps_the_ratio() {
        let mut f = free("material.bond_tensile_strength_pa", 10e6, 40e6, false);
        f.scale_with = vec!["material.bond_tensile_strength_sd_pa".into()];
        let p = apply(&RunParams::default(), &[f], &[11.25e6]).unwrap();
        assert_eq!(p.material.bond_tensile_strength_pa, 11.25e6);
        assert_eq!(p.material.bond_tensile_strength_sd_pa, 2.5e6);
    }
}
