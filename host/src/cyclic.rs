//! `rockjoint cyclic`: pre-peak cyclic shear under CNL (docs/design.md, paper 4.4).
//!
//! The direct peak strength that sets the cyclic bounds comes from a direct shear run of
//! the same specimen (same parameters and seed), or from `--peak-mpa`. Writes into
//! `--out DIR` what `shear` writes (`curve.csv` with a `stage` column, `cracks.csv`,
//! `curve.svg`, `summary.json` whose `peak_mpa`/`residual_mpa` are the post-cycling
//! strengths, plus a `cyclic` section), and `cycles.csv`: one row per cycle.
//!
//! The file is as long as the command: a new run, a resumed one, periodic checkpoints and
//! its own figure (stress by stage), each a short function over the run library.

use crate::args::{
    self, refuse_with_resume, AmplitudeOf, CyclicProtocolArgs, RunArgs, SpecimenArgs,
    LATEST_CHECKPOINT_FILE,
};
use crate::figures::write_crack_plots;
use crate::io::output::OutputDir;
use crate::io::plot::{self, Panel, Series};
use crate::progress::progress_bar;
use crate::saver::Saver;
use crate::specimen::build_specimen;
use crate::InputError;
use clap::{Args, ValueEnum};
use plotters::style::RGBColor;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_run::checkpoint::Checkpoint;
use rockjoint_run::exec::Rayon;
use rockjoint_run::results::csv::{cracks_csv, cycles_csv, cyclic_curve_csv};
use rockjoint_run::results::summary::{summary, CyclicSummary};
use rockjoint_run::shear_test::{next_pause, CyclicResult, CyclicRun, ShearTest, Stop};
use rockjoint_run::specimen::Specimen;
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
    /// measures it first (or Table 2's mean with --amplitude-of lab).
    #[arg(
        long = "peak-mpa",
        allow_negative_numbers = true,
        conflicts_with = "amplitude_of"
    )]
    pub peak_mpa: Option<f64>,
    #[command(flatten)]
    pub protocol: CyclicProtocolArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Checks the cyclic options (exit code 2 on a bad one).
fn cyclic_spec(args: &CyclicArgs, peak_mpa: f64) -> Result<CyclicSpec, InputError> {
    let amplitude = args
        .amplitude
        .ok_or_else(|| InputError("--amplitude: required (a fraction in (0, 1))".into()))?;
    if !(amplitude.is_finite() && amplitude > 0.0 && amplitude < 1.0) {
        return Err(InputError(format!(
            "--amplitude: must be a fraction in (0, 1) of the direct peak, got {amplitude}"
        )));
    }
    let n = args
        .cycles
        .ok_or_else(|| InputError("--cycles: required (a whole number >= 0)".into()))?;
    let cycles = u32::try_from(n)
        .map_err(|_| InputError(format!("--cycles: must be a whole number >= 0, got {n}")))?;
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
        .map_err(|e| InputError(format!("--peak-mpa / --amplitude: {e}")))?;
    Ok(spec)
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
    args::set_max_disp(&mut p, args.run.max_disp_mm)?;
    args.protocol.apply(&mut p);
    let lab_peak = match args.protocol.amplitude_of() {
        AmplitudeOf::Lab => Some(args::lab_peak_mpa(&p)?),
        AmplitudeOf::Specimen => None,
    };
    let given_peak = args.peak_mpa.or(lab_peak);
    // Check every option before any work: a placeholder peak when it is to be measured.
    let mut spec = cyclic_spec(args, given_peak.unwrap_or(1.0))?;
    let every = args.run.checkpoint_every()?;
    let out = OutputDir::check(&args.run.out, args.run.force)?;
    let exec = Rayon::new(args.specimen.threads.unwrap_or(0))?;
    let started = Instant::now();
    let cache = args.specimen.cache();

    let (specimen, result, peak_source) = exec.install(|| -> anyhow::Result<_> {
        let peak_source = match (args.peak_mpa, lab_peak) {
            (Some(_), _) => "--peak-mpa",
            (None, Some(_)) => "lab (Table 2 mean)",
            (None, None) => {
                let bar = progress_bar((p.loading.max_disp_m * 1e6) as u64, "um");
                bar.set_message("direct peak");
                let mut direct = build_specimen(&p, &exec, cache.as_ref())?;
                let r =
                    rockjoint_run::shear_test::direct::run_direct(&mut direct, &p, &exec, |d| {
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
    let bar = progress_bar(total as u64, "cycles");
    let show_displacement = |bar: &indicatif::ProgressBar| {
        bar.set_length((p.loading.max_disp_m * 1e6) as u64);
        bar.set_style(progress_bar(0, "um").style());
        bar.set_message("after cycles");
    };
    let saved = |run: &CyclicRun| ShearTest::Cyclic {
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
    given.extend(args.protocol.given());
    refuse_with_resume(
        &given,
        "--cycles, --threads, --checkpoint-every, --out and --force",
    )?;
    let every = args.run.checkpoint_every()?;
    let ck = Checkpoint::load(path).map_err(|e| InputError(format!("--resume: {e:#}")))?;
    let ShearTest::Cyclic {
        spec: mut cyclic,
        peak_source,
        mut run,
    } = ck.test.clone()
    else {
        return Err(InputError(format!(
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
        .map_err(|e| InputError(format!("--resume {}: {e:#}", path.display())))?;
    let p = ck.params;
    if let Some(c) = args.cycles {
        let total = u32::try_from(c)
            .map_err(|_| InputError(format!("--cycles: must be a whole number >= 0, got {c}")))?;
        run.protocol
            .extend_cycles(total, &specimen.world)
            .map_err(|e| InputError(format!("--cycles {total} with --resume: {e}")))?;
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
    let mut summary = summary(specimen, p, resolution, threads, &result.run, elapsed);
    summary.cyclic = Some(CyclicSummary::new(spec, p, peak_source, result));
    out.create()?;
    let run = &result.run;
    out.write(
        "curve.csv",
        &cyclic_curve_csv(&run.curve, &result.stages, p)?,
    )?;
    out.write("cycles.csv", &cycles_csv(&result.cycles, p)?)?;
    out.write("cracks.csv", &cracks_csv(&run.cracks)?)?;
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
    write_crack_plots(
        out,
        "cracks-after-cycling",
        &result.cracks_after_cycling(),
        p,
        &format!("{title}: cracks after {} cycles", result.cycles_completed()),
    )?;
    write_crack_plots(
        out,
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
        result.cycles_completed(),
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
