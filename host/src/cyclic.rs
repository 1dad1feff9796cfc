//! `rockjoint cyclic`: pre-peak cyclic shear under CNL (DESIGN.md section 3, paper 4.4).
//!
//! The direct peak strength that sets the cyclic bounds comes from a direct shear run of
//! the same specimen (same parameters and seed), or from `--peak-mpa`. Writes into
//! `--out DIR` what `shear` writes (`curve.csv` with a `stage` column, `cracks.csv`,
//! `curve.svg`, `summary.json` whose `peak_mpa`/`residual_mpa` are the post-cycling
//! strengths, plus a `cyclic` section), and `cycles.csv`: one row per cycle.

use crate::exec::Rayon;
use crate::io::checkpoint::{Checkpoint, SavedTest};
use crate::io::output::OutputDir;
use crate::io::plot::{self, Panel, Series};
use crate::shear::{self, Saver, ShearResult, SpecimenArgs, LATEST_CHECKPOINT_FILE};
pub use crate::sim::Stop;
use crate::sim::{build_specimen, next_pause, Specimen};
use crate::store::VecStore;
use crate::UsageError;
use clap::{Args, ValueEnum};
use plotters::style::RGBColor;
use rockjoint_core::exec::Executor;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cracks::CrackEvent;
use rockjoint_core::protocol::cyclic::{CycleRecord, CyclicShear, CyclicSpec, Event, LowerBound};
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_core::world::World;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LowerBoundArg {
    /// Unload to zero shear stress (the paper's scheme).
    Zero,
    /// Unload to -A x peak (fully reversed cycles).
    Reverse,
}

#[derive(Args, Debug)]
pub struct CyclicArgs {
    #[command(flatten)]
    pub specimen: SpecimenArgs,
    /// Cyclic amplitude A, a fraction of the direct peak strength in (0, 1) (paper: 0.5).
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "resume"
    )]
    pub amplitude: Option<f64>,
    /// Number of cycles N >= 0 (paper: 20, 50, 100, 200, 500). With --resume: continue
    /// cycling to this total before the monotonic stage.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "resume"
    )]
    pub cycles: Option<i64>,
    /// Where each reversal stops unloading: zero (default) or reverse.
    #[arg(long = "lower-bound", value_enum)]
    pub lower_bound: Option<LowerBoundArg>,
    /// Continue the test saved in this checkpoint: a run's `checkpoint.rjck`, written when
    /// cycling ends (more cycles with --cycles), or `checkpoint-latest.rjck` (see
    /// --checkpoint-every).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Direct peak strength in MPa; without it a direct shear run of the same specimen
    /// measures it first.
    #[arg(long = "peak-mpa", allow_negative_numbers = true)]
    pub peak_mpa: Option<f64>,
    #[command(flatten)]
    pub run: shear::RunArgs,
}

/// The `cyclic` section of `summary.json`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
pub struct CyclicSummary {
    pub amplitude: f64,
    pub cycles: u32,
    pub cycles_completed: u32,
    pub lower_bound: String,
    pub direct_peak_mpa: f64,
    /// `direct run` or `--peak-mpa`.
    pub direct_peak_source: String,
    /// Shear displacement when the first reversal happened (mm): the displacement before
    /// cycling (paper Fig. 18b).
    pub disp_before_cycling_mm: Option<f64>,
    /// Displacement range of the last cycle (mm).
    pub last_cycle_disp_min_mm: Option<f64>,
    pub last_cycle_disp_max_mm: Option<f64>,
    pub cracks_tensile_after_cycling: Option<u64>,
    pub cracks_shear_after_cycling: Option<u64>,
    /// State hash when cycling ended (before the monotonic stage).
    pub state_hash_after_cycling: Option<String>,
}

/// A cyclic run in progress: the protocol and what it has produced so far. Saved whole in
/// a checkpoint ([`crate::io::checkpoint`]).
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug)]
pub struct CyclicRun {
    pub protocol: CyclicShear,
    pub curve: Vec<CurvePoint>,
    /// Per curve row: `true` in the monotonic stage.
    pub stages: Vec<bool>,
    pub cycles: Vec<CycleRecord>,
    pub cracks: Vec<CrackEvent>,
    pub consolidation_steps: u64,
    pub consolidation_converged: bool,
    /// State hash when cycling ended.
    pub hash_after_cycling: Option<u64>,
}

impl CyclicRun {
    /// A fresh run of `cyclic` on a specimen whose timestep is `dt_s`.
    pub fn new(p: &RunParams, cyclic: &CyclicSpec, dt_s: f64) -> anyhow::Result<Self> {
        Ok(CyclicRun {
            protocol: CyclicShear::new(p, cyclic, dt_s)?,
            curve: vec![],
            stages: vec![],
            cycles: vec![],
            cracks: vec![],
            consolidation_steps: 0,
            consolidation_converged: false,
            hash_after_cycling: None,
        })
    }

    /// Steps the protocol until cycling ends (when `pause_after_cycling`), the test
    /// finishes, or the simulation fails. `progress` gets (completed cycles, displacement
    /// in mm).
    pub fn drive<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
        pause_after_cycling: bool,
        progress: impl FnMut(u32, f64),
    ) -> Stop {
        self.drive_until(world, exec, pause_after_cycling, u64::MAX, progress)
    }

    /// As [`CyclicRun::drive`], and also pauses ([`Stop::Paused`]) at the first event at
    /// or after step `pause_step`.
    pub fn drive_until<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
        pause_after_cycling: bool,
        pause_step: u64,
        mut progress: impl FnMut(u32, f64),
    ) -> Stop {
        loop {
            match self.next_event(world, exec) {
                Err(e) => return Stop::Failed(e),
                Ok(Event::Point { point, .. }) => {
                    progress(self.cycles.len() as u32, mm(point.shear_disp))
                }
                Ok(Event::Cycle(_)) => {
                    progress(self.cycles.len() as u32, mm(world.state.frame.offset[0]))
                }
                Ok(Event::CyclingDone) if pause_after_cycling => return Stop::CyclingDone,
                Ok(Event::Finished) => return Stop::Finished,
                Ok(Event::Consolidated { .. } | Event::CyclingDone) => {}
            }
            if world.state.step >= pause_step {
                return Stop::Paused;
            }
        }
    }

    /// Runs the protocol to its next event and records it (curve row, cycle, cracks, the
    /// state hash when cycling ends). A failure says at which step.
    pub fn next_event<E: Executor>(
        &mut self,
        world: &mut World<VecStore>,
        exec: &E,
    ) -> Result<Event, String> {
        let event = shear::protocol_event(self.protocol.advance(world, exec), world);
        world.drain_cracks(|e| self.cracks.push(*e));
        let event = event?;
        match event {
            Event::Consolidated { steps, converged } => {
                self.consolidation_steps = steps;
                self.consolidation_converged = converged;
            }
            Event::Point { point, monotonic } => {
                self.curve.push(point);
                self.stages.push(monotonic);
            }
            Event::Cycle(record) => self.cycles.push(record),
            Event::CyclingDone => self.hash_after_cycling = Some(world.state_hash()),
            Event::Finished => {}
        }
        Ok(event)
    }

    /// The result once driven to the end (or failure): the strength is that of the
    /// monotonic stage after cycling.
    pub fn finish(self, world: &mut World<VecStore>, p: &RunParams, stop: Stop) -> CyclicResult {
        let monotonic = shear::stress_curve(
            self.curve
                .iter()
                .zip(&self.stages)
                .filter(|(_, &m)| m)
                .map(|(c, _)| c),
            p,
        );
        let consolidation = (self.consolidation_steps, self.consolidation_converged);
        CyclicResult {
            run: ShearResult::new(
                self.curve,
                self.cracks,
                consolidation,
                &monotonic,
                world,
                stop,
            ),
            stages: self.stages,
            cycles: self.cycles,
            hash_after_cycling: self.hash_after_cycling,
        }
    }
}

/// Everything a cyclic run produced.
pub struct CyclicResult {
    pub run: ShearResult,
    /// Curve rows with `true` for the monotonic stage.
    pub stages: Vec<bool>,
    pub cycles: Vec<CycleRecord>,
    pub hash_after_cycling: Option<u64>,
}

impl CyclicResult {
    /// The cracks formed up to the end of the last cycle (those the paper's Figs. 11-16
    /// show), without the monotonic stage's.
    pub fn cracks_after_cycling(&self) -> Vec<CrackEvent> {
        let end = self.cycles.last().map_or(0, |c| c.step);
        self.run
            .cracks
            .iter()
            .filter(|e| e.step <= end)
            .copied()
            .collect()
    }
}

/// Checks the cyclic options (exit code 2 on a bad one).
fn cyclic_spec(args: &CyclicArgs, peak_mpa: f64) -> Result<CyclicSpec, UsageError> {
    let amplitude = args
        .amplitude
        .ok_or_else(|| UsageError("--amplitude: required (a fraction in (0, 1))".into()))?;
    if !(amplitude.is_finite() && amplitude > 0.0 && amplitude < 1.0) {
        return Err(UsageError(format!(
            "--amplitude: must be a fraction in (0, 1) of the direct peak, got {amplitude}"
        )));
    }
    let n = args
        .cycles
        .ok_or_else(|| UsageError("--cycles: required (a whole number >= 0)".into()))?;
    let cycles = u32::try_from(n)
        .map_err(|_| UsageError(format!("--cycles: must be a whole number >= 0, got {n}")))?;
    let spec = CyclicSpec {
        amplitude,
        direct_peak_pa: peak_mpa * 1e6,
        cycles,
        lower_bound: match args.lower_bound.unwrap_or(LowerBoundArg::Zero) {
            LowerBoundArg::Zero => LowerBound::Zero,
            LowerBoundArg::Reverse => LowerBound::Reverse,
        },
    };
    spec.validate()
        .map_err(|e| UsageError(format!("--peak-mpa / --amplitude: {e}")))?;
    Ok(spec)
}

/// Runs the whole cyclic protocol on a specimen (no checkpoint).
pub fn run_cyclic<E: Executor>(
    spec: &mut Specimen,
    p: &RunParams,
    cyclic: &CyclicSpec,
    exec: &E,
    progress: impl FnMut(u32, f64),
) -> anyhow::Result<CyclicResult> {
    let mut run = CyclicRun::new(p, cyclic, spec.assembly.timestep_s)?;
    let stop = run.drive(&mut spec.world, exec, false, progress);
    Ok(run.finish(&mut spec.world, p, stop))
}

/// `curve.csv` of a cyclic run: the `shear` columns and `stage` (cycling|monotonic).
fn curve_csv(curve: &[CurvePoint], stages: &[bool], p: &RunParams) -> anyhow::Result<Vec<u8>> {
    let base = shear::curve_csv(curve, p)?;
    let mut out = Vec::with_capacity(base.len() + 12 * curve.len());
    for (i, line) in base.split_inclusive(|&b| b == b'\n').enumerate() {
        let body = line.strip_suffix(b"\n").unwrap_or(line);
        out.extend_from_slice(body);
        let tag: &[u8] = match i {
            0 => b",stage",
            _ if stages.get(i - 1) == Some(&true) => b",monotonic",
            _ => b",cycling",
        };
        out.extend_from_slice(tag);
        out.push(b'\n');
    }
    Ok(out)
}

/// `cycles.csv`: one row per cycle.
pub fn cycles_csv(cycles: &[CycleRecord], p: &RunParams) -> anyhow::Result<Vec<u8>> {
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record([
        "cycle",
        "disp_min_mm",
        "disp_max_mm",
        "normal_disp_mm",
        "cracks_tensile",
        "cracks_shear",
        "stress_max_mpa",
        "stress_min_mpa",
        "step",
    ])?;
    for c in cycles {
        out.write_record([
            c.cycle.to_string(),
            format!("{:.6}", mm(c.disp_min)),
            format!("{:.6}", mm(c.disp_max)),
            format!("{:.6}", mm(c.normal_disp)),
            c.cracks_tensile.to_string(),
            c.cracks_shear.to_string(),
            format!("{:.6}", stress_pa(c.force_max, w, t) * 1e-6),
            format!("{:.6}", stress_pa(c.force_min, w, t) * 1e-6),
            c.step.to_string(),
        ])?;
    }
    Ok(out.into_inner()?)
}

/// SVG: shear stress and dilation against shear displacement, cycling and monotonic
/// stages in two colours.
fn curve_svg(
    curve: &[CurvePoint],
    stages: &[bool],
    p: &RunParams,
    title: &str,
) -> anyhow::Result<String> {
    let (w, t) = (p.specimen.width_m, p.specimen.thickness_m);
    let pick = |monotonic: bool, f: &dyn Fn(&CurvePoint) -> f64| -> Vec<(f64, f64)> {
        curve
            .iter()
            .zip(stages)
            .filter(|(_, &m)| m == monotonic)
            .map(|(c, _)| (mm(c.shear_disp), f(c)))
            .collect()
    };
    let tau = |c: &CurvePoint| stress_pa(c.shear_force, w, t) * 1e-6;
    let dil = |c: &CurvePoint| mm(c.normal_disp);
    let (tau_c, tau_m) = (pick(false, &tau), pick(true, &tau));
    let (dil_c, dil_m) = (pick(false, &dil), pick(true, &dil));
    let cycling = RGBColor(230, 140, 20);
    let monotonic = RGBColor(200, 40, 40);
    plot::stacked(
        title,
        "shear displacement (mm)",
        &[
            Panel {
                y_label: "shear stress (MPa)",
                series: vec![
                    Series {
                        label: "cycling",
                        points: &tau_c,
                        color: cycling,
                    },
                    Series {
                        label: "after cycling",
                        points: &tau_m,
                        color: monotonic,
                    },
                ],
            },
            Panel {
                y_label: "dilation (mm)",
                series: vec![
                    Series {
                        label: "cycling",
                        points: &dil_c,
                        color: cycling,
                    },
                    Series {
                        label: "after cycling",
                        points: &dil_m,
                        color: RGBColor(30, 90, 200),
                    },
                ],
            },
        ],
    )
}

/// Name of the checkpoint written when cycling ends.
pub const CHECKPOINT_FILE: &str = "checkpoint.rjck";

/// The `cyclic` subcommand.
pub fn run(args: &CyclicArgs) -> anyhow::Result<()> {
    if let Some(path) = &args.resume {
        return resume(args, path);
    }
    let (mut p, resolution) = args.specimen.params()?;
    shear::set_max_disp(&mut p, args.run.max_disp_mm)?;
    p.validate().map_err(|e| UsageError(e.to_string()))?;
    // Check every option before any work: a placeholder peak when it is to be measured.
    let mut spec = cyclic_spec(args, args.peak_mpa.unwrap_or(1.0))?;
    let every = args.run.checkpoint_every()?;
    let out = OutputDir::check(&args.run.out, args.run.force)?;
    let exec = Rayon::new(args.specimen.threads.unwrap_or(0))?;
    let started = Instant::now();
    let cache = args.specimen.cache();

    let (specimen, result, peak_source) = exec.install(|| -> anyhow::Result<_> {
        let peak_source = match args.peak_mpa {
            Some(_) => "--peak-mpa",
            None => {
                let bar = shear::progress_bar((p.loading.max_disp_m * 1e6) as u64, "um");
                bar.set_message("direct peak");
                let mut direct = build_specimen(&p, &exec, cache.as_ref())?;
                let r = shear::run_direct(&mut direct, &p, &exec, |d| {
                    bar.set_position((d * 1e3) as u64)
                })?;
                bar.finish_and_clear();
                if let Some(e) = r.error {
                    anyhow::bail!("the direct run for the peak strength {e}");
                }
                eprintln!("direct peak strength {:.3} MPa", r.peak_mpa);
                spec = cyclic_spec(args, r.peak_mpa)?;
                "direct run"
            }
        };
        let mut specimen = build_specimen(&p, &exec, cache.as_ref())?;
        let run = CyclicRun::new(&p, &spec, specimen.assembly.timestep_s)?;
        let saver = Saver {
            out: &out,
            params: &p,
            resolution: &resolution,
            every,
        };
        let result = drive_with_checkpoint(&mut specimen, run, &exec, &saver, &spec, peak_source)?;
        Ok((specimen, result, peak_source))
    })?;
    let elapsed = started.elapsed().as_secs_f64();
    write_results(
        &out,
        &specimen,
        &p,
        resolution,
        &spec,
        peak_source,
        &result,
        exec.threads(),
        elapsed,
    )
}

/// Drives `run` to the end, writing `checkpoint.rjck` into `out` when cycling ends and
/// `checkpoint-latest.rjck` every `saver.every` steps.
fn drive_with_checkpoint(
    specimen: &mut Specimen,
    mut run: CyclicRun,
    exec: &Rayon,
    saver: &Saver,
    spec: &CyclicSpec,
    peak_source: &str,
) -> anyhow::Result<CyclicResult> {
    let p = saver.params;
    let total = run.protocol.cycles();
    let bar = shear::progress_bar(total as u64, "cycles");
    let show_displacement = |bar: &indicatif::ProgressBar| {
        bar.set_length((p.loading.max_disp_m * 1e6) as u64);
        bar.set_style(shear::progress_bar(0, "um").style());
        bar.set_message("after cycles");
    };
    let saved = |run: &CyclicRun| SavedTest::Cyclic {
        spec: *spec,
        peak_source: peak_source.to_string(),
        run: run.clone(),
    };
    let mut cycling = run.hash_after_cycling.is_none() || run.protocol.completed_cycles() < total;
    if cycling {
        bar.set_message("cycling");
    } else {
        show_displacement(&bar);
    }
    let stop = loop {
        let pause = next_pause(specimen.world.state.step, saver.every);
        let stop = run.drive_until(&mut specimen.world, exec, true, pause, |n, d| {
            if cycling {
                bar.set_position(n as u64)
            } else {
                bar.set_position((d * 1e3).max(0.0) as u64)
            }
        });
        match stop {
            Stop::Paused => saver.save(specimen, LATEST_CHECKPOINT_FILE, saved(&run))?,
            Stop::CyclingDone => {
                saver.save(specimen, CHECKPOINT_FILE, saved(&run))?;
                cycling = false;
                show_displacement(&bar);
            }
            Stop::Finished | Stop::Failed(_) => break stop,
        }
    };
    bar.finish_and_clear();
    Ok(run.finish(&mut specimen.world, p, stop))
}

/// `--resume FILE`: continue a saved cyclic test (where it was saved; at the end of
/// cycling, more cycles first with --cycles).
fn resume(args: &CyclicArgs, path: &std::path::Path) -> anyhow::Result<()> {
    let mut given = args.specimen.given();
    given.extend([
        (args.amplitude.is_some(), "--amplitude"),
        (args.peak_mpa.is_some(), "--peak-mpa"),
        (args.run.max_disp_mm.is_some(), "--max-disp-mm"),
        (args.lower_bound.is_some(), "--lower-bound"),
    ]);
    shear::refuse_with_resume(
        &given,
        "--cycles, --threads, --checkpoint-every, --out and --force",
    )?;
    let every = args.run.checkpoint_every()?;
    let ck = Checkpoint::load(path).map_err(|e| UsageError(format!("--resume: {e:#}")))?;
    let SavedTest::Cyclic {
        spec: mut cyclic,
        peak_source,
        mut run,
    } = ck.test.clone()
    else {
        return Err(UsageError(format!(
            "--resume {}: the checkpoint holds a {} test; resume it with rockjoint shear --resume",
            path.display(),
            ck.test.kind()
        ))
        .into());
    };
    let out = OutputDir::check(&args.run.out, args.run.force)?;
    let exec = Rayon::new(args.specimen.threads.unwrap_or(0))?;
    let started = Instant::now();
    let mut specimen = ck
        .restore()
        .map_err(|e| UsageError(format!("--resume {}: {e:#}", path.display())))?;
    let p = ck.params;
    if let Some(c) = args.cycles {
        let total = u32::try_from(c)
            .map_err(|_| UsageError(format!("--cycles: must be a whole number >= 0, got {c}")))?;
        run.protocol
            .extend_cycles(total, &specimen.world)
            .map_err(|e| UsageError(format!("--cycles {total} with --resume: {e}")))?;
        cyclic.cycles = total;
    }
    let saver = Saver {
        out: &out,
        params: &p,
        resolution: &ck.resolution,
        every,
    };
    let result = exec.install(|| {
        drive_with_checkpoint(&mut specimen, run, &exec, &saver, &cyclic, &peak_source)
    })?;
    write_results(
        &out,
        &specimen,
        &p,
        ck.resolution.clone(),
        &cyclic,
        &peak_source,
        &result,
        exec.threads(),
        started.elapsed().as_secs_f64(),
    )
}

/// Writes the result files and prints the one-line report.
#[allow(clippy::too_many_arguments)]
fn write_results(
    out: &OutputDir,
    specimen: &Specimen,
    p: &RunParams,
    resolution: String,
    spec: &CyclicSpec,
    peak_source: &str,
    result: &CyclicResult,
    threads: usize,
    elapsed: f64,
) -> anyhow::Result<()> {
    let mut summary = shear::summary(specimen, p, resolution, threads, &result.run, elapsed);
    let last = result.cycles.last();
    summary.cyclic = Some(CyclicSummary {
        amplitude: spec.amplitude,
        cycles: spec.cycles,
        cycles_completed: result.cycles.len() as u32,
        lower_bound: spec.lower_bound.name().into(),
        direct_peak_mpa: spec.direct_peak_pa * 1e-6,
        direct_peak_source: peak_source.into(),
        disp_before_cycling_mm: result.cycles.first().map(|c| mm(c.disp_max)),
        last_cycle_disp_min_mm: last.map(|c| mm(c.disp_min)),
        last_cycle_disp_max_mm: last.map(|c| mm(c.disp_max)),
        cracks_tensile_after_cycling: last.map(|c| c.cracks_tensile),
        cracks_shear_after_cycling: last.map(|c| c.cracks_shear),
        state_hash_after_cycling: result.hash_after_cycling.map(|h| format!("{h:016x}")),
    });
    out.create()?;
    let run = &result.run;
    out.write("curve.csv", &curve_csv(&run.curve, &result.stages, p)?)?;
    out.write("cycles.csv", &cycles_csv(&result.cycles, p)?)?;
    out.write("cracks.csv", &shear::cracks_csv(&run.cracks)?)?;
    let title = format!(
        "CNL pre-peak cyclic shear: i_w = {} deg, sigma_n = {} MPa, A = {}, N = {}",
        p.specimen.angle_deg,
        p.loading.normal_stress_pa * 1e-6,
        spec.amplitude,
        spec.cycles
    );
    out.write(
        "curve.svg",
        curve_svg(&run.curve, &result.stages, p, &title)?.as_bytes(),
    )?;
    // The paper's Figs. 11-16 show the cracks after the cycles; the full map adds the
    // monotonic stage's.
    shear::write_crack_plots(
        &out,
        "cracks-after-cycling",
        &result.cracks_after_cycling(),
        p,
        &format!("{title}: cracks after {} cycles", result.cycles.len()),
    )?;
    shear::write_crack_plots(
        &out,
        "cracks",
        &run.cracks,
        p,
        &format!("{title}: all cracks"),
    )?;
    out.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    println!(
        "{} of {} cycles at A = {} of {:.3} MPa; after cycling peak {:.3} MPa, residual {:.3} MPa; cracks {} tensile / {} shear; {} steps, {:.1} s, state {}",
        result.cycles.len(),
        spec.cycles,
        spec.amplitude,
        spec.direct_peak_pa * 1e-6,
        summary.peak_mpa,
        summary.residual_mpa,
        summary.cracks_tensile,
        summary.cracks_shear,
        summary.steps,
        summary.elapsed_s,
        summary.state_hash
    );
    println!("results in {}", out.path().display());
    match &run.error {
        None => Ok(()),
        Some(e) => Err(anyhow::anyhow!(
            "the simulation {e} (partial results written)"
        )),
    }
}
