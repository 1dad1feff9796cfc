//! `rockjoint calibrate`: micro-parameters fitted to laboratory targets over many packings
//! ([`rockjoint_run::calibration`]; docs/calibration.md).
//!
//! `--out` holds the calibration: its inputs (`inputs.json`: the targets text and the base
//! parameters), the cache of finished simulations (`simulations/`), the trace as it grows
//! (`trace.csv`) and, at the end, the report (`calibration.json`, `targets.csv`,
//! `calibrated.toml`, `targets.svg`, `trace.svg`). Started again on the same inputs it
//! resumes: the search replays from the cache to where it stopped and carries on. A
//! directory holding another calibration's inputs is refused (`--force` replaces its
//! report; the cached simulations stay, and are reused where they match).

use crate::args::resolution_base;
use crate::io::output::{write_atomic, OutputDir};
use crate::io::plot::{self, Panel, RatioSet, Series};
use crate::InputError;
use clap::Args;
use plotters::style::RGBColor;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_run::calibration::report::{
    calibrated_toml, targets_csv, trace_csv, Report, TraceRow,
};
use rockjoint_run::calibration::{self, targets, Progress, Setup};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// Targets file (TOML): laboratory values, free parameters and bounds, search settings.
    #[arg(long)]
    pub targets: PathBuf,
    /// Directory of the calibration (its cache, trace and report); resumed when it holds
    /// the same inputs.
    #[arg(long)]
    pub out: PathBuf,
    /// coarse (default), graded, medium, paper, or a radius factor.
    #[arg(long)]
    pub resolution: Option<String>,
    /// Packings whose mean is fitted (overrides the file's `search.packings`).
    #[arg(long)]
    pub packings: Option<u32>,
    /// Validation packings (overrides `search.validation_packings`).
    #[arg(long = "validation-packings")]
    pub validation_packings: Option<u32>,
    /// Base parameters (TOML, as --config of the other commands): what the free
    /// parameters start from and everything else is held at.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Simulations side by side (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub packing_cache: crate::args::PackingCacheArgs,
    /// Use an --out that holds another calibration (its report is replaced).
    #[arg(long)]
    pub force: bool,
}

/// What a calibration depends on: a resumed one must have the same.
#[derive(serde::Serialize, serde::Deserialize, PartialEq)]
struct Inputs {
    targets_toml: String,
    base: RunParams,
    packings: Option<u32>,
    validation_packings: Option<u32>,
}

const INPUTS_FILE: &str = "inputs.json";
const SIMULATIONS_DIR: &str = "simulations";

fn base_params(a: &CalibrateArgs) -> Result<(RunParams, String, Option<String>), InputError> {
    // The resolution's own set, the configuration over it, the resolution's discs over
    // both; without --resolution, coarse unless the configuration sizes the discs.
    let config_sizes = a
        .config
        .as_ref()
        .is_some_and(|c| rockjoint_run::config::sets(c, "specimen", "radius_factor"));
    let resolution = a
        .resolution
        .clone()
        .or_else(|| (!config_sizes).then(|| Resolution::Coarse.name().to_string()));
    let (base, name) = match &resolution {
        Some(r) => resolution_base(r)?,
        None => (RunParams::default(), String::new()),
    };
    let (mut p, config_text) = match &a.config {
        Some(path) => (
            rockjoint_run::config::load_over(path, &base)?,
            Some(
                std::fs::read_to_string(path)
                    .map_err(|e| InputError(format!("{}: cannot read: {e}", path.display())))?,
            ),
        ),
        None => (base, None),
    };
    let name = match resolution {
        Some(_) => {
            p.specimen.radius_factor = base.specimen.radius_factor;
            name
        }
        None => format!("factor {}", p.specimen.radius_factor),
    };
    Ok((p, name, config_text))
}

/// Checks `--out`: new, empty, the same calibration (resumed), or `--force`.
fn check_out(out: &Path, inputs: &Inputs, force: bool) -> Result<bool, InputError> {
    let path = out.join(INPUTS_FILE);
    if path.exists() {
        let same = std::fs::read(&path)
            .ok()
            .and_then(|b| serde_json::from_slice::<Inputs>(&b).ok())
            .is_some_and(|old| old == *inputs);
        if same {
            return Ok(true);
        }
        if !force {
            return Err(InputError(format!(
                "--out {}: holds a calibration of other targets or parameters (use a new \
                 directory, or --force to replace its report; its cached simulations are kept)",
                out.display()
            )));
        }
        return Ok(false);
    }
    OutputDir::check(out, force)?;
    Ok(false)
}

/// The bar and the growing trace.
struct Shown {
    bar: indicatif::ProgressBar,
    trace: Mutex<Vec<TraceRow>>,
    trace_path: PathBuf,
    names: Vec<String>,
    /// The targets' labels, the trace's last columns.
    target_labels: Vec<String>,
}

impl Progress for Shown {
    fn evaluation(&self, row: &TraceRow) {
        self.bar.set_message(format!(
            "eval {} ({}), best {:.3e}",
            row.evaluation, row.stage, row.best_objective
        ));
        let values: Vec<String> = self
            .names
            .iter()
            .zip(&row.values)
            .map(|(n, v)| format!("{}={v:.4e}", n.rsplit('.').next().unwrap_or(n)))
            .collect();
        crate::progress::line(
            &self.bar,
            &format!(
                "eval {:>3} [{}] {}  J = {:.4e} (best {:.4e}), {} simulations, {} cached{}",
                row.evaluation,
                row.stage,
                values.join(" "),
                row.objective,
                row.best_objective,
                row.simulations,
                row.cached,
                if row.note.is_empty() {
                    String::new()
                } else {
                    format!("  ({})", row.note)
                }
            ),
        );
        if let Ok(mut t) = self.trace.lock() {
            t.push(row.clone());
            // The trace as it grows, for a long calibration: same columns as at the end.
            if let Ok(bytes) = trace_csv(&self.names, &self.target_labels, &t) {
                let _ = write_atomic(&self.trace_path, &bytes);
            }
        }
    }
    fn planned(&self, n: u64) {
        self.bar.inc_length(n);
    }
    fn simulated(&self) {
        self.bar.inc(1);
    }
    fn validating(&self) {
        crate::progress::line(
            &self.bar,
            "validation on the other packings, joints sheared the whole way",
        );
        self.bar.set_message("validation");
    }
}

pub fn run(a: &CalibrateArgs) -> anyhow::Result<()> {
    let (base, resolution, config_text) = base_params(a)?;
    let targets_toml = std::fs::read_to_string(&a.targets)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", a.targets.display())))?;
    let mut t = targets::parse(&targets_toml, &base)
        .map_err(|e| InputError(format!("{}: {e}", a.targets.display())))?;
    if let Some(k) = a.packings {
        if k == 0 {
            return Err(InputError("--packings: must be at least 1".into()).into());
        }
        t.search.packings = k;
    }
    if let Some(v) = a.validation_packings {
        t.search.validation_packings = v;
    }
    if a.threads == Some(0) {
        return Err(InputError("--threads: must be at least 1".into()).into());
    }
    if t.search.packings < 3 {
        eprintln!(
            "warning: fitting the mean of {} packing(s): fewer than 3 fit one packing's quirks \
             more than the material (search.packings, --packings)",
            t.search.packings
        );
    }
    let inputs = Inputs {
        targets_toml,
        base,
        packings: a.packings,
        validation_packings: a.validation_packings,
    };
    let resumed = check_out(&a.out, &inputs, a.force)?;
    let out = OutputDir::check(&a.out, true)?;
    out.create()?;
    let inputs_json = serde_json::to_vec_pretty(&inputs)?;
    out.write(INPUTS_FILE, &inputs_json)?;
    let sims = a.out.join(SIMULATIONS_DIR);
    let cached = std::fs::read_dir(&sims).map(|d| d.count()).unwrap_or(0);
    let (fit, val) = calibration::seeds(&t);
    eprintln!(
        "calibrating {} parameters to {} targets at {resolution} resolution: mean of {} packings \
         (seeds {:?}), validated on {}{}",
        t.parameters.len(),
        t.targets.len(),
        fit.len(),
        fit,
        val.len(),
        if resumed {
            format!("; resuming ({cached} simulations cached)")
        } else {
            String::new()
        }
    );
    let packings = a.packing_cache.open();
    let shown = Shown {
        bar: crate::progress::progress_bar(0, "simulations"),
        trace: Mutex::new(Vec::new()),
        trace_path: a.out.join("trace.csv"),
        names: t.parameters.iter().map(|p| p.name.clone()).collect(),
        target_labels: t.targets.iter().map(|x| x.label()).collect(),
    };
    shown.bar.set_message("calibrating");
    let setup = Setup {
        targets: &t,
        base,
        cache_dir: sims,
        packings: packings.as_ref(),
        threads: a.threads.unwrap_or(0),
    };
    let report = calibration::calibrate(&setup, &shown)?;
    shown.bar.finish_and_clear();

    let scaled: Vec<Vec<String>> = t.parameters.iter().map(|p| p.scale_with.clone()).collect();
    let header = format!(
        "Calibrated by `rockjoint calibrate` at {resolution} resolution: mean of {} packings \
         (seeds {:?}), objective {:.4e} (RMS relative error {:.1} %){}.\nUse with --config.",
        report.fit_seeds.len(),
        report.fit_seeds,
        report.fit_objective,
        100.0 * report.fit_objective.sqrt(),
        match report.validation_objective {
            Some(v) => format!(
                "; on {} validation packings {:.4e} ({:.1} %)",
                report.validation_seeds.len(),
                v,
                100.0 * v.sqrt()
            ),
            None => String::new(),
        }
    );
    let toml_text = calibrated_toml(config_text.as_deref(), &report, &scaled, &header)?;
    out.write("calibrated.toml", toml_text.as_bytes())?;
    out.write("calibration.json", &serde_json::to_vec_pretty(&report)?)?;
    out.write("targets.csv", &targets_csv(&report)?)?;
    out.write(
        "trace.csv",
        &trace_csv(&shown.names, &shown.target_labels, &report.trace)?,
    )?;
    out.write("targets.svg", targets_svg(&report)?.as_bytes())?;
    out.write("trace.svg", trace_svg(&report)?.as_bytes())?;
    let direct = direct_svg(&report)?;
    if let Some(svg) = &direct {
        out.write("direct.svg", svg.as_bytes())?;
    }
    print_report(&report);
    println!(
        "wrote {}/calibrated.toml, calibration.json, targets.csv, trace.csv, targets.svg, trace.svg{}",
        a.out.display(),
        if direct.is_some() { ", direct.svg" } else { "" }
    );
    Ok(())
}

fn print_report(r: &Report) {
    println!("Parameters (start -> calibrated):");
    for p in &r.parameters {
        println!(
            "  {:<40} {:>12.5e} -> {:>12.5e}   [{:.4e}, {:.4e}] ({} stage)",
            p.name, p.start, p.value, p.min, p.max, p.stage
        );
    }
    for s in &r.stages {
        println!(
            "Stage {}: {} evaluations, best objective {:.4e} ({})",
            s.name, s.evaluations, s.best_objective, s.termination
        );
    }
    println!("Targets: laboratory value vs the mean over packings (sd, range, error):");
    for t in &r.targets {
        let line = |name: &str, s: &calibration::objective::Stats| {
            format!(
                "    {name:<10} {:>9.3} sd {:.3} [{:.3}, {:.3}] {:+6.1} %  CoV {:.1} %{}{}",
                s.mean,
                s.sd,
                s.min,
                s.max,
                s.error_pct,
                100.0 * s.cov,
                if s.locking > 0 {
                    format!("  {} locking", s.locking)
                } else {
                    String::new()
                },
                s.mode
                    .as_ref()
                    .map_or(String::new(), |m| format!("  mode {m}"))
            )
        };
        println!(
            "  {:<44} {:>9.3}{}",
            t.label,
            t.target.value,
            t.target
                .mode
                .as_ref()
                .map_or(String::new(), |m| format!("  (mode {m})"))
        );
        println!("{}", line("fit", &t.fit));
        if let Some(v) = &t.validation {
            println!("{}", line("validation", v));
        }
    }
    if let Some(m) = &r.mode_thresholds {
        print_mode_thresholds(m);
    }
}

/// The failure-mode thresholds the validation packings place, and how they hold on the
/// packings they were not placed on.
fn print_mode_thresholds(m: &calibration::mode_thresholds::Check) {
    println!(
        "Failure-mode thresholds of the climbing index (max dilation / h_p), placed on \
         validation seeds {:?}, checked on {:?}:",
        m.derived_on_seeds, m.checked_on_seeds
    );
    let Some(d) = &m.derived else {
        println!(
            "  none: {}",
            m.error.as_deref().unwrap_or("no run with a climbing index")
        );
        return;
    };
    for (name, value, b) in [
        ("gnawing below", d.thresholds.gnawing_max_index, &d.gnawing),
        (
            "climbing from",
            d.thresholds.climbing_min_index,
            &d.climbing,
        ),
    ] {
        match b {
            Some(b) => println!(
                "  {name} {value:.3}: between {} {:.3} (sd {:.3}, {} runs) and {} {:.3} \
                 (sd {:.3}, {} runs), {:.1} sd from each",
                b.lower_mode,
                b.lower_mean,
                b.lower_sd,
                b.lower_runs,
                b.upper_mode,
                b.upper_mean,
                b.upper_sd,
                b.upper_runs,
                b.separation
            ),
            None => println!("  {name} {value:.3}: kept (no runs on both sides)"),
        }
    }
    println!(
        "  on the {} runs of the checking seeds: {} misclassified (the thresholds in use: {})",
        m.checked_runs,
        m.misclassified.unwrap_or(0),
        m.misclassified_by_current
    );
}

/// Each target's calibrated mean over its laboratory value, with the packings' standard
/// deviation as error bars, on the fitting and on the validation packings.
fn targets_svg(r: &Report) -> anyhow::Result<String> {
    let labels: Vec<String> = r.targets.iter().map(|t| t.label.clone()).collect();
    let bars = |f: &dyn Fn(
        &rockjoint_run::calibration::report::TargetOut,
    ) -> Option<(f64, f64)>|
     -> Vec<Option<(f64, f64)>> { r.targets.iter().map(f).collect() };
    let fit = bars(&|t| Some((t.fit.mean / t.target.value, t.fit.sd / t.target.value)));
    let val = bars(&|t| {
        t.validation
            .as_ref()
            .map(|s| (s.mean / t.target.value, s.sd / t.target.value))
    });
    plot::ratio_bars(
        "calibrated mean / laboratory value (bars: sd over packings)",
        &labels,
        &[
            RatioSet {
                label: "fitting packings",
                values: &fit,
                color: RGBColor(31, 119, 180),
            },
            RatioSet {
                label: "validation packings",
                values: &val,
                color: RGBColor(214, 39, 40),
            },
        ],
    )
}

/// Each joint-shear peak target in its own panel: the laboratory's specimens (Table 2's
/// where the case is one of the bundled table's, else the target's value alone) with the
/// expected mode, then the fitting and the validation packings, each with its mean, spread
/// and the mode of the mean dilation. None without such a target.
fn direct_svg(r: &Report) -> anyhow::Result<Option<String>> {
    use calibration::targets::{Quantity, TestKind};
    let table2 = crate::table2::table2_cases();
    let peaks: Vec<_> = r
        .targets
        .iter()
        .filter(|t| t.target.test == TestKind::JointShear && t.target.quantity == Quantity::PeakMpa)
        .collect();
    if peaks.is_empty() {
        return Ok(None);
    }
    let lab: Vec<Vec<f64>> = peaks
        .iter()
        .map(|t| {
            table2
                .iter()
                .find(|c| {
                    c.angle_deg == t.target.angle_deg
                        && c.normal_stress_mpa == t.target.normal_stress_mpa
                        && (c.measured_mpa - t.target.value).abs() <= 0.005 * t.target.value
                })
                .map(|c| c.specimen_peaks_mpa.clone())
                .unwrap_or_default()
        })
        .collect();
    let packings = |s: &calibration::objective::Stats| {
        vec![
            format!("mean {:.2} ({:+.0} %)", s.mean, s.error_pct),
            match s.values.len() {
                1 => "1 packing".to_string(),
                n => format!("{n} packings, sd {:.2}", s.sd),
            },
            s.mode.clone().unwrap_or_default(),
        ]
    };
    let panels: Vec<plot::CasePanel> = peaks
        .iter()
        .zip(&lab)
        .map(|(t, lab)| {
            let mut columns = vec![
                plot::CaseColumn {
                    label: "lab",
                    values: lab,
                    mean: Some(t.target.value),
                    notes: vec![
                        format!("mean {:.2} MPa", t.target.value),
                        match lab.len() {
                            0 => "target value".to_string(),
                            n => format!("{n} specimens"),
                        },
                        t.target.mode.clone().unwrap_or_default(),
                    ],
                    color: RGBColor(30, 90, 200),
                },
                plot::CaseColumn {
                    label: "fitting",
                    values: &t.fit.values,
                    mean: None,
                    notes: packings(&t.fit),
                    color: RGBColor(230, 140, 20),
                },
            ];
            if let Some(v) = &t.validation {
                columns.push(plot::CaseColumn {
                    label: "validation",
                    values: &v.values,
                    mean: None,
                    notes: packings(v),
                    color: RGBColor(214, 39, 40),
                });
            }
            plot::CasePanel {
                title: format!(
                    "{} deg / {} MPa",
                    t.target.angle_deg, t.target.normal_stress_mpa
                ),
                columns,
                band: None,
            }
        })
        .collect();
    plot::cases(
        "Joint peak shear strength: calibrated packings against the laboratory",
        "peak shear strength (MPa)",
        &panels,
    )
    .map(Some)
}

/// The objective at each evaluation and each stage's best so far (log10).
fn trace_svg(r: &Report) -> anyhow::Result<String> {
    let log = |v: f64| v.max(1e-12).log10();
    let each: Vec<(f64, f64)> = r
        .trace
        .iter()
        .map(|t| (t.evaluation as f64, log(t.objective)))
        .collect();
    let labels: Vec<String> = r
        .stages
        .iter()
        .map(|s| format!("best, {} stage", s.name))
        .collect();
    let bests: Vec<Vec<(f64, f64)>> = r
        .stages
        .iter()
        .map(|s| {
            r.trace
                .iter()
                .filter(|t| t.stage == s.name)
                .map(|t| (t.evaluation as f64, log(t.best_objective)))
                .collect()
        })
        .collect();
    const COLORS: [RGBColor; 3] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
    ];
    let mut series = vec![Series {
        label: "evaluation",
        points: &each,
        color: RGBColor(150, 150, 150),
    }];
    for (i, (label, points)) in labels.iter().zip(&bests).enumerate() {
        series.push(Series {
            label,
            points,
            color: COLORS[i % COLORS.len()],
        });
    }
    plot::stacked_over_counts(
        "calibration trace",
        "evaluation",
        &[Panel {
            y_label: "log10 objective",
            series,
        }],
    )
}
