//! Run configuration: TOML files with the sections of [`RunParams`] in SI units.
//!
//! ```toml
//! [material]            # paper Tables 3 and 4
//! particle_friction = 0.5
//! [specimen]
//! angle_deg = 30.0
//! [loading]
//! normal_stress_pa = 2.0e6
//! ```
//!
//! Unknown keys are errors (with line and column), so a typo never silently falls back
//! to a default.

use crate::error::InputError;
use rockjoint_core::params::RunParams;
use std::path::Path;

/// Reads a TOML configuration file.
pub fn load(path: &Path) -> Result<RunParams, InputError> {
    load_over(path, &RunParams::default())
}

/// Reads a TOML configuration file over `base`: what the file leaves out is `base`'s.
pub fn load_over(path: &Path, base: &RunParams) -> Result<RunParams, InputError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", path.display())))?;
    parse_over(&text, base).map_err(|e| InputError(format!("{}: {e}", path.display())))
}

/// Whether the configuration file sets `[table] key` itself (rather than leaving it to the
/// default). A file that does not read or parse answers `false`: [`load`] reports it.
pub fn sets(path: &Path, table: &str, key: &str) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .and_then(|t| t.get(table)?.as_table()?.get(key).cloned())
        .is_some()
}

/// Parses TOML text over the defaults (errors name line and column): [`parse_over`].
pub fn parse(text: &str) -> Result<RunParams, String> {
    parse_over(text, &RunParams::default())
}

/// Parses TOML text over `base`: each key the text sets replaces `base`'s, key by key
/// within a table, the rest stay (errors name line and column). Key by key, not by serde's
/// defaults: a table the text gives in part (`[effects.rolling_resistance] coefficient`)
/// keeps the base's other keys (`enabled`), where serde would take that table type's own
/// defaults.
pub fn parse_over(text: &str, base: &RunParams) -> Result<RunParams, String> {
    // Read alone first: unknown keys and bad values are reported against the text.
    parse_as::<RunParams>(text)?;
    over(parse_as(text)?, base)
}

/// A configuration given as JSON (the TOML file's sections as objects: Python's dicts) over
/// `base`, as [`parse_over`] reads TOML.
pub fn parse_json_over(json: &str, base: &RunParams) -> Result<RunParams, String> {
    serde_json::from_str::<RunParams>(json).map_err(|e| e.to_string())?;
    over(serde_json::from_str(json).map_err(|e| e.to_string())?, base)
}

/// The keys a configuration gives over `base`'s.
fn over(given: toml::Table, base: &RunParams) -> Result<RunParams, String> {
    let mut merged = toml::Table::try_from(base).map_err(|e| e.to_string())?;
    merge(&mut merged, given);
    merged
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())
}

/// `over`'s keys into `into`, tables key by key.
fn merge(into: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (into.get_mut(&key), value) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b)) => merge(a, b),
            (_, v) => {
                into.insert(key, v);
            }
        }
    }
}

/// Parses TOML text into any type (errors name line and column).
pub fn parse_as<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    toml::from_str::<T>(text).map_err(|e| {
        let mut msg = e.message().to_string();
        if let Some(span) = e.span() {
            let line = text[..span.start].matches('\n').count() + 1;
            let col = span.start - text[..span.start].rfind('\n').map_or(0, |i| i + 1) + 1;
            msg = format!("line {line}, column {col}: {msg}");
        }
        msg
    })
}

/// Switches on the named DEM micro-effects
/// ([`rockjoint_core::micro_effects::CATALOGUE`]).
pub fn apply_effects(p: &mut RunParams, names: &[String]) -> Result<(), InputError> {
    use rockjoint_core::micro_effects::{by_name, CATALOGUE};
    for name in names {
        let n = name.trim();
        let Some(effect) = by_name(n) else {
            // The ones a name switches on (not those always on, chosen in the config).
            let available: Vec<&str> = CATALOGUE
                .iter()
                .filter(|e| e.enable(&mut Default::default()).is_ok())
                .map(|e| e.name())
                .collect();
            return Err(InputError(format!(
                "unknown DEM effect `{n}` (available: {})",
                available.join(", ")
            )));
        };
        effect
            .enable(&mut p.effects)
            .map_err(|why| InputError(why.to_string()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_cyclic_model_is_the_sandstone_fatigue_at_the_series_velocity() {
        use rockjoint_core::params::{CycleJump, Reversal};
        let model = parse(include_str!("../../data/cyclic-model.toml")).unwrap();
        let sandstone = parse(include_str!("../../data/fatigue-sandstone.toml")).unwrap();
        assert_eq!(model.effects.bond_fatigue, sandstone.effects.bond_fatigue);
        assert_eq!(model.loading.reversal, Reversal::Instant);
        assert_eq!(model.loading.cycle_jump, CycleJump::Auto);
        assert_eq!(model.loading.shear_velocity_m_s, 0.1);
        // Nothing else differs from the defaults.
        let mut back = model;
        back.loading = sandstone.loading;
        assert_eq!(back, sandstone);
    }

    #[test]
    fn the_bundled_sandstone_fatigue_follows_its_s_n_line() {
        use rockjoint_core::contact::bond_fatigue::{BondFatigue, CycleCounter};
        use rockjoint_core::units::convert::fraction;
        let p = parse(include_str!("../../data/fatigue-sandstone.toml")).unwrap();
        let f = p.effects.bond_fatigue;
        assert!(f.enabled);
        let law = BondFatigue {
            threshold: fraction(f.threshold).unwrap(),
            rate: fraction(f.rate).unwrap(),
        };
        // Cycles to failure of a bond loaded to `rho` of its first strength, 0 to peak.
        let life = |rho: f64| -> u32 {
            let k0 = 1i64 << 40;
            let load = (rho * k0 as f64) as i64;
            let (mut caps, mut counter) = ([k0, k0], CycleCounter::default());
            for n in 1..=20_000 {
                caps = law.step(&mut counter, caps, [load, 0]);
                caps = law.step(&mut counter, caps, [0, 0]);
                if caps[0] <= load {
                    return n;
                }
            }
            u32::MAX
        };
        // The file's S-N line, S = 1 - 0.07 log10 N, within a factor of 2.1 over the
        // paper's range of cycles (and its tenfold), and no loss below the endurance
        // threshold. (Just above it, at 0.74, a cycle's loss is under the law's 2^-16
        // resolution: no loss either, where the line gives 5,200 cycles.)
        for rho in [0.88, 0.86, 0.84, 0.82, 0.80, 0.78, 0.76] {
            let basquin = 10f64.powf((1.0 - rho) / 0.07);
            let n = life(rho) as f64;
            assert!(
                n > basquin / 2.1 && n < basquin * 2.1,
                "rho {rho}: {n} cycles, S-N line {basquin:.0}"
            );
        }
        assert_eq!(life(0.73), u32::MAX);
    }

    #[test]
    fn unknown_keys_and_bad_types_are_located() {
        let err = parse("[specimen]\nangle_deg = 30.0\nangel = 2\n").unwrap_err();
        assert!(err.contains("line 3"), "{err}");
        let err = parse("[loading]\nnormal_stress_pa = \"two\"\n").unwrap_err();
        assert!(err.contains("line 2"), "{err}");
        let err = parse("[effects.bond_fatigue]\nenabled = true\nrat = 2.0\n").unwrap_err();
        assert!(err.contains("line 3"), "{err}");
        let p = parse("[effects.bond_fatigue]\nenabled = true\n").unwrap();
        assert!(p.effects.bond_fatigue.enabled);
        let p = parse("[loading]\nreversal = \"instant\"\n").unwrap();
        assert_eq!(
            p.loading.reversal,
            rockjoint_core::params::Reversal::Instant
        );
        let err = parse("[loading]\nramp_steps = 2000\nreversal = \"sudden\"\n").unwrap_err();
        assert!(err.contains("line 3") && err.contains("instant"), "{err}");
        assert_eq!(
            p.effects.bond_fatigue.threshold, 0.5,
            "its defaults fill the rest"
        );
        let p = parse("[effects.strength_scatter]\ndistribution = \"uniform\"\n").unwrap();
        assert_eq!(
            p.effects.strength_scatter.distribution,
            rockjoint_core::specimen::strength_scatter::Distribution::Uniform
        );
        let err = parse("[effects.strength_scatter]\ndistribution = \"triangular\"\n").unwrap_err();
        assert!(err.contains("line 2"), "{err}");
        let p = parse("[specimen]\nangle_deg = 30.0\n").unwrap();
        assert_eq!(p.specimen.angle_deg, 30.0);
        assert_eq!(
            p.material,
            RunParams::default().material,
            "defaults fill the rest"
        );
    }

    #[test]
    fn tells_a_key_set_in_the_file_from_a_default() {
        let dir = std::env::temp_dir().join(format!("rj-config-sets-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (with, without) = (dir.join("with.toml"), dir.join("without.toml"));
        std::fs::write(&with, "[specimen]\nradius_factor = 3.0\n").unwrap();
        std::fs::write(&without, "[material]\njoint_friction = 0.3\n").unwrap();
        assert!(sets(&with, "specimen", "radius_factor"));
        assert!(!sets(&without, "specimen", "radius_factor"));
        assert!(!sets(&with, "material", "radius_factor"));
        assert!(!sets(&dir.join("absent.toml"), "specimen", "radius_factor"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_bundled_paper_parameters_restore_tables_3_and_4() {
        let p = parse(include_str!("../../data/paper-parameters.toml")).unwrap();
        assert_eq!(p.material, rockjoint_core::params::MaterialParams::paper());
        assert_eq!(p.material.joint_friction, 0.3, "Table 4");
        assert_eq!(p.material.bond_tensile_strength_pa, 22.5e6, "Table 3");
        let d = RunParams::default();
        assert_eq!(
            (p.specimen, p.loading, p.effects),
            (d.specimen, d.loading, d.effects),
            "nothing but the material differs from the defaults"
        );
    }

    #[test]
    fn a_configuration_over_another_base_keeps_what_it_does_not_set() {
        let mut base = RunParams::default();
        base.material.joint_friction = 0.4;
        base.specimen.band_radius_factor = 1.5;
        base.effects.rolling_resistance.enabled = true;
        let text = "[material]\nbond_modulus_pa = 9.0e9\n[effects.rolling_resistance]\ncoefficient = 0.2\n";
        let p = parse_over(text, &base).unwrap();
        assert_eq!(p.material.bond_modulus_pa, 9.0e9, "the text's");
        assert_eq!(
            p.material.joint_friction, 0.4,
            "the base's, in a table the text sets"
        );
        assert_eq!(
            p.specimen.band_radius_factor, 1.5,
            "the base's, in a table it does not"
        );
        assert!(p.effects.rolling_resistance.enabled);
        assert_eq!(p.effects.rolling_resistance.coefficient, 0.2);
        // Nothing else moved: the text over the defaults differs from the base only where
        // the base differs from the defaults.
        let mut expected = parse(text).unwrap();
        expected.material.joint_friction = 0.4;
        expected.specimen.band_radius_factor = 1.5;
        expected.effects.rolling_resistance.enabled = true;
        assert_eq!(p, expected);
        // Errors are the text's, with its line.
        let e = parse_over("[material]\n\njoint_fricton = 0.3\n", &base).unwrap_err();
        assert!(e.contains("line 3") && e.contains("joint_fricton"), "{e}");
        // Over the defaults, where each table's own defaults are the defaults' tables, the
        // merge reads as serde alone does.
        assert_eq!(parse(text), parse_as::<RunParams>(text));
        // The same as JSON.
        let json = r#"{"material": {"bond_modulus_pa": 9.0e9},
                       "effects": {"rolling_resistance": {"coefficient": 0.2}}}"#;
        assert_eq!(parse_json_over(json, &base).unwrap(), expected);
        let e = parse_json_over(r#"{"material": {"joint_fricton": 0.3}}"#, &base).unwrap_err();
        assert!(e.contains("joint_fricton"), "{e}");
    }

    #[test]
    fn the_bundled_coarse_calibration_is_the_default_material() {
        // `rockjoint calibrate`'s own output: the coarse set must be the validated one.
        let p = parse(include_str!("../../data/calibrated-coarse.toml")).unwrap();
        assert_eq!(p, RunParams::calibrated_coarse());
        assert_eq!(
            p.material,
            rockjoint_core::params::MaterialParams::default()
        );
        assert_eq!(
            p.specimen.radius_factor,
            rockjoint_core::params::Resolution::Coarse.radius_factor()
        );
    }

    #[test]
    fn the_graded_resolution_is_where_its_calibration_starts() {
        // `calibrate --resolution coarse --config data/targets/graded-start.toml`.
        let p = parse_over(
            include_str!("../../data/targets/graded-start.toml"),
            &RunParams::calibrated_coarse(),
        )
        .unwrap();
        assert_eq!(p, RunParams::graded());
    }

    #[test]
    fn the_bundled_calibration_start_is_the_hand_calibrated_paper_set() {
        let p = parse(include_str!("../../data/targets/paper-start.toml")).unwrap();
        assert_eq!(p.material, rockjoint_core::reference::material());
        assert_eq!(p.material.joint_friction, 0.27);
        assert_eq!(p.material.joint_plane_window, 2.0);
        assert_eq!(
            (
                p.material.bond_modulus_pa,
                p.material.joint_normal_stiffness_pa_m
            ),
            (13.5e9, 100e9),
            "Tables 3 and 4"
        );
    }

    #[test]
    fn the_bundled_medium_quasistatic_set_scales_table_3_strengths() {
        let p = parse(include_str!("../../data/medium-quasistatic.toml")).unwrap();
        let d = RunParams::default();
        let table3 = rockjoint_core::params::MaterialParams::paper();
        let m = &p.material;
        assert_eq!(
            p.loading.shear_velocity_m_s,
            d.loading.shear_velocity_m_s / 4.0
        );
        for (ours, paper) in [
            (m.bond_tensile_strength_pa, table3.bond_tensile_strength_pa),
            (
                m.bond_tensile_strength_sd_pa,
                table3.bond_tensile_strength_sd_pa,
            ),
            (m.bond_shear_strength_pa, table3.bond_shear_strength_pa),
            (
                m.bond_shear_strength_sd_pa,
                table3.bond_shear_strength_sd_pa,
            ),
        ] {
            assert_eq!(ours, 0.625 * paper);
        }
        assert_eq!(m.joint_plane_window, 2.5);
        assert_eq!(m.joint_friction, 0.27);
        assert_eq!(m.bond_modulus_pa, table3.bond_modulus_pa);
        assert_eq!(m.particle_modulus_pa, table3.particle_modulus_pa);
    }

    #[test]
    fn effects_are_switched_on_by_name_and_unknown_names_list_the_known() {
        let mut p = RunParams::default();
        apply_effects(&mut p, &[" bond_fatigue".into(), "joint_dilation".into()]).unwrap();
        assert!(p.effects.bond_fatigue.enabled && p.effects.joint_dilation.enabled);
        let err = apply_effects(&mut p, &["moisture".into()]).unwrap_err().0;
        assert!(err.contains("`moisture`"), "{err}");
        assert!(err.contains("bond_fatigue, joint_dilation"), "{err}");
        // A catalogue entry chosen in the config, not switched on by name.
        let err = apply_effects(&mut p, &["strength_scatter".into()])
            .unwrap_err()
            .0;
        assert!(!err.contains("unknown"), "{err}");
    }
}
