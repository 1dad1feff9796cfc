//! A calibration's report and its files: `calibration.json` (everything), `targets.csv`
//! (each target against the calibrated mean, standard deviation and range, on the fitting
//! and on the validation packings), `trace.csv` (every evaluation of the search) and
//! `calibrated.toml` (the calibrated parameters, usable with `--config`).
//!
//! None of these holds a time or a path: the same targets give the same bytes, fresh or
//! resumed.

use super::objective::Stats;
use super::parameters::field_value;
use super::targets::Target;
use crate::error::RunError;
use rockjoint_core::params::RunParams;

/// One evaluation of the search.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TraceRow {
    /// 1, 2, ... over all stages.
    pub evaluation: usize,
    pub stage: String,
    /// Every free parameter's value at this point (the targets file's order).
    pub values: Vec<f64>,
    pub objective: f64,
    /// The stage's best objective up to this evaluation.
    pub best_objective: f64,
    pub simulations: usize,
    /// Each target's mean over the packings at this point, in the targets file's order
    /// (`None` where the stage does not simulate it or a packing failed): the trace is
    /// also the table of what each point gives, to read a trade-off from.
    pub means: Vec<Option<f64>>,
    /// Of them, read from the cache (shown while running; not part of the result, which
    /// is the same fresh or resumed).
    #[serde(skip)]
    pub cached: usize,
    pub note: String,
}

/// One stage of the search.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StageOut {
    pub name: String,
    pub parameters: Vec<String>,
    pub targets: Vec<String>,
    pub evaluations: usize,
    pub best_objective: f64,
    /// Why the search ended (argmin's termination reason).
    pub termination: String,
}

/// A free parameter, where it started and where it ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ParameterOut {
    pub name: String,
    pub min: f64,
    pub max: f64,
    pub start: f64,
    pub value: f64,
    pub stage: String,
}

/// A target against the calibrated set.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TargetOut {
    pub label: String,
    pub target: Target,
    /// On the fitting packings (runs cut past their peak where allowed).
    pub fit: Stats,
    /// On the validation packings (whole runs); none without validation packings.
    pub validation: Option<Stats>,
}

/// Everything a calibration found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Report {
    pub fit_seeds: Vec<u64>,
    pub validation_seeds: Vec<u64>,
    /// The objective `J` of all targets on the fitting packings (`objective` module).
    pub fit_objective: f64,
    pub validation_objective: Option<f64>,
    pub parameters: Vec<ParameterOut>,
    pub stages: Vec<StageOut>,
    pub targets: Vec<TargetOut>,
    /// The failure-mode thresholds the validation packings place (none without validation
    /// packings or a joint target naming a mode).
    pub mode_thresholds: Option<super::mode_thresholds::Check>,
    pub trace: Vec<TraceRow>,
    /// The calibrated parameter set (base plus the fitted values).
    pub calibrated: RunParams,
}

fn encode(e: impl std::fmt::Display) -> RunError {
    RunError::Encode(e.to_string())
}

/// `trace.csv`: evaluation, stage, each free parameter (`names`), objective, best,
/// simulations, note, then each target's mean (`targets`: their labels), empty where the
/// evaluation did not measure it.
pub fn trace_csv(
    names: &[String],
    targets: &[String],
    rows: &[TraceRow],
) -> Result<Vec<u8>, RunError> {
    let mut w = csv::Writer::from_writer(vec![]);
    let mut head = vec!["evaluation".to_string(), "stage".into()];
    head.extend(names.iter().cloned());
    head.extend(["objective", "best_objective", "simulations", "note"].map(String::from));
    head.extend(targets.iter().map(|l| format!("mean: {l}")));
    w.write_record(&head)?;
    for row in rows {
        let mut rec = vec![row.evaluation.to_string(), row.stage.clone()];
        rec.extend(row.values.iter().map(|v| format!("{v:e}")));
        rec.extend([
            format!("{:e}", row.objective),
            format!("{:e}", row.best_objective),
            row.simulations.to_string(),
            row.note.clone(),
        ]);
        rec.extend((0..targets.len()).map(|k| match row.means.get(k) {
            Some(Some(m)) => format!("{m:e}"),
            _ => String::new(),
        }));
        w.write_record(&rec)?;
    }
    w.into_inner().map_err(encode)
}

/// `targets.csv`: per target, the laboratory value and the statistics over the fitting
/// and the validation packings.
pub fn targets_csv(r: &Report) -> Result<Vec<u8>, RunError> {
    let mut w = csv::Writer::from_writer(vec![]);
    w.write_record([
        "target",
        "set",
        "value",
        "weight",
        "packings",
        "missing",
        "mean",
        "sd",
        "cov",
        "min",
        "max",
        "error_pct",
        "locking",
        "mode",
        "expected_mode",
    ])?;
    let f = |v: f64| format!("{v:.6}");
    for t in &r.targets {
        let sets = [("fit", Some(&t.fit)), ("validation", t.validation.as_ref())];
        for (name, s) in sets {
            let Some(s) = s else { continue };
            w.write_record([
                t.label.clone(),
                name.into(),
                f(t.target.value),
                f(t.target.weight),
                s.packings.to_string(),
                s.missing.to_string(),
                f(s.mean),
                f(s.sd),
                f(s.cov),
                f(s.min),
                f(s.max),
                format!("{:.2}", s.error_pct),
                s.locking.to_string(),
                s.mode.clone().unwrap_or_default(),
                t.target.mode.clone().unwrap_or_default(),
            ])?;
        }
    }
    w.into_inner().map_err(encode)
}

/// `calibrated.toml`: the base configuration's own text (`base_config`, when one was
/// given) with the free parameters and their `scale_with` fields set to the calibrated
/// values, and the resolution (`specimen.radius_factor`) they were calibrated at, as a
/// file `--config` reads.
pub fn calibrated_toml(
    base_config: Option<&str>,
    r: &Report,
    scaled: &[Vec<String>],
    header: &str,
) -> Result<String, RunError> {
    let mut table: toml::Table = match base_config {
        Some(text) => text.parse().map_err(encode)?,
        None => toml::Table::new(),
    };
    // The resolution the parameters were calibrated at: they hold at it, not at another.
    let mut names: Vec<&str> = vec!["specimen.radius_factor"];
    for (p, others) in r.parameters.iter().zip(scaled) {
        names.push(&p.name);
        names.extend(others.iter().map(String::as_str));
    }
    for name in names {
        let v = field_value(&r.calibrated, name).map_err(RunError::Encode)?;
        let parts: Vec<&str> = name.split('.').collect();
        let (leaf, path) = parts.split_last().ok_or_else(|| encode("empty name"))?;
        let mut node = &mut table;
        for part in path {
            node = node
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .ok_or_else(|| encode(format!("`{part}` is not a table in the base config")))?;
        }
        node.insert(leaf.to_string(), toml::Value::Float(v));
    }
    // And every other key where the calibrated set differs from the defaults (the set a
    // resolution starts from may not be the defaults): the file is the whole set.
    let calibrated = toml::Table::try_from(r.calibrated).map_err(encode)?;
    let defaults = toml::Table::try_from(RunParams::default()).map_err(encode)?;
    add_differences(&mut table, &calibrated, &defaults);
    let body = toml::to_string(&table).map_err(encode)?;
    // The file must give back exactly the calibrated set.
    let check = crate::config::parse(&body).map_err(RunError::Encode)?;
    if check != r.calibrated {
        return Err(encode(
            "the calibrated set does not read back from calibrated.toml",
        ));
    }
    for p in &r.parameters {
        let (a, b) = (
            field_value(&check, &p.name).map_err(RunError::Encode)?,
            field_value(&r.calibrated, &p.name).map_err(RunError::Encode)?,
        );
        if a.to_bits() != b.to_bits() {
            return Err(encode(format!(
                "{}: {a} in the file, {b} calibrated",
                p.name
            )));
        }
    }
    let comments: String = header.lines().map(|l| format!("# {l}\n")).collect();
    Ok(format!("{comments}{body}"))
}

/// Into `into`, each key of `set` whose value differs from `defaults`' (tables key by key;
/// keys `into` has already keep their value).
fn add_differences(into: &mut toml::Table, set: &toml::Table, defaults: &toml::Table) {
    for (key, value) in set {
        match (value, defaults.get(key)) {
            (toml::Value::Table(sub), Some(toml::Value::Table(sub_default))) => {
                let mut node = match into.remove(key) {
                    Some(toml::Value::Table(t)) => t,
                    _ => toml::Table::new(),
                };
                add_differences(&mut node, sub, sub_default);
                if !node.is_empty() {
                    into.insert(key.clone(), toml::Value::Table(node));
                }
            }
            (v, d) if d != Some(v) => {
                into.entry(key.clone()).or_insert_with(|| v.clone());
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibrated_toml_gives_back_the_whole_set_over_the_defaults() {
        // A set that differs from the defaults beyond its fitted parameter: a resolution's
        // own set (a band, an effect) under a base config.
        let mut calibrated = RunParams::default();
        calibrated.material.joint_friction = 0.3125;
        calibrated.specimen.band_radius_factor = 2.0;
        calibrated.effects.rolling_resistance.enabled = true;
        calibrated.loading.graded_density_scaling = true;
        let r = Report {
            fit_seeds: vec![1],
            validation_seeds: vec![],
            fit_objective: 0.0,
            validation_objective: None,
            parameters: vec![ParameterOut {
                name: "material.joint_friction".into(),
                min: 0.1,
                max: 0.5,
                start: 0.25,
                value: 0.3125,
                stage: "joint".into(),
            }],
            stages: vec![],
            targets: vec![],
            mode_thresholds: None,
            trace: vec![],
            calibrated,
        };
        let base = "[loading]\ngraded_density_scaling = true\n";
        let text = calibrated_toml(Some(base), &r, &[vec![]], "a header").unwrap();
        assert!(text.starts_with("# a header\n"), "{text}");
        assert_eq!(crate::config::parse(&text).unwrap(), calibrated, "{text}");
        assert!(text.contains("band_radius_factor = 2.0"), "{text}");
        // Keys at their defaults are not written.
        assert!(!text.contains("bond_modulus_pa"), "{text}");
    }
}
