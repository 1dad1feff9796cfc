//! `rockjoint shear`: a CNL direct shear test of a two-order asperity joint (paper 4.3).
//!
//! Writes into `--out DIR`: `curve.csv` (a row every `record_interval` of shear
//! displacement), `cracks.csv` (one row per broken bond), `summary.json`, `curve.svg`
//! (shear stress and dilation against shear displacement) and `cracks.svg` (where the bonds
//! broke, by kind).

use crate::exec::Rayon;
use crate::io::checkpoint::{Checkpoint, SavedTest};
use crate::io::output::OutputDir;
use crate::io::packing_cache::PackingCache;
use crate::io::plot::{self, Panel, Series};
use crate::sim::{build_specimen, next_pause, Specimen, Stop};
use crate::store::VecStore;
use crate::UsageError;
use clap::Args;
use plotters::style::RGBColor;
use rockjoint_core::contact::BreakKind;
use rockjoint_core::exec::Executor;
use rockjoint_core::geometry::JointProfile;
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::cracks::{BreakLoads, CrackEvent};
use rockjoint_core::protocol::direct::{CurvePoint, DirectShear, Event};
use rockjoint_core::protocol::observe::{mm, peak_and_residual, stress_pa};
use rockjoint_core::world::World;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options shared by the commands that build a specimen.
#[derive(Args, Debug, Clone)]
pub struct SpecimenArgs {
    /// Primary asperity angle i_w in degrees, 0 <= a < 75 (0 = planar joint).
    #[arg(long, allow_negative_numbers = true)]
    pub angle: Option<f64>,
    /// Constant normal stress in MPa (> 0).
    #[arg(long = "normal-stress", allow_negative_numbers = true)]
    pub normal_stress: Option<f64>,
    /// coarse (~1/16 of the paper's 20,316 particles), medium (~1/4), paper, or a radius factor.
    #[arg(long)]
    pub resolution: Option<String>,
    /// Seed of the packing and of the bond-strength scatter.
    #[arg(long)]
    pub seed: Option<u64>,
    /// TOML file with any parameter of DESIGN.md section 3 (defaults: paper Tables 3-4).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Where generated packings are cached (default: ~/.cache/rockjoint).
    #[arg(long = "cache-dir")]
    pub cache_dir: Option<PathBuf>,
    /// Do not read or write the packing cache.
    #[arg(long = "no-cache")]
    pub no_cache: bool,
    /// DEM micro-effects to switch on, comma separated: bond_fatigue, joint_dilation
    /// (parameters in the config's [effects.NAME]).
    #[arg(long, value_delimiter = ',')]
    pub effects: Option<Vec<String>>,
}

/// The DEM micro-effects `--effects` can switch on.
pub const DEM_EFFECTS: [&str; 2] = ["bond_fatigue", "joint_dilation"];

/// Switches on the named DEM micro-effects.
pub fn apply_effects(p: &mut RunParams, names: &[String]) -> Result<(), UsageError> {
    for name in names {
        match name.trim() {
            "bond_fatigue" => p.effects.bond_fatigue.enabled = true,
            "joint_dilation" => p.effects.joint_dilation.enabled = true,
            "strength_scatter" => {
                return Err(UsageError(
                    "--effects: strength_scatter is on by default (normal, Table 3); choose \
                     its distribution in the config: [effects.strength_scatter] \
                     distribution = \"normal\" | \"uniform\" | \"none\""
                        .into(),
                ))
            }
            n => {
                return Err(UsageError(format!(
                    "--effects: unknown DEM effect `{n}` (available: {})",
                    DEM_EFFECTS.join(", ")
                )))
            }
        }
    }
    Ok(())
}

#[derive(Args, Debug)]
pub struct ShearArgs {
    #[command(flatten)]
    pub specimen: SpecimenArgs,
    /// Continue the test saved in this checkpoint (a run's `checkpoint-latest.rjck`, see
    /// --checkpoint-every); the results are those of the uninterrupted run.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Options shared by the commands that run one test into a directory.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Shear displacement at which the test stops, in mm (default 10).
    #[arg(long = "max-disp-mm", allow_negative_numbers = true)]
    pub max_disp_mm: Option<f64>,
    /// Output directory (must be new or empty unless --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace the results in an existing non-empty --out directory.
    #[arg(long)]
    pub force: bool,
    /// Save the whole state to `checkpoint-latest.rjck` in --out every this many steps
    /// (at the first curve row past each multiple), to resume an interrupted run with
    /// --resume.
    #[arg(long = "checkpoint-every")]
    pub checkpoint_every: Option<u64>,
}

/// Name of the periodic checkpoint (`--checkpoint-every`), replaced at each save.
pub const LATEST_CHECKPOINT_FILE: &str = "checkpoint-latest.rjck";

impl RunArgs {
    /// `--checkpoint-every`, checked.
    pub fn checkpoint_every(&self) -> Result<Option<u64>, UsageError> {
        match self.checkpoint_every {
            Some(0) => Err(UsageError(
                "--checkpoint-every: must be at least 1 step".into(),
            )),
            n => Ok(n),
        }
    }
}

/// Refuses, with `--resume`, the options whose values come from the checkpoint.
pub fn refuse_with_resume(given: &[(bool, &str)], allowed: &str) -> Result<(), UsageError> {
    match given.iter().find(|(g, _)| *g) {
        Some((_, flag)) => Err(UsageError(format!(
            "{flag}: not allowed with --resume (the test's parameters come from the \
             checkpoint; only {allowed} apply)"
        ))),
        None => Ok(()),
    }
}

impl SpecimenArgs {
    /// The specimen options given (for [`refuse_with_resume`]; not --threads).
    pub fn given(&self) -> Vec<(bool, &'static str)> {
        vec![
            (self.angle.is_some(), "--angle"),
            (self.normal_stress.is_some(), "--normal-stress"),
            (self.resolution.is_some(), "--resolution"),
            (self.seed.is_some(), "--seed"),
            (self.config.is_some(), "--config"),
            (self.effects.is_some(), "--effects"),
        ]
    }
}

/// Parses `--resolution`.
pub fn parse_resolution(s: &str) -> Result<(f64, String), UsageError> {
    let named = match s {
        "coarse" => Some(Resolution::Coarse),
        "medium" => Some(Resolution::Medium),
        "paper" => Some(Resolution::Paper),
        _ => None,
    };
    if let Some(r) = named {
        return Ok((r.radius_factor(), r.name().to_string()));
    }
    match s.parse::<f64>() {
        Ok(f) if f.is_finite() && (0.5..=20.0).contains(&f) => Ok((f, format!("factor {f}"))),
        _ => Err(UsageError(format!(
            "--resolution: expected coarse, medium, paper or a radius factor in [0.5, 20], got `{s}`"
        ))),
    }
}

impl SpecimenArgs {
    /// The run parameters: defaults, then `--config`, then the flags.
    pub fn params(&self) -> Result<(RunParams, String), UsageError> {
        let mut p = match &self.config {
            Some(path) => crate::io::config::load(path)?,
            None => RunParams::default(),
        };
        let mut resolution = "medium".to_string();
        if let Some(a) = self.angle {
            if !(a.is_finite() && (0.0..75.0).contains(&a)) {
                return Err(UsageError(format!(
                    "--angle: must be in [0, 75) degrees, got {a}"
                )));
            }
            p.specimen.angle_deg = a;
        }
        if let Some(s) = self.normal_stress {
            if !(s.is_finite() && s > 0.0 && s <= 100.0) {
                return Err(UsageError(format!(
                    "--normal-stress: must be in (0, 100] MPa, got {s}"
                )));
            }
            p.loading.normal_stress_pa = s * 1e6;
        }
        if let Some(r) = &self.resolution {
            let (f, name) = parse_resolution(r)?;
            p.specimen.radius_factor = f;
            resolution = name;
        } else if self.config.is_some() {
            resolution = format!("factor {}", p.specimen.radius_factor);
        }
        if let Some(seed) = self.seed {
            p.specimen.seed = seed;
        }
        if self.threads == Some(0) {
            return Err(UsageError("--threads: must be at least 1".into()));
        }
        if let Some(names) = &self.effects {
            apply_effects(&mut p, names)?;
        }
        Ok((p, resolution))
    }

    pub fn cache(&self) -> Option<PackingCache> {
        if self.no_cache {
            None
        } else {
            Some(PackingCache::new(
                self.cache_dir
                    .clone()
                    .unwrap_or_else(PackingCache::default_dir),
            ))
        }
    }
}

/// Everything a direct shear run produced.
pub struct ShearResult {
    pub curve: Vec<CurvePoint>,
    pub cracks: Vec<CrackEvent>,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
    pub state_hash: u64,
    pub steps: u64,
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    /// Why the run stopped early (the curve and cracks up to then are kept).
    pub error: Option<String>,
}

/// Runs the direct shear protocol on a specimen, reporting progress in mm.
pub fn run_direct<E: Executor>(
    spec: &mut Specimen,
    p: &RunParams,
    exec: &E,
    progress: impl FnMut(f64),
) -> anyhow::Result<ShearResult> {
    let mut run = DirectRun::new(p, spec.assembly.timestep_s)?;
    let stop = run.drive(&mut spec.world, exec, u64::MAX, progress);
    Ok(run.finish(&mut spec.world, p, stop))
}

/// A protocol's step result, its error said with the step it happened at.
pub fn protocol_event<T, S: rockjoint_core::world::Store>(
    event: Result<T, rockjoint_core::error::Error>,
    world: &World<S>,
) -> Result<T, String> {
    event.map_err(|e| format!("stopped at step {}: {e}", world.state.step))
}

/// A direct shear run in progress: the protocol and what it has produced so far. Saved
/// whole in a checkpoint ([`crate::io::checkpoint`]).
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug)]
pub struct DirectRun {
    pub protocol: DirectShear,
    pub curve: Vec<CurvePoint>,
    pub cracks: Vec<CrackEvent>,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
}

impl DirectRun {
    /// A fresh run on a specimen whose timestep is `dt_s`.
    pub fn new(p: &RunParams, dt_s: f64) -> anyhow::Result<Self> {
        Ok(DirectRun {
            protocol: DirectShear::new(p, dt_s)?,
            curve: vec![],
            cracks: vec![],
            consolidation_steps: 0,
            consolidation_converged: false,
        })
    }

    /// Runs the protocol to its next event and records it (curve row, cracks). A failure
    /// says at which step; what was computed up to it is kept.
    pub fn next_event<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
    ) -> Result<Event, String> {
        let event = protocol_event(self.protocol.advance(world, exec), world);
        world.drain_cracks(|e| self.cracks.push(*e));
        let event = event?;
        match event {
            Event::Consolidated { steps, converged } => {
                self.consolidation_steps = steps;
                self.consolidation_converged = converged;
            }
            Event::Point(pt) => self.curve.push(pt),
            Event::Finished => {}
        }
        Ok(event)
    }

    /// Steps the protocol until the test finishes, the simulation fails, or (then
    /// [`Stop::Paused`]) the first event at or after step `pause_step`. `progress` gets the
    /// shear displacement in mm.
    pub fn drive<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
        pause_step: u64,
        mut progress: impl FnMut(f64),
    ) -> Stop {
        loop {
            match self.next_event(world, exec) {
                Err(e) => return Stop::Failed(e),
                Ok(Event::Finished) => return Stop::Finished,
                Ok(Event::Point(pt)) => progress(mm(pt.shear_disp)),
                Ok(Event::Consolidated { .. }) => {}
            }
            if world.state.step >= pause_step {
                return Stop::Paused;
            }
        }
    }

    /// The result once driven to the end (or failure).
    pub fn finish(self, world: &mut World<VecStore>, p: &RunParams, stop: Stop) -> ShearResult {
        let tau = stress_curve(self.curve.iter(), p);
        let consolidation = (self.consolidation_steps, self.consolidation_converged);
        ShearResult::new(self.curve, self.cracks, consolidation, &tau, world, stop)
    }
}

/// (shear displacement in mm, shear stress in MPa) of curve rows.
pub fn stress_curve<'a>(
    rows: impl Iterator<Item = &'a CurvePoint>,
    p: &RunParams,
) -> Vec<(f64, f64)> {
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    rows.map(|c| (mm(c.shear_disp), stress_pa(c.shear_force, w, t) * 1e-6))
        .collect()
}

impl ShearResult {
    /// A run's result: its records, the peak and residual strength of `tau` (the stress
    /// curve of the stage that counts), the final state, and why it stopped.
    pub fn new(
        curve: Vec<CurvePoint>,
        cracks: Vec<CrackEvent>,
        (consolidation_steps, consolidation_converged): (u64, bool),
        tau: &[(f64, f64)],
        world: &mut World<VecStore>,
        stop: Stop,
    ) -> ShearResult {
        let (peak_mpa, residual_mpa) = peak_and_residual(tau).unwrap_or((f64::NAN, f64::NAN));
        ShearResult {
            curve,
            cracks,
            consolidation_steps,
            consolidation_converged,
            state_hash: world.state_hash(),
            steps: world.state.step,
            peak_mpa,
            residual_mpa,
            error: match stop {
                Stop::Failed(e) => Some(e),
                _ => None,
            },
        }
    }
}

/// The summary written to `summary.json`.
#[derive(serde::Serialize, serde::Deserialize, Debug)]
pub struct Summary {
    /// `complete`, or `failed: <why>` when the run stopped early (results up to then).
    pub status: String,
    pub angle_deg: f64,
    pub normal_stress_mpa: f64,
    pub peak_mpa: f64,
    pub residual_mpa: f64,
    pub residual_rule: String,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    pub cracks_subordinate: u64,
    pub cracks_primary: u64,
    pub cracks_bulk: u64,
    /// What the bonds broke under (per crack in `cracks.csv`).
    #[serde(default)]
    pub break_loads: BreakLoadSummary,
    pub particles: u32,
    pub bonds: u32,
    pub joint_contacts: u32,
    pub steps: u64,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
    /// Neighbour searches (contact-list rebuilds) during the test.
    pub neighbour_searches: u64,
    /// Particles thrown out of the box during the test (they leave it; see
    /// `rockjoint_core::boundary::containment`).
    pub escaped_particles: u32,
    pub timestep_s: f64,
    pub density_scale: f64,
    pub shear_velocity_m_s: f64,
    pub resolution: String,
    pub radius_factor: f64,
    pub porosity: f64,
    pub packing_cached: bool,
    pub seed: u64,
    pub threads: usize,
    pub memory_bytes: usize,
    pub state_hash: String,
    pub elapsed_s: f64,
    pub params: RunParams,
    /// The cyclic stage, for `rockjoint cyclic` (then `peak_mpa` and `residual_mpa` are
    /// those of the monotonic shear after cycling).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cyclic: Option<crate::cyclic::CyclicSummary>,
}

/// Why the bonds broke, from the loads of each crack ([`BreakLoads`]): whether the tensile
/// breaks were pulled apart or bent, and how near they came to the shear criterion.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone, PartialEq)]
pub struct BreakLoadSummary {
    /// Tensile breaks whose bending term `beta |M| R / I` exceeded the pull `-F_n / A`.
    pub tensile_by_bending: u64,
    /// Tensile breaks of a compressed bond (`F_n > 0`): the bending alone broke it.
    pub tensile_under_compression: u64,
    /// Median `tau / tau_c` at the tensile breaks (none without tensile breaks).
    pub tensile_median_shear_ratio: Option<f64>,
    /// Median `sigma_max / sigma_c` at the shear breaks (none without shear breaks).
    pub shear_median_tensile_ratio: Option<f64>,
}

impl BreakLoadSummary {
    pub fn of(cracks: &[CrackEvent]) -> Self {
        let median = |mut v: Vec<f64>| -> Option<f64> {
            v.sort_by(f64::total_cmp);
            let n = v.len();
            (n > 0).then(|| (v[(n - 1) / 2] + v[n / 2]) / 2.0)
        };
        let tensile = || cracks.iter().filter(|e| e.kind == BreakKind::Tensile);
        let shear = cracks.iter().filter(|e| e.kind == BreakKind::Shear);
        BreakLoadSummary {
            tensile_by_bending: tensile().filter(|e| e.loads.bending > e.loads.pull).count() as u64,
            tensile_under_compression: tensile().filter(|e| e.loads.pull < 0).count() as u64,
            tensile_median_shear_ratio: median(
                tensile().map(|e| load_ratios(&e.loads)[2]).collect(),
            ),
            shear_median_tensile_ratio: median(
                shear
                    .map(|e| {
                        let [pull, bending, _] = load_ratios(&e.loads);
                        pull + bending
                    })
                    .collect(),
            ),
        }
    }
}

/// The summary of a run on `spec` (cyclic part left empty).
pub fn summary(
    spec: &Specimen,
    p: &RunParams,
    resolution: String,
    threads: usize,
    result: &ShearResult,
    elapsed_s: f64,
) -> Summary {
    let tally = spec.world.state.cracks;
    Summary {
        status: match &result.error {
            None => "complete".into(),
            Some(e) => format!("failed: {e}"),
        },
        angle_deg: p.specimen.angle_deg,
        normal_stress_mpa: p.loading.normal_stress_pa * 1e-6,
        peak_mpa: result.peak_mpa,
        residual_mpa: result.residual_mpa,
        residual_rule: "mean shear stress over the last 20% of the shear displacement".into(),
        cracks_tensile: tally.tensile,
        cracks_shear: tally.shear,
        cracks_subordinate: tally.by_region[0],
        cracks_primary: tally.by_region[1],
        cracks_bulk: tally.by_region[2],
        break_loads: BreakLoadSummary::of(&result.cracks),
        particles: spec.assembly.particles,
        bonds: spec.assembly.bonds,
        joint_contacts: spec.assembly.joint_contacts,
        steps: result.steps,
        consolidation_steps: result.consolidation_steps,
        consolidation_converged: result.consolidation_converged,
        neighbour_searches: spec.world.state.rebuilds,
        escaped_particles: spec.world.state.escaped,
        timestep_s: spec.assembly.timestep_s,
        density_scale: spec.assembly.density_scale,
        shear_velocity_m_s: p.loading.shear_velocity_m_s,
        resolution,
        radius_factor: p.specimen.radius_factor,
        porosity: spec.packing.porosity,
        packing_cached: spec.cached,
        seed: p.specimen.seed,
        threads,
        memory_bytes: spec.store_bytes,
        state_hash: format!("{:016x}", result.state_hash),
        elapsed_s,
        params: *p,
        cyclic: None,
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(len: u64, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg:>12}} [{{bar:40}}] {{pos}}/{{len}} {unit}  {{elapsed_precise}} eta {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

fn kind_name(k: BreakKind) -> &'static str {
    match k {
        BreakKind::Tensile => "tensile",
        BreakKind::Shear => "shear",
    }
}

/// CSV of the curve.
pub fn curve_csv(curve: &[CurvePoint], p: &RunParams) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "shear_disp_mm",
        "shear_stress_mpa",
        "normal_disp_mm",
        "cracks_tensile",
        "cracks_shear",
        "normal_stress_mpa",
    ])?;
    let (wd, t) = (p.specimen.width_m, p.specimen.thickness_m);
    for c in curve {
        w.write_record([
            format!("{:.6}", mm(c.shear_disp)),
            format!("{:.6}", stress_pa(c.shear_force, wd, t) * 1e-6),
            format!("{:.6}", mm(c.normal_disp)),
            c.cracks_tensile.to_string(),
            c.cracks_shear.to_string(),
            format!("{:.6}", stress_pa(c.normal_force, wd, t) * 1e-6),
        ])?;
    }
    Ok(w.into_inner()?)
}

/// CSV of the cracks.
pub fn cracks_csv(cracks: &[CrackEvent]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "step",
        "x_mm",
        "y_mm",
        "angle_deg",
        "kind",
        "region",
        "pull_over_sigma_c",
        "bending_over_sigma_c",
        "shear_over_tau_c",
    ])?;
    for e in cracks {
        let angle = crack_angle_deg(e);
        let [pull, bending, shear] = load_ratios(&e.loads);
        w.write_record([
            e.step.to_string(),
            format!("{:.4}", mm(e.pos[0])),
            format!("{:.4}", mm(e.pos[1])),
            format!("{angle:.2}"),
            kind_name(e.kind).to_string(),
            e.region.name().to_string(),
            format!("{pull:.4}"),
            format!("{bending:.4}"),
            format!("{shear:.4}"),
        ])?;
    }
    Ok(w.into_inner()?)
}

/// A crack's loads as fractions of its bond's strengths: `[-F_n, beta |M| 3/R] / (sigma_c A)`
/// and `|F_s| / (tau_c A)` (infinite for a zero capacity).
pub fn load_ratios(l: &BreakLoads) -> [f64; 3] {
    let ratio = |load: i64, capacity: i64| {
        if capacity > 0 {
            load as f64 / capacity as f64
        } else {
            f64::INFINITY
        }
    };
    [
        ratio(l.pull, l.tensile_capacity),
        ratio(l.bending, l.tensile_capacity),
        ratio(l.shear, l.shear_capacity),
    ]
}

/// Angle of a crack's plane from the horizontal (the shear direction), counter-clockwise,
/// in `[0, 180)` degrees. The plane is perpendicular to the bond axis.
pub fn crack_angle_deg(e: &CrackEvent) -> f64 {
    let a = (f64::atan2(e.normal[0] as f64, -(e.normal[1] as f64)).to_degrees() + 360.0) % 180.0;
    // `% 180` of a value just below 360 can round to 180 itself.
    if a >= 180.0 {
        0.0
    } else {
        a
    }
}

/// Crack counts `[tensile, shear]` by plane angle ([`crack_angle_deg`]) in bins of
/// `180 / bins` degrees, the data of a rose diagram (the paper's Fig. 17).
pub fn rose_bins(cracks: &[CrackEvent], bins: usize) -> Vec<[u64; 2]> {
    let mut counts = vec![[0u64; 2]; bins.max(1)];
    let width = 180.0 / counts.len() as f64;
    for e in cracks {
        let bin = ((crack_angle_deg(e) / width) as usize).min(counts.len() - 1);
        counts[bin][usize::from(e.kind == BreakKind::Shear)] += 1;
    }
    counts
}

/// SVG map of `cracks` over the specimen and its joint profile (positions where each
/// bond broke, so cracks of the upper block sit where it had been shifted to).
pub fn cracks_svg(cracks: &[CrackEvent], p: &RunParams, title: &str) -> anyhow::Result<String> {
    let s = &p.specimen;
    let marks: Vec<plot::CrackMark> = cracks
        .iter()
        .map(|e| {
            let unit = rockjoint_core::units::UNIT_ONE as f64;
            let n = (e.normal[0] as f64 / unit, e.normal[1] as f64 / unit);
            plot::CrackMark {
                at_mm: (mm(e.pos[0]), mm(e.pos[1])),
                // The crack plane is perpendicular to the bond axis.
                along: (-n.1, n.0),
                shear: e.kind == BreakKind::Shear,
            }
        })
        .collect();
    let line = profile_polyline_mm(s)?;
    plot::crack_map(title, (s.width_m * 1e3, s.height_m * 1e3), &line, &marks)
}

/// Writes `<name>.svg` (the crack map) and `<name>-rose.svg` (their plane angles in 10 deg
/// bins, the paper's Fig. 17) of `cracks`.
pub fn write_crack_plots(
    out: &OutputDir,
    name: &str,
    cracks: &[CrackEvent],
    p: &RunParams,
    title: &str,
) -> anyhow::Result<()> {
    out.write(
        &format!("{name}.svg"),
        cracks_svg(cracks, p, title)?.as_bytes(),
    )?;
    let rose = plot::rose(&format!("{title}: plane angles"), &rose_bins(cracks, 18))?;
    out.write(&format!("{name}-rose.svg"), rose.as_bytes())?;
    Ok(())
}

/// The joint profile across the specimen's width, as `(x, y)` in mm.
fn profile_polyline_mm(
    s: &rockjoint_core::params::SpecimenParams,
) -> anyhow::Result<Vec<(f64, f64)>> {
    let profile = JointProfile::new(s).map_err(|e| anyhow::anyhow!("joint profile: {e}"))?;
    let (width_mm, period_mm) = (s.width_m * 1e3, mm(profile.period()));
    let mut line = vec![];
    // One period repeated across the width (each period's first vertex is the last one of
    // the period before), up to the first vertex past the width (the chart clips it).
    // Vertical and overhanging faces (i_w + i_s >= 90 deg) keep their vertices.
    'periods: for k in 0..(width_mm / period_mm).ceil() as usize {
        for v in profile.vertices().iter().skip(usize::from(k > 0)) {
            let x = mm(v[0]) + k as f64 * period_mm;
            line.push((x, mm(v[1])));
            if x > width_mm + 1e-9 {
                break 'periods;
            }
        }
    }
    Ok(line)
}

/// SVG of shear stress and dilation against shear displacement.
pub fn curve_svg(curve: &[CurvePoint], p: &RunParams, title: &str) -> anyhow::Result<String> {
    let tau = stress_curve(curve.iter(), p);
    let dil: Vec<(f64, f64)> = curve
        .iter()
        .map(|c| (mm(c.shear_disp), mm(c.normal_disp)))
        .collect();
    plot::stacked(
        title,
        "shear displacement (mm)",
        &[
            Panel {
                y_label: "shear stress (MPa)",
                series: vec![Series {
                    label: "DEM",
                    points: &tau,
                    color: RGBColor(200, 40, 40),
                }],
            },
            Panel {
                y_label: "dilation (mm)",
                series: vec![Series {
                    label: "DEM",
                    points: &dil,
                    color: RGBColor(30, 90, 200),
                }],
            },
        ],
    )
}

/// Applies `--max-disp-mm`.
pub fn set_max_disp(p: &mut RunParams, max_disp_mm: Option<f64>) -> Result<(), UsageError> {
    if let Some(d) = max_disp_mm {
        if !(d.is_finite() && d > 0.0 && d <= 50.0) {
            return Err(UsageError(format!(
                "--max-disp-mm: must be in (0, 50] mm, got {d}"
            )));
        }
        p.loading.max_disp_m = d * 1e-3;
    }
    Ok(())
}

/// The `shear` subcommand.
pub fn run(args: &ShearArgs) -> anyhow::Result<()> {
    if let Some(path) = &args.resume {
        return resume(args, path);
    }
    let (mut p, resolution) = args.specimen.params()?;
    set_max_disp(&mut p, args.run.max_disp_mm)?;
    p.validate().map_err(|e| UsageError(e.to_string()))?;
    let every = args.run.checkpoint_every()?;
    let out = OutputDir::check(&args.run.out, args.run.force)?;
    let exec = Rayon::new(args.specimen.threads.unwrap_or(0))?;
    let started = Instant::now();

    let bar = progress_bar((p.loading.max_disp_m * 1e6) as u64, "um");
    bar.set_message("packing");
    let cache = args.specimen.cache();
    // The stepping loop runs on a pool thread: each pass then forks inside the pool
    // instead of waking it from outside twice per step.
    let (spec, result) = exec.install(|| -> anyhow::Result<_> {
        let mut spec = build_specimen(&p, &exec, cache.as_ref())?;
        bar.set_message("shearing");
        let run = DirectRun::new(&p, spec.assembly.timestep_s)?;
        let saver = Saver {
            out: &out,
            params: &p,
            resolution: &resolution,
            every,
        };
        let result = saver.drive_direct(&mut spec, run, &exec, &bar)?;
        Ok((spec, result))
    })?;
    bar.finish_and_clear();
    write_results(
        &out,
        &spec,
        &p,
        resolution,
        exec.threads(),
        &result,
        started,
    )
}

/// Where and how often a run saves its state.
pub struct Saver<'a> {
    pub out: &'a OutputDir,
    pub params: &'a RunParams,
    pub resolution: &'a str,
    /// `--checkpoint-every`.
    pub every: Option<u64>,
}

impl Saver<'_> {
    /// Saves `test` on `spec` as `name` in the output directory.
    pub fn save(&self, spec: &mut Specimen, name: &str, test: SavedTest) -> anyhow::Result<()> {
        self.out.create()?;
        Checkpoint::capture(spec, self.params, self.resolution, test)
            .save(&self.out.path().join(name))
    }

    /// Drives a direct run to the end, checkpointing every `self.every` steps.
    fn drive_direct(
        &self,
        spec: &mut Specimen,
        mut run: DirectRun,
        exec: &Rayon,
        bar: &indicatif::ProgressBar,
    ) -> anyhow::Result<ShearResult> {
        loop {
            let pause = next_pause(spec.world.state.step, self.every);
            let stop = run.drive(&mut spec.world, exec, pause, |d| {
                bar.set_position((d * 1e3).max(0.0) as u64)
            });
            if stop != Stop::Paused {
                return Ok(run.finish(&mut spec.world, self.params, stop));
            }
            self.save(spec, LATEST_CHECKPOINT_FILE, SavedTest::Direct(run.clone()))?;
        }
    }
}

/// `--resume FILE`: continue a saved direct shear test.
fn resume(args: &ShearArgs, path: &Path) -> anyhow::Result<()> {
    let mut given = args.specimen.given();
    given.push((args.run.max_disp_mm.is_some(), "--max-disp-mm"));
    refuse_with_resume(&given, "--threads, --checkpoint-every, --out and --force")?;
    let every = args.run.checkpoint_every()?;
    let ck = Checkpoint::load(path).map_err(|e| UsageError(format!("--resume: {e:#}")))?;
    let SavedTest::Direct(run) = ck.test.clone() else {
        return Err(UsageError(format!(
            "--resume {}: the checkpoint holds a {} test; resume it with rockjoint {} --resume",
            path.display(),
            ck.test.kind(),
            ck.test.kind()
        ))
        .into());
    };
    let out = OutputDir::check(&args.run.out, args.run.force)?;
    let exec = Rayon::new(args.specimen.threads.unwrap_or(0))?;
    let started = Instant::now();
    let mut spec = ck
        .restore()
        .map_err(|e| UsageError(format!("--resume {}: {e:#}", path.display())))?;
    let p = ck.params;
    let bar = progress_bar((p.loading.max_disp_m * 1e6) as u64, "um");
    bar.set_message("shearing");
    let saver = Saver {
        out: &out,
        params: &p,
        resolution: &ck.resolution,
        every,
    };
    let result = exec.install(|| saver.drive_direct(&mut spec, run, &exec, &bar))?;
    bar.finish_and_clear();
    write_results(
        &out,
        &spec,
        &p,
        ck.resolution,
        exec.threads(),
        &result,
        started,
    )
}

/// Writes the result files of a direct shear run and prints the one-line report.
fn write_results(
    out: &OutputDir,
    spec: &Specimen,
    p: &RunParams,
    resolution: String,
    threads: usize,
    result: &ShearResult,
    started: Instant,
) -> anyhow::Result<()> {
    let elapsed = started.elapsed().as_secs_f64();
    let summary = summary(spec, p, resolution, threads, result, elapsed);
    out.create()?;
    out.write("curve.csv", &curve_csv(&result.curve, p)?)?;
    out.write("cracks.csv", &cracks_csv(&result.cracks)?)?;
    let title = format!(
        "CNL direct shear: i_w = {} deg, sigma_n = {} MPa",
        p.specimen.angle_deg,
        p.loading.normal_stress_pa * 1e-6
    );
    out.write("curve.svg", curve_svg(&result.curve, p, &title)?.as_bytes())?;
    let reached_mm = result.curve.last().map_or(0.0, |c| mm(c.shear_disp));
    let map_title = format!("{title}: cracks to {reached_mm:.1} mm");
    write_crack_plots(out, "cracks", &result.cracks, p, &map_title)?;
    out.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    println!(
        "peak {:.3} MPa, residual {:.3} MPa, cracks {} tensile / {} shear, {} particles, {} steps, {:.1} s, state {}",
        summary.peak_mpa,
        summary.residual_mpa,
        summary.cracks_tensile,
        summary.cracks_shear,
        summary.particles,
        summary.steps,
        summary.elapsed_s,
        summary.state_hash
    );
    println!("results in {}", out.path().display());
    match &result.error {
        None => Ok(()),
        Some(e) => Err(anyhow::anyhow!(
            "the simulation {e} (partial results written)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polyline(angle_deg: f64) -> Vec<(f64, f64)> {
        let mut p = RunParams::default();
        p.specimen.angle_deg = angle_deg;
        profile_polyline_mm(&p.specimen).expect("Table 1's profiles")
    }

    /// A crack whose plane lies at `angle_deg` from the horizontal.
    fn crack_at(angle_deg: f64, kind: BreakKind) -> CrackEvent {
        let unit = rockjoint_core::units::UNIT_ONE as f64;
        let (s, c) = angle_deg.to_radians().sin_cos();
        CrackEvent {
            // The bond axis is the plane's normal: plane (c, s) = (-n_y, n_x).
            normal: [(s * unit).round() as i64, (-c * unit).round() as i64],
            kind,
            ..CrackEvent::default()
        }
    }

    #[test]
    fn load_ratios_are_fractions_of_the_bond_strengths() {
        let loads = BreakLoads {
            pull: 500,
            bending: 1000,
            shear: 250,
            tensile_capacity: 1000,
            shear_capacity: 500,
        };
        assert_eq!(load_ratios(&loads), [0.5, 1.0, 0.5]);
        let none = BreakLoads::default();
        assert!(load_ratios(&none).iter().all(|r| r.is_infinite()));
    }

    #[test]
    fn cracks_are_binned_by_the_angle_of_their_plane() {
        for a in [0.0, 30.0, 95.0, 179.0] {
            let e = crack_at(a, BreakKind::Tensile);
            assert!((crack_angle_deg(&e) - a).abs() < 1e-6, "{a}");
        }
        let cracks = [
            crack_at(31.0, BreakKind::Tensile),
            crack_at(39.0, BreakKind::Shear),
            crack_at(175.0, BreakKind::Shear),
            // The same plane as 0 deg, from the other side of the bond.
            crack_at(180.0, BreakKind::Tensile),
        ];
        let bins = rose_bins(&cracks, 18);
        assert_eq!(bins.len(), 18);
        assert_eq!(bins[3], [1, 1]);
        assert_eq!(bins[17], [0, 1]);
        assert_eq!(bins[0], [1, 0]);
        assert_eq!(bins.iter().map(|b| b[0] + b[1]).sum::<u64>(), 4);
    }

    #[test]
    fn the_drawn_profile_spans_the_width_with_every_tooth() {
        let width_mm = RunParams::default().specimen.width_m * 1e3;
        for angle in [15.0, 30.0, 45.0] {
            let line = polyline(angle);
            assert_eq!(line[0].0, 0.0, "{angle} deg");
            assert!(
                (line[line.len() - 1].0 - width_mm).abs() < 1e-6,
                "{angle} deg"
            );
            // Four periods of 2 slopes x 5 secondary teeth x 2 faces, no repeated vertex.
            assert_eq!(line.len(), 4 * 20 + 1, "{angle} deg");
            assert!(line.windows(2).all(|w| w[0] != w[1]), "{angle} deg");
        }
        // At 45 deg the secondary teeth (i_s = 45) stand on the slope as a staircase:
        // vertical faces, which must be drawn as such.
        let vertical = polyline(45.0)
            .windows(2)
            .filter(|w| (w[0].0 - w[1].0).abs() < 1e-6)
            .count();
        assert_eq!(vertical, 4 * 10, "one vertical face per secondary tooth");
    }
}
