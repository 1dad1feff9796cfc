//! The options of one specimen and one test as a user gives them (angle, normal stress,
//! resolution, seed, a TOML configuration, DEM effects, the end displacement), checked into
//! [`RunParams`] for every front end: the CLI's flags and the Python package's keywords.
//!
//! Precedence: the defaults (the calibrated set), then the configuration file, then each
//! option given. A bad value is an [`OptionError`] naming its [`Field`]; each front end
//! names the field its own way (`--normal-stress`, `normal_stress_mpa`), so the reasons
//! read the same everywhere.

use crate::config;
use rockjoint_core::params::{Resolution, RunParams};
use std::path::PathBuf;

/// Which option was bad.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    Angle,
    NormalStress,
    Resolution,
    /// The fine band of a graded specimen: its disc size.
    Band,
    /// The fine band's margin beyond the teeth.
    BandMargin,
    Threads,
    Effects,
    MaxDisp,
    /// The configuration file: its reason already names the file (and line).
    Config,
}

/// A bad option: which one, and why (without the option's name).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OptionError {
    pub field: Field,
    pub reason: String,
}

impl OptionError {
    fn new(field: Field, reason: String) -> Self {
        OptionError { field, reason }
    }
}

/// The specimen and test options; `None` leaves the configuration's (or default) value.
#[derive(Clone, Debug, Default)]
pub struct SpecimenOptions {
    /// Primary asperity angle i_w (deg), in [0, 75).
    pub angle_deg: Option<f64>,
    /// Constant normal stress (MPa), in (0, 100].
    pub normal_stress_mpa: Option<f64>,
    /// `coarse`, `graded`, `medium`, `paper` or a radius factor in [0.5, 20].
    pub resolution: Option<String>,
    /// A graded specimen's fine band about the joint ([`rockjoint_core::specimen::grading`]):
    /// its disc size as a resolution (`medium`, `paper`, a radius factor no larger than the
    /// specimen's), or `none` for a uniform specimen.
    pub band: Option<String>,
    /// The band's margin beyond the teeth on each side (mm), in [0, 50].
    pub band_margin_mm: Option<f64>,
    pub seed: Option<u64>,
    /// A TOML file with any parameter of docs/design.md.
    pub config: Option<PathBuf>,
    /// DEM micro-effects to switch on ([`config::apply_effects`]).
    pub effects: Option<Vec<String>>,
    /// Shear displacement at which the test stops (mm), in (0, 50].
    pub max_disp_mm: Option<f64>,
    /// Worker threads, at least 1 (results do not depend on it).
    pub threads: Option<usize>,
}

/// The named resolution `s` spells, if it is one.
fn named_resolution(s: &str) -> Option<Resolution> {
    Resolution::from_name(s)
}

/// Parses a resolution name or radius factor: the factor and the name `summary.json` gives.
pub fn parse_resolution(s: &str) -> Result<(f64, String), OptionError> {
    if let Some(r) = named_resolution(s) {
        return Ok((r.radius_factor(), r.name().to_string()));
    }
    match s.parse::<f64>() {
        Ok(f) if f.is_finite() && (0.5..=20.0).contains(&f) => Ok((f, format!("factor {f}"))),
        _ => Err(OptionError::new(
            Field::Resolution,
            format!(
                "expected coarse, graded, medium, paper or a radius factor in [0.5, 20], got `{s}`"
            ),
        )),
    }
}

/// The parameter set a resolution starts from, and its name: a named one's own
/// ([`RunParams::at`]: coarse has its calibrated set), a radius factor the defaults on
/// uniform discs of that factor.
pub fn resolution_base(s: &str) -> Result<(RunParams, String), OptionError> {
    let (factor, name) = parse_resolution(s)?;
    let p = match named_resolution(s) {
        Some(r) => RunParams::at(r),
        None => {
            let mut p = RunParams::default();
            p.specimen.radius_factor = factor;
            p.specimen.band_radius_factor = 0.0;
            p
        }
    };
    Ok((p, name))
}

/// Checks a shear displacement limit (mm) and sets it.
pub fn set_max_disp(p: &mut RunParams, max_disp_mm: Option<f64>) -> Result<(), OptionError> {
    if let Some(d) = max_disp_mm {
        if !(d.is_finite() && d > 0.0 && d <= 50.0) {
            return Err(OptionError::new(
                Field::MaxDisp,
                format!("must be in (0, 50] mm, got {d}"),
            ));
        }
        p.loading.max_disp_m = d * 1e-3;
    }
    Ok(())
}

impl SpecimenOptions {
    /// The run parameters and the resolution's name: the set the resolution starts from
    /// ([`resolution_base`]; without one, the defaults), then the configuration over it,
    /// then the options.
    pub fn params(&self) -> Result<(RunParams, String), OptionError> {
        let base = match &self.resolution {
            Some(r) => resolution_base(r)?.0,
            None => RunParams::default(),
        };
        match &self.config {
            Some(path) => {
                let p = config::load_over(path, &base)
                    .map_err(|e| OptionError::new(Field::Config, e.0))?;
                self.over(p, true)
            }
            None => self.over(base, false),
        }
    }

    /// The options applied over `p`; `configured`: `p` is a configuration (read by the
    /// caller) rather than the defaults, so without a resolution given its radius factor
    /// names it.
    pub fn over(
        &self,
        mut p: RunParams,
        configured: bool,
    ) -> Result<(RunParams, String), OptionError> {
        let mut resolution = "medium".to_string();
        if let Some(a) = self.angle_deg {
            if !(a.is_finite() && (0.0..75.0).contains(&a)) {
                return Err(OptionError::new(
                    Field::Angle,
                    format!("must be in [0, 75) degrees, got {a}"),
                ));
            }
            p.specimen.angle_deg = a;
        }
        if let Some(s) = self.normal_stress_mpa {
            if !(s.is_finite() && s > 0.0 && s <= 100.0) {
                return Err(OptionError::new(
                    Field::NormalStress,
                    format!("must be in (0, 100] MPa, got {s}"),
                ));
            }
            p.loading.normal_stress_pa = s * 1e6;
        }
        if let Some(r) = &self.resolution {
            let (f, name) = parse_resolution(r)?;
            p.specimen.radius_factor = f;
            resolution = name;
        } else if configured {
            resolution = format!("factor {}", p.specimen.radius_factor);
        }
        if let Some(b) = &self.band {
            p.specimen.band_radius_factor = if b == "none" {
                0.0
            } else if named_resolution(b).is_some_and(Resolution::is_graded) {
                return Err(OptionError::new(
                    Field::Band,
                    format!(
                        "the band's discs are uniform: coarse, medium, paper, a radius factor \
                         or none, got `{b}`"
                    ),
                ));
            } else {
                let (f, _) = parse_resolution(b)
                    .map_err(|e| OptionError::new(Field::Band, format!("{} or none", e.reason)))?;
                if f > p.specimen.radius_factor {
                    return Err(OptionError::new(
                        Field::Band,
                        format!(
                            "the band's discs (radius factor {f:.4}) must not be larger than \
                             the specimen's ({:.4}): a finer resolution than the specimen's",
                            p.specimen.radius_factor
                        ),
                    ));
                }
                f
            };
        }
        if let Some(m) = self.band_margin_mm {
            if !(m.is_finite() && (0.0..=50.0).contains(&m)) {
                return Err(OptionError::new(
                    Field::BandMargin,
                    format!("must be in [0, 50] mm, got {m}"),
                ));
            }
            p.specimen.band_margin_m = m * 1e-3;
        }
        if p.specimen.band_radius_factor > 0.0 {
            resolution = format!(
                "{resolution}, band factor {:.4}",
                p.specimen.band_radius_factor
            );
        }
        if let Some(seed) = self.seed {
            p.specimen.seed = seed;
        }
        if self.threads == Some(0) {
            return Err(OptionError::new(
                Field::Threads,
                "must be at least 1".into(),
            ));
        }
        if let Some(names) = &self.effects {
            config::apply_effects(&mut p, names)
                .map_err(|e| OptionError::new(Field::Effects, e.0))?;
        }
        set_max_disp(&mut p, self.max_disp_mm)?;
        Ok((p, resolution))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_bad_option_is_named_with_its_reason() {
        let bad = |o: SpecimenOptions| o.params().unwrap_err();
        let e = bad(SpecimenOptions {
            angle_deg: Some(80.0),
            ..Default::default()
        });
        assert_eq!(e.field, Field::Angle);
        assert_eq!(e.reason, "must be in [0, 75) degrees, got 80");
        let e = bad(SpecimenOptions {
            normal_stress_mpa: Some(f64::NAN),
            ..Default::default()
        });
        assert_eq!(e.field, Field::NormalStress);
        let e = bad(SpecimenOptions {
            resolution: Some("fine".into()),
            ..Default::default()
        });
        assert_eq!(e.field, Field::Resolution);
        assert!(e.reason.contains("`fine`"), "{}", e.reason);
        let e = bad(SpecimenOptions {
            effects: Some(vec!["no_such_effect".into()]),
            ..Default::default()
        });
        assert_eq!(e.field, Field::Effects);
        assert!(e.reason.contains("bond_fatigue"), "{}", e.reason);
        let e = bad(SpecimenOptions {
            max_disp_mm: Some(-1.0),
            ..Default::default()
        });
        assert_eq!(e.field, Field::MaxDisp);
        let e = bad(SpecimenOptions {
            band: Some("fine".into()),
            ..Default::default()
        });
        assert_eq!(e.field, Field::Band);
        assert!(e.reason.ends_with("got `fine` or none"), "{}", e.reason);
        let e = bad(SpecimenOptions {
            resolution: Some("medium".into()),
            band: Some("coarse".into()),
            ..Default::default()
        });
        assert_eq!(e.field, Field::Band);
        assert!(e.reason.contains("must not be larger"), "{}", e.reason);
        let e = bad(SpecimenOptions {
            band_margin_mm: Some(f64::NAN),
            ..Default::default()
        });
        assert_eq!(e.field, Field::BandMargin);
        let e = bad(SpecimenOptions {
            config: Some("/no/such/config.toml".into()),
            ..Default::default()
        });
        assert_eq!(e.field, Field::Config);
        assert!(e.reason.starts_with("/no/such/config.toml: cannot read"));
    }

    #[test]
    fn options_override_the_defaults_and_name_the_resolution() {
        let (p, name) = SpecimenOptions {
            angle_deg: Some(45.0),
            normal_stress_mpa: Some(4.0),
            resolution: Some("coarse".into()),
            seed: Some(7),
            max_disp_mm: Some(2.5),
            ..Default::default()
        }
        .params()
        .unwrap();
        assert_eq!(p.specimen.angle_deg, 45.0);
        assert_eq!(p.loading.normal_stress_pa, 4.0e6);
        assert_eq!(p.specimen.seed, 7);
        assert_eq!(p.loading.max_disp_m, 2.5e-3);
        assert_eq!(p.specimen.radius_factor, Resolution::Coarse.radius_factor());
        assert_eq!(name, "coarse");
        let (q, name) = SpecimenOptions::default().params().unwrap();
        assert_eq!(name, "medium");
        assert_eq!(
            q.specimen.angle_deg,
            RunParams::default().specimen.angle_deg
        );
    }

    #[test]
    fn a_named_resolution_starts_from_its_own_set_under_the_configuration() {
        let coarse = |config: Option<PathBuf>| {
            SpecimenOptions {
                resolution: Some("coarse".into()),
                config,
                ..Default::default()
            }
            .params()
            .unwrap()
            .0
        };
        assert_eq!(coarse(None), RunParams::calibrated_coarse());
        // A configuration's keys win over the set, the option's resolution over both.
        let dir = std::env::temp_dir().join(format!("rj-options-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("friction.toml");
        std::fs::write(
            &path,
            "[material]\njoint_friction = 0.41\n[specimen]\nradius_factor = 3.0\n",
        )
        .unwrap();
        let p = coarse(Some(path.clone()));
        let mut expected = RunParams::calibrated_coarse();
        expected.material.joint_friction = 0.41;
        assert_eq!(p, expected);
        std::fs::remove_dir_all(&dir).unwrap();
        // The graded resolution: its own set; not a band.
        let graded = SpecimenOptions {
            resolution: Some("graded".into()),
            ..Default::default()
        };
        let (p, name) = graded.params().unwrap();
        assert_eq!(p, RunParams::graded());
        assert_eq!(name, "graded, band factor 2.3522");
        let e = SpecimenOptions {
            band: Some("graded".into()),
            ..Default::default()
        }
        .params()
        .unwrap_err();
        assert_eq!(e.field, Field::Band);
        assert!(e.reason.contains("`graded`"), "{}", e.reason);
        // A radius factor: the defaults, uniform discs of that factor.
        let (p, name) = resolution_base("3.5").unwrap();
        assert_eq!(name, "factor 3.5");
        assert_eq!(p.specimen.radius_factor, 3.5);
        assert_eq!(p.material, RunParams::default().material);
        assert_eq!(
            resolution_base("fine").unwrap_err().field,
            Field::Resolution
        );
    }
}
