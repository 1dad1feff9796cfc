//! `rockjoint shear`: a CNL direct shear test of a two-order asperity joint (paper 4.3).
//!
//! Writes into `--out DIR`: `curve.csv` (a row every `record_interval` of shear
//! displacement), `cracks.csv` (one row per broken bond), `summary.json`, `curve.svg`
//! (shear stress and dilation against shear displacement) and `cracks.svg` (where the bonds
//! broke, by kind).

use crate::args::{
    refuse_with_resume, set_max_disp, RunArgs, SpecimenArgs, LATEST_CHECKPOINT_FILE,
};
use crate::figures::{curve_svg, write_crack_plots};
use crate::io::output::OutputDir;
use crate::progress::progress_bar;
use crate::saver::Saver;
use crate::specimen::build_specimen;
use crate::InputError;
use clap::Args;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::observe::mm;
use rockjoint_run::checkpoint::Checkpoint;
use rockjoint_run::exec::Rayon;
use rockjoint_run::results::csv::{cracks_csv, curve_csv};
use rockjoint_run::results::summary::summary;
use rockjoint_run::results::ShearResult;
use rockjoint_run::shear_test::{next_pause, DirectRun, ShearTest, Stop};
use rockjoint_run::specimen::Specimen;
use std::path::{Path, PathBuf};
use std::time::Instant;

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

/// The `shear` subcommand.
pub fn run(args: &ShearArgs) -> anyhow::Result<()> {
    if let Some(path) = &args.resume {
        return resume(args, path);
    }
    let (mut p, resolution) = args.specimen.params()?;
    set_max_disp(&mut p, args.run.max_disp_mm)?;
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
        let result = drive_direct(&saver, &mut spec, run, &exec, &bar)?;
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

/// Drives a direct run to the end, checkpointing every `saver.every` steps.
fn drive_direct(
    saver: &Saver,
    spec: &mut Specimen,
    mut run: DirectRun,
    exec: &Rayon,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<ShearResult> {
    loop {
        let pause = next_pause(spec.world.state.step, saver.every);
        let stop = run.drive(&mut spec.world, exec, pause, |d| {
            bar.set_position((d * 1e3).max(0.0) as u64)
        });
        if stop != Stop::Paused {
            return Ok(run.finish(&mut spec.world, saver.params, stop));
        }
        saver.save(spec, LATEST_CHECKPOINT_FILE, ShearTest::Direct(run.clone()))?;
    }
}

/// `--resume FILE`: continue a saved direct shear test.
fn resume(args: &ShearArgs, path: &Path) -> anyhow::Result<()> {
    let mut given = args.specimen.given();
    given.push((args.run.max_disp_mm.is_some(), "--max-disp-mm"));
    refuse_with_resume(&given, "--threads, --checkpoint-every, --out and --force")?;
    let every = args.run.checkpoint_every()?;
    let ck = Checkpoint::load(path).map_err(|e| InputError(format!("--resume: {e:#}")))?;
    let ShearTest::Direct(run) = ck.test.clone() else {
        return Err(InputError(format!(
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
        .map_err(|e| InputError(format!("--resume {}: {e:#}", path.display())))?;
    let p = ck.params;
    let bar = progress_bar((p.loading.max_disp_m * 1e6) as u64, "um");
    bar.set_message("shearing");
    let saver = Saver {
        out: &out,
        params: &p,
        resolution: &ck.resolution,
        every,
    };
    let result = exec.install(|| drive_direct(&saver, &mut spec, run, &exec, &bar))?;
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
