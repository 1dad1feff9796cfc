//! Sweep plans: a grid and/or a list of test conditions, in TOML.
//!
//! ```toml
//! [defaults]              # every condition starts from these (all optional)
//! resolution = "coarse"   # coarse | medium | paper | a radius factor
//! band = "medium"         # a graded specimen's fine band (a finer resolution), or "none"
//! max_disp_mm = 10.0
//! amplitude = 0.5         # cyclic amplitude (used where cycles > 0)
//! reversal = "smooth"     # smooth | instant: how the cycles reverse (protocol::cyclic)
//! seed = 1
//! config = "params.toml"  # a run configuration (relative to the plan file)
//!
//! [grid]                  # the cartesian product of these lists
//! angle_deg = [15.0, 30.0, 45.0]
//! normal_stress_mpa = [1.0, 2.0]
//! cycles = [0, 20, 50]    # 0 = a direct shear test
//! amplitude = [0.3, 0.5]
//! seed = [1, 2]
//! reversal = ["smooth", "instant"]
//! band = ["none", "medium"]
//!
//! [[run]]                 # and/or single conditions
//! angle_deg = 30.0
//! normal_stress_mpa = 4.0
//! cycles = 100
//! ```
//!
//! Conditions are numbered in plan order: the grid first (last key varying fastest, in the
//! order angle, normal stress, amplitude, cycles, seed, resolution, band, reversal; `cycles = 0`,
//! a direct test, is taken with the first amplitude only), then the runs. A condition's
//! `reversal` overrides the config's `loading.reversal`. Unknown keys are errors with line
//! and column. `effects` (in `[defaults]` or a `[[run]]`) lists DEM micro-effects to switch
//! on (`bond_fatigue`, `joint_dilation`; their parameters come from the `config` file's
//! `[effects.NAME]`).

use crate::args::parse_resolution;
use crate::InputError;
use std::path::{Path, PathBuf};

#[derive(serde::Deserialize, Debug, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct Defaults {
    pub resolution: Option<String>,
    pub band: Option<String>,
    pub max_disp_mm: Option<f64>,
    pub amplitude: Option<f64>,
    pub seed: Option<u64>,
    pub reversal: Option<String>,
    pub config: Option<PathBuf>,
    pub effects: Option<Vec<String>>,
}

#[derive(serde::Deserialize, Debug, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    pub angle_deg: Option<Vec<f64>>,
    pub normal_stress_mpa: Option<Vec<f64>>,
    pub amplitude: Option<Vec<f64>>,
    pub cycles: Option<Vec<i64>>,
    pub seed: Option<Vec<u64>>,
    pub resolution: Option<Vec<String>>,
    pub band: Option<Vec<String>>,
    pub reversal: Option<Vec<String>>,
}

#[derive(serde::Deserialize, Debug, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct RunEntry {
    pub angle_deg: Option<f64>,
    pub normal_stress_mpa: Option<f64>,
    pub amplitude: Option<f64>,
    pub cycles: Option<i64>,
    pub seed: Option<u64>,
    pub resolution: Option<String>,
    pub band: Option<String>,
    pub reversal: Option<String>,
    pub effects: Option<Vec<String>>,
}

#[derive(serde::Deserialize, Debug, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    #[serde(default)]
    pub defaults: Defaults,
    pub grid: Option<Grid>,
    #[serde(default)]
    pub run: Vec<RunEntry>,
}

/// One test of a plan, checked.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Condition {
    /// `S0001`, ... in plan order.
    pub test_id: String,
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    /// Cyclic amplitude; 0 for a direct test.
    pub amplitude: f64,
    pub cycles: u32,
    pub seed: u64,
    pub resolution: String,
    /// A graded specimen's fine band (a resolution, or `none` for a uniform specimen);
    /// not given: the config's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<String>,
    pub max_disp_mm: f64,
    /// DEM micro-effects switched on (sorted, no duplicates).
    #[serde(default)]
    pub effects: Vec<String>,
    /// `smooth` or `instant`; none: the config's `loading.reversal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reversal: Option<String>,
}

/// A checked plan.
#[derive(Debug, Clone)]
pub struct Plan {
    pub conditions: Vec<Condition>,
    pub config: Option<PathBuf>,
    /// FNV-1a of the plan text (identifies the plan of a sweep directory).
    pub hash: u64,
}

fn bad(path: &Path, msg: String) -> InputError {
    InputError(format!("{}: {msg}", path.display()))
}

impl Plan {
    /// Reads and checks a plan file.
    pub fn read(path: &Path) -> Result<Plan, InputError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| bad(path, format!("cannot read: {e}")))?;
        Plan::parse(path, &text)
    }

    /// Parses and checks plan text; `path` is for messages and relative `config` paths.
    pub fn parse(path: &Path, text: &str) -> Result<Plan, InputError> {
        let file: PlanFile = rockjoint_run::config::parse_as(text).map_err(|e| bad(path, e))?;
        let d = &file.defaults;
        let mut raw: Vec<RunEntry> = Vec::new();
        if let Some(g) = &file.grid {
            let list = |v: &Option<Vec<f64>>| {
                v.clone()
                    .map(|v| v.into_iter().map(Some).collect())
                    .unwrap_or_else(|| vec![None])
            };
            let angles: Vec<Option<f64>> = list(&g.angle_deg);
            let stresses: Vec<Option<f64>> = list(&g.normal_stress_mpa);
            let amps: Vec<Option<f64>> = list(&g.amplitude);
            let cycles: Vec<Option<i64>> = g
                .cycles
                .clone()
                .map(|v| v.into_iter().map(Some).collect())
                .unwrap_or_else(|| vec![None]);
            let seeds: Vec<Option<u64>> = g
                .seed
                .clone()
                .map(|v| v.into_iter().map(Some).collect())
                .unwrap_or_else(|| vec![None]);
            let resolutions: Vec<Option<String>> = g
                .resolution
                .clone()
                .map(|v| v.into_iter().map(Some).collect())
                .unwrap_or_else(|| vec![None]);
            let bands: Vec<Option<String>> = g
                .band
                .clone()
                .map(|v| v.into_iter().map(Some).collect())
                .unwrap_or_else(|| vec![None]);
            let reversals: Vec<Option<String>> = g
                .reversal
                .clone()
                .map(|v| v.into_iter().map(Some).collect())
                .unwrap_or_else(|| vec![None]);
            for &a in &angles {
                for &s in &stresses {
                    for (k, &amp) in amps.iter().enumerate() {
                        for &n in &cycles {
                            // A direct test has no amplitude: one per specimen, not one
                            // per amplitude of the list.
                            if n == Some(0) && k > 0 {
                                continue;
                            }
                            for &seed in &seeds {
                                for r in &resolutions {
                                    for b in &bands {
                                        for rev in &reversals {
                                            raw.push(RunEntry {
                                                angle_deg: a,
                                                normal_stress_mpa: s,
                                                amplitude: amp,
                                                cycles: n,
                                                seed,
                                                resolution: r.clone(),
                                                band: b.clone(),
                                                reversal: rev.clone(),
                                                effects: None,
                                            });
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        raw.extend(file.run.iter().cloned());
        if raw.is_empty() {
            return Err(bad(
                path,
                "no conditions: give a [grid] or [[run]] entries".into(),
            ));
        }
        let mut conditions = Vec::with_capacity(raw.len());
        for (i, r) in raw.iter().enumerate() {
            let id = format!("S{:04}", i + 1);
            let at =
                |field: &str, msg: String| bad(path, format!("condition {id}: {field}: {msg}"));
            let angle = r
                .angle_deg
                .ok_or_else(|| at("angle_deg", "missing".into()))?;
            if !(angle.is_finite() && (0.0..75.0).contains(&angle)) {
                return Err(at(
                    "angle_deg",
                    format!("must be in [0, 75) degrees, got {angle}"),
                ));
            }
            let sigma = r
                .normal_stress_mpa
                .ok_or_else(|| at("normal_stress_mpa", "missing".into()))?;
            if !(sigma.is_finite() && sigma > 0.0 && sigma <= 100.0) {
                return Err(at(
                    "normal_stress_mpa",
                    format!("must be in (0, 100] MPa, got {sigma}"),
                ));
            }
            let n = r.cycles.unwrap_or(0);
            let cycles = u32::try_from(n)
                .map_err(|_| at("cycles", format!("must be a whole number >= 0, got {n}")))?;
            let amplitude = if cycles == 0 {
                0.0
            } else {
                let a = r
                    .amplitude
                    .or(d.amplitude)
                    .ok_or_else(|| at("amplitude", "missing (needed where cycles > 0)".into()))?;
                if !(a.is_finite() && a > 0.0 && a < 1.0) {
                    return Err(at("amplitude", format!("must be in (0, 1), got {a}")));
                }
                a
            };
            let resolution = r
                .resolution
                .clone()
                .or(d.resolution.clone())
                .unwrap_or_else(|| "coarse".into());
            let (factor, _) = parse_resolution(&resolution).map_err(|e| at("resolution", e.0))?;
            let band = r.band.clone().or(d.band.clone());
            if let Some(b) = band.as_ref().filter(|b| *b != "none") {
                let (f, _) = parse_resolution(b).map_err(|e| {
                    at(
                        "band",
                        format!("{} or none", e.0.trim_start_matches("--resolution: ")),
                    )
                })?;
                if f > factor {
                    return Err(at(
                        "band",
                        format!(
                            "`{b}` has larger discs than the specimen's resolution `{resolution}`"
                        ),
                    ));
                }
            }
            let reversal = r.reversal.clone().or(d.reversal.clone());
            if let Some(name) = &reversal {
                if rockjoint_core::params::Reversal::from_name(name).is_none() {
                    return Err(at(
                        "reversal",
                        format!("expected smooth or instant, got `{name}`"),
                    ));
                }
            }
            let mut effects = r.effects.clone().or(d.effects.clone()).unwrap_or_default();
            effects.sort();
            effects.dedup();
            let mut probe = rockjoint_core::params::RunParams::default();
            crate::args::apply_effects(&mut probe, &effects)
                .map_err(|e| at("effects", e.0.trim_start_matches("--effects: ").into()))?;
            let max_disp_mm = d.max_disp_mm.unwrap_or(10.0);
            if !(max_disp_mm.is_finite() && max_disp_mm > 0.0 && max_disp_mm <= 50.0) {
                return Err(bad(
                    path,
                    format!("defaults.max_disp_mm: must be in (0, 50], got {max_disp_mm}"),
                ));
            }
            conditions.push(Condition {
                test_id: id,
                angle_deg: angle,
                normal_stress_mpa: sigma,
                amplitude,
                cycles,
                seed: r.seed.or(d.seed).unwrap_or(1),
                resolution,
                band,
                max_disp_mm,
                effects,
                reversal,
            });
        }
        let config = d.config.as_ref().map(|c| {
            if c.is_absolute() {
                c.clone()
            } else {
                path.parent().unwrap_or(Path::new(".")).join(c)
            }
        });
        Ok(Plan {
            conditions,
            config,
            hash: rockjoint_run::measurements::fnv1a(text.as_bytes()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Plan, InputError> {
        Plan::parse(Path::new("plan.toml"), text)
    }

    #[test]
    fn grid_then_runs_in_plan_order() {
        let p = parse(
            "[defaults]\namplitude = 0.5\n[grid]\nangle_deg = [15.0, 30.0]\nnormal_stress_mpa = [1.0]\ncycles = [0, 20]\n[[run]]\nangle_deg = 45.0\nnormal_stress_mpa = 4.0\n",
        )
        .unwrap();
        let c = &p.conditions;
        assert_eq!(c.len(), 5);
        assert_eq!(
            (c[0].angle_deg, c[0].cycles, c[0].amplitude),
            (15.0, 0, 0.0)
        );
        assert_eq!(
            (c[1].angle_deg, c[1].cycles, c[1].amplitude),
            (15.0, 20, 0.5)
        );
        assert_eq!((c[2].angle_deg, c[2].cycles), (30.0, 0));
        assert_eq!(
            (c[4].test_id.as_str(), c[4].angle_deg, c[4].cycles),
            ("S0005", 45.0, 0)
        );
        assert_eq!(c[4].resolution, "coarse");
        assert!(c[4].effects.is_empty());
        // Several amplitudes: each specimen's direct test once, with the first.
        let p = parse(
            "[grid]\nangle_deg = [15.0]\nnormal_stress_mpa = [1.0]\namplitude = [0.3, 0.8]\ncycles = [0, 20]\nseed = [1, 2]\n",
        )
        .unwrap();
        let got: Vec<(f64, u32, u64)> = p
            .conditions
            .iter()
            .map(|c| (c.amplitude, c.cycles, c.seed))
            .collect();
        assert_eq!(
            got,
            [
                (0.0, 0, 1),
                (0.0, 0, 2),
                (0.3, 20, 1),
                (0.3, 20, 2),
                (0.8, 20, 1),
                (0.8, 20, 2)
            ]
        );
        let p = parse(
            "[defaults]\neffects = [\"joint_dilation\", \"bond_fatigue\"]\n[[run]]\nangle_deg = 45.0\nnormal_stress_mpa = 4.0\n[[run]]\nangle_deg = 45.0\nnormal_stress_mpa = 4.0\neffects = []\n",
        )
        .unwrap();
        assert_eq!(p.conditions[0].effects, ["bond_fatigue", "joint_dilation"]);
        assert!(p.conditions[1].effects.is_empty(), "a run's own list wins");
        // Reversal varies fastest in the grid; a run's own wins over the defaults'.
        let p = parse(
            "[defaults]\namplitude = 0.5\nreversal = \"instant\"\n[grid]\nangle_deg = [30.0]\nnormal_stress_mpa = [2.0]\ncycles = [20, 50]\nreversal = [\"smooth\", \"instant\"]\n[[run]]\nangle_deg = 45.0\nnormal_stress_mpa = 4.0\n[[run]]\nangle_deg = 45.0\nnormal_stress_mpa = 4.0\nreversal = \"smooth\"\n",
        )
        .unwrap();
        let got: Vec<(u32, Option<&str>)> = p
            .conditions
            .iter()
            .map(|c| (c.cycles, c.reversal.as_deref()))
            .collect();
        assert_eq!(
            got,
            [
                (20, Some("smooth")),
                (20, Some("instant")),
                (50, Some("smooth")),
                (50, Some("instant")),
                (0, Some("instant")),
                (0, Some("smooth")),
            ]
        );
        // The band varies after the resolution; `none` is kept (it overrides a config's).
        let p = parse(
            "[defaults]\nband = \"medium\"\n[grid]\nangle_deg = [30.0]\nnormal_stress_mpa = [2.0]\nseed = [1, 2]\nband = [\"none\", \"paper\"]\n[[run]]\nangle_deg = 45.0\nnormal_stress_mpa = 4.0\n",
        )
        .unwrap();
        let got: Vec<(u64, Option<&str>)> = p
            .conditions
            .iter()
            .map(|c| (c.seed, c.band.as_deref()))
            .collect();
        assert_eq!(
            got,
            [
                (1, Some("none")),
                (1, Some("paper")),
                (2, Some("none")),
                (2, Some("paper")),
                (1, Some("medium")),
            ]
        );
    }

    #[test]
    fn bad_plans_are_refused_naming_the_field() {
        for (text, needle) in [
            ("[grid]\nangle = [1.0]\n", "line 2"),
            ("[grid]\nangle_deg = [80.0]\nnormal_stress_mpa = [1.0]\n", "angle_deg"),
            ("[grid]\nangle_deg = [15.0]\nnormal_stress_mpa = [-1.0]\n", "normal_stress_mpa"),
            ("[grid]\nangle_deg = [15.0]\nnormal_stress_mpa = [1.0]\ncycles = [5]\n", "amplitude"),
            ("[defaults]\namplitude = 1.5\n[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\ncycles = 5\n", "amplitude"),
            ("[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\ncycles = -1\n", "cycles"),
            ("[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\nresolution = \"ultra\"\n", "resolution"),
            ("[defaults]\neffects = [\"moonlight\"]\n[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\n", "effects"),
            ("[defaults]\nseed = 1\n", "no conditions"),
            ("[defaults]\nband = \"fine\"\n[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\n", "condition S0001: band: expected coarse"),
            ("[defaults]\nresolution = \"medium\"\nband = \"coarse\"\n[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\n", "larger discs than"),
            ("[defaults]\nreversal = \"sudden\"\n[[run]]\nangle_deg = 15.0\nnormal_stress_mpa = 1.0\n", "condition S0001: reversal"),
        ] {
            let e = parse(text).unwrap_err().0;
            assert!(e.contains(needle), "{text:?}: {e}");
            assert!(e.starts_with("plan.toml"), "{e}");
        }
    }
}
