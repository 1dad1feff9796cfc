//! `rockjoint paper`: the paper's test programme against its measurements (paper Tables
//! 1-2, sections 3-4; docs/cli.md).
//!
//! The three direct shear cases of Table 2 (15 deg / 1 MPa, 30 / 2, 45 / 4), each compared
//! with the measured mean peak and its failure mode, then for each case the pre-peak cyclic
//! series at A = 50 %, N = 20, 50, 100, 200, 500, at [`SERIES_VELOCITY_M_S`] (Table 2's
//! direct tests at the job's velocity), with a direct test of the same specimen at the
//! series' velocity as reference. A series is one chain of cycles: the state at N cycles
//! is grown into the next N
//! ([`rockjoint_core::protocol::cyclic::CyclicShear::extend_cycles`], the same bits as a
//! fresh run), and at each N a copy shears on monotonically for the post-cycling strength. So the series costs its 500 cycles once, not 870 times over, and the copies
//! run in parallel with the chain.
//!
//! Every simulation runs on one thread with the serial executor; simulations run side by
//! side on `--threads` workers, in a FIFO scope: the cases (each a direct test, then its
//! chain) are spawned first and so taken before the post-cycling copies their chains spawn,
//! which keeps the long chains off the end of the job (measured in docs/performance.md).
//! The job prints, and `paper.json` holds under `cost`, the seconds of one thread spent in
//! direct tests, cycling and post-cycling shear. Results do not depend on the schedule
//! (each simulation is deterministic and independent), so the tables are the same bytes
//! on any thread count.
//!
//! It closes with the lab's trend per case, reproduced or not, and the ROM fitted from the
//! job's runs (`surrogate.rs`).
//!
//! Writes `direct.csv`, `cyclic.csv`, `runs.csv`, `rom.json`, `paper.json`, `direct.svg`,
//! `cyclic.svg` and, per run,
//! `runs/<name>.csv` (its curve) and `runs/<name>-cracks.svg` (its crack map; a cyclic
//! run's at the end of its cycles) into `--out`.
//!
//! The job reads top to bottom in one file (cases, packings, chains of cycles, the
//! tables); its report schema and its files are apart (`report.rs`, `output.rs`).

mod output;
mod report;
mod surrogate;

pub use report::{table2_cases, Case, CyclicRow, DirectRow, JobCost, PackingRow, Report};

use crate::args::{AmplitudeOf, CyclicProtocolArgs, SpecimenArgs};
use crate::io::output::OutputDir;
use crate::specimen::build_specimen;
use crate::InputError;
use clap::Args;
use rockjoint_core::contact::BreakKind;
use rockjoint_core::cracks::{CrackEvent, Region};
use rockjoint_core::exec::Serial;
use rockjoint_core::params::RunParams;
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_core::protocol::failure_mode;
use rockjoint_core::protocol::observe::mm;
use rockjoint_run::series;
use rockjoint_run::shear_test::CyclicResult;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

/// Shear velocity of the cyclic series unless asked otherwise (m/s): at the direct tests'
/// 0.2 m/s (the paper's, section 4.3) a post-cycling run that meets a bond near its strength
/// in the impact after the block drops off its first tooth breaks it or not with the state
/// the cycles left, and lands on another branch (30/2, seed 1: 12 % between the peaks after
/// 20 and 50 cycles, 2.5 times between the residuals); at half that rate the same pair agrees
/// within 0.4 % and 5 % (docs/cyclic-damage.md, "Post-cycling runs on one branch").
pub const SERIES_VELOCITY_M_S: f64 = 0.1;
/// The paper's cyclic amplitude (section 2: 50 % of the direct peak).
pub const PAPER_AMPLITUDE: f64 = 0.5;
/// The paper's cycle counts (Table 1).
pub const PAPER_CYCLES: [u32; 5] = [20, 50, 100, 200, 500];
/// The lab's count of the highest peak after cycling per case (angle, normal stress, N*):
/// the peak rises from the direct test's to N* cycles, then falls (section 3.2, Fig. 7a-c).
pub const LAB_PEAK_CYCLES: [(f64, f64, u32); 3] =
    [(15.0, 1.0, 20), (30.0, 2.0, 50), (45.0, 4.0, 200)];

#[derive(Args, Debug)]
pub struct PaperArgs {
    /// Direct cases only (no cyclic series).
    #[arg(long)]
    pub quick: bool,
    /// Print the results as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Cycle counts of the series, comma separated (default 20,50,100,200,500).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub cycles: Option<Vec<i64>>,
    /// Shear displacement of every test, in mm (default 10).
    #[arg(long = "max-disp-mm", allow_negative_numbers = true)]
    pub max_disp_mm: Option<f64>,
    /// Direct-test each case on this many packings (seeds S, S+1, ...; default 1) and
    /// compare their mean with Table 2's, itself a mean of five specimens. The cyclic
    /// series run on the first --cyclic-packings of them.
    #[arg(long, default_value_t = 1)]
    pub packings: u32,
    /// Run the cyclic series on this many of the packings (the first ones; default 1).
    #[arg(long = "cyclic-packings", default_value_t = 1)]
    pub cyclic_packings: u32,
    /// The cyclic protocol: --reversal smooth|instant, --amplitude-of specimen|lab.
    #[command(flatten)]
    pub protocol: CyclicProtocolArgs,
    /// Shear velocity of the cyclic series in m/s: its own direct test of each packing (the
    /// reference of A and of the trend), its cycles and its post-cycling runs (default 0.1,
    /// or the config's loading.shear_velocity_m_s if it sets one; Table 2's direct tests
    /// keep the job's velocity).
    #[arg(long = "series-velocity", allow_negative_numbers = true)]
    pub series_velocity: Option<f64>,
    /// Output directory (must be new or empty unless --force).
    #[arg(long, default_value = "runs/paper")]
    pub out: PathBuf,
    /// Replace the results in an existing non-empty --out directory.
    #[arg(long)]
    pub force: bool,
    /// Resolution (default coarse for this job: see docs/cli.md), seed, config, threads, cache.
    #[command(flatten)]
    pub specimen: SpecimenArgs,
}

/// Curve CSV of one run of the job.
pub(crate) struct RunFile {
    pub name: String,
    pub curve: Vec<u8>,
    /// Crack map (`figures::cracks_svg`): all of a direct test's cracks, a cyclic run's at
    /// the end of its cycles (as the paper's Figs. 11-13); empty: none written.
    pub cracks_svg: String,
}

fn case_params(base: &RunParams, c: &Case) -> RunParams {
    let mut p = *base;
    p.specimen.angle_deg = c.angle_deg;
    p.loading.normal_stress_pa = c.normal_stress_mpa * 1e6;
    p
}

fn status(error: &Option<rockjoint_run::TestFailure>) -> String {
    match error {
        None => "complete".into(),
        Some(e) => format!("failed: {e}"),
    }
}

/// What a case's cyclic series is.
#[derive(Clone, Copy)]
struct SeriesPlan<'a> {
    /// Cycle counts, ascending.
    cycles: &'a [u32],
    /// Whether this packing runs the series.
    run: bool,
    amplitude_of: AmplitudeOf,
    /// The series' shear velocity (m/s).
    velocity_m_s: f64,
}

/// What one packing of a case produced: its direct test (Table 2's), its files, the
/// particle count, and, where it ran the series, the series' direct test at the series'
/// velocity (the direct test itself when the velocities are the same).
struct CaseOutput {
    direct: DirectRow,
    file: RunFile,
    particles: u32,
    series_direct: Option<PackingRow>,
    series_file: Option<RunFile>,
}

/// A packing's row from its direct test's row.
fn packing_row(d: &DirectRow, seed: u64) -> PackingRow {
    PackingRow {
        angle_deg: d.angle_deg,
        normal_stress_mpa: d.normal_stress_mpa,
        seed,
        peak_mpa: d.peak_mpa,
        residual_mpa: d.residual_mpa,
        error_pct: d.error_pct,
        failure_mode: d.failure_mode.clone(),
        climbing_index: d.climbing_index,
        state_hash: d.state_hash.clone(),
        status: d.status.clone(),
    }
}

/// A direct test of a case on a copy of `pristine` at `p`: its row and its files. `prefix`
/// names the run (`direct`, or `series-direct` for the series' own).
fn direct_test(
    c: &Case,
    packing: u32,
    p: &RunParams,
    pristine: &rockjoint_run::specimen::Specimen,
    prefix: &str,
) -> anyhow::Result<(DirectRow, RunFile)> {
    let mut spec = pristine.clone();
    let started = Instant::now();
    let r = rockjoint_run::shear_test::direct::run_direct(&mut spec, p, &Serial, |_| {})?;
    let cost_s = started.elapsed().as_secs_f64();
    let max_dil = r
        .curve
        .iter()
        .map(|c| mm(c.normal_disp) * 1e-3)
        .fold(f64::NEG_INFINITY, f64::max);
    let (angle, lambda) = (p.specimen.angle_deg, p.specimen.wavelength_m);
    let mode = failure_mode::classify(max_dil, angle, lambda);
    let tally = spec.world.state.cracks;
    let name = match packing {
        0 => format!("{prefix}-{}deg-{}mpa", c.angle_deg, c.normal_stress_mpa),
        _ => format!(
            "{prefix}-{}deg-{}mpa-seed{}",
            c.angle_deg, c.normal_stress_mpa, p.specimen.seed
        ),
    };
    let direct = DirectRow {
        angle_deg: c.angle_deg,
        normal_stress_mpa: c.normal_stress_mpa,
        peak_mpa: r.peak_mpa,
        measured_mpa: c.measured_mpa,
        error_pct: 100.0 * (r.peak_mpa - c.measured_mpa) / c.measured_mpa,
        packings: 1,
        peak_sd_mpa: 0.0,
        peak_min_mpa: r.peak_mpa,
        peak_max_mpa: r.peak_mpa,
        residual_mpa: r.residual_mpa,
        failure_mode: mode.name().into(),
        paper_mode: c.paper_mode.name().into(),
        climbing_index: failure_mode::climbing_index(max_dil, angle, lambda),
        cracks_tensile: tally.tensile,
        cracks_shear: tally.shear,
        cracks_subordinate: tally.by_region[0],
        cracks_primary: tally.by_region[1],
        cracks_bulk: tally.by_region[2],
        state_hash: format!("{:016x}", r.state_hash),
        status: status(&r.error),
        cost_s,
        max_dilation_m: max_dil,
    };
    let title = format!(
        "direct shear, {} deg / {} MPa: cracks",
        c.angle_deg, c.normal_stress_mpa
    );
    let file = RunFile {
        name,
        curve: rockjoint_run::results::csv::curve_csv(&r.curve, p)?,
        cracks_svg: crate::figures::cracks_svg(&r.cracks, p, &title)?,
    };
    Ok((direct, file))
}

/// The direct run of a case on its `packing`-th packing, then (where `series.run`) its
/// cyclic series: at the series' velocity, with a direct test of its own at that velocity
/// when it differs from the job's.
#[allow(clippy::too_many_arguments)]
fn run_case<'s>(
    c: &Case,
    packing: u32,
    p: &RunParams,
    series_plan: SeriesPlan,
    cache: Option<&rockjoint_run::packing_cache::PackingCache>,
    scope: &rayon::ScopeFifo<'s>,
    sink: &'s Mutex<Vec<(usize, CyclicRow, RunFile)>>,
    done: &indicatif::ProgressBar,
) -> anyhow::Result<CaseOutput> {
    let pool1 = rockjoint_run::exec::Rayon::new(1)?;
    let pristine = build_specimen(p, &pool1, cache)?;
    let (direct, file) = direct_test(c, packing, p, &pristine, "direct")?;
    done.inc(direct_units(p));
    crate::progress::line(done, &direct_line(&direct, p.specimen.seed));
    let particles = pristine.assembly.particles;
    let mut out = CaseOutput {
        direct,
        file,
        particles,
        series_direct: None,
        series_file: None,
    };
    let usable =
        |d: &DirectRow| d.status == "complete" && d.peak_mpa.is_finite() && d.peak_mpa > 0.0;
    if !series_plan.run || !usable(&out.direct) {
        return Ok(out);
    }
    let mut ps = *p;
    ps.loading.shear_velocity_m_s = series_plan.velocity_m_s;
    let seed = p.specimen.seed;
    let series_direct = if ps.loading.shear_velocity_m_s == p.loading.shear_velocity_m_s {
        packing_row(&out.direct, seed)
    } else {
        let (d, f) = direct_test(c, packing, &ps, &pristine, "series-direct")?;
        done.inc(direct_units(&ps));
        out.direct.cost_s += d.cost_s;
        out.series_file = Some(f);
        packing_row(&d, seed)
    };
    let series_peak_mpa = series_direct.peak_mpa;
    let series_ok =
        series_direct.status == "complete" && series_peak_mpa.is_finite() && series_peak_mpa > 0.0;
    out.series_direct = Some(series_direct);
    if !series_ok {
        return Ok(out);
    }
    let p = &ps;
    let cycles = series_plan.cycles;
    // The cyclic chain on a fresh copy of the same specimen.
    let reference_mpa = match series_plan.amplitude_of {
        AmplitudeOf::Specimen => series_peak_mpa,
        AmplitudeOf::Lab => c.measured_mpa,
    };
    let spec_c = CyclicSpec {
        amplitude: PAPER_AMPLITUDE,
        direct_peak_pa: reference_mpa * 1e6,
        cycles: cycles[0],
        lower_bound: LowerBound::Zero,
    };
    let bar = done.clone();
    let (case, params, done) = (c.clone(), *p, done.clone());
    let on_result = move |k: usize, n: u32, result: &CyclicResult, cost: series::Cost| {
        let mut row = cyclic_row(&case, n, result, &params, reference_mpa);
        row.cost = cost;
        let (curve, cracks_svg) = match &result.run.error {
            // A failed chain: one report for each count it did not reach, no curve.
            Some(_) if result.cycles_completed() < n => (Vec::new(), String::new()),
            _ => {
                let title = format!(
                    "{} deg / {} MPa, A = {PAPER_AMPLITUDE}: cracks after {n} cycles",
                    case.angle_deg, case.normal_stress_mpa
                );
                (
                    rockjoint_run::results::csv::curve_csv(&result.run.curve, &params)
                        .unwrap_or_default(),
                    crate::figures::cracks_svg(&result.cracks_after_cycling(), &params, &title)
                        .unwrap_or_default(),
                )
            }
        };
        let file = RunFile {
            name: match packing {
                0 => format!(
                    "cyclic-{}deg-{}mpa-N{n}",
                    case.angle_deg, case.normal_stress_mpa
                ),
                _ => format!(
                    "cyclic-{}deg-{}mpa-N{n}-seed{}",
                    case.angle_deg, case.normal_stress_mpa, params.specimen.seed
                ),
            },
            curve,
            cracks_svg,
        };
        crate::progress::line(&done, &cyclic_line(&row));
        if let Ok(mut s) = sink.lock() {
            s.push((k, row, file));
        }
        done.inc(direct_units(&params));
    };
    let on_cycle = || bar.inc(1);
    series::grow_chain(pristine, p, &spec_c, cycles, scope, on_result, &on_cycle)?;
    Ok(out)
}

/// Progress in work units: a cycle is one, a direct test (and a post-cycling run, which
/// shears as far) this many per mm of shear displacement at [`UNITS_VELOCITY_M_S`].
/// Measured on the paper job at coarse resolution (docs/performance.md, 2026-12-15):
/// 0.416 s of one thread a cycle, 24.3 s a direct test to 10 mm; so the bar's estimate of
/// the time left holds while the long chains of cycles run.
const UNITS_PER_MM: f64 = 5.8;
/// The shear velocity [`UNITS_PER_MM`] was measured at (m/s; a test's steps scale with
/// its distance over its velocity).
const UNITS_VELOCITY_M_S: f64 = 0.2;

/// The work units of a direct test (or post-cycling run) to `max_disp_m`.
fn direct_units(p: &RunParams) -> u64 {
    let slowdown = UNITS_VELOCITY_M_S / p.loading.shear_velocity_m_s;
    ((p.loading.max_disp_m * 1e3 * UNITS_PER_MM * slowdown).round() as u64).max(1)
}

/// `  (failed)` after a row or line of a run that did not complete, else nothing.
pub(super) fn failed_mark(status: &str) -> &'static str {
    if status == "complete" {
        ""
    } else {
        "  (failed)"
    }
}

/// A finished direct test, as a line above the progress bar (shown in a terminal only).
fn direct_line(d: &DirectRow, seed: u64) -> String {
    format!(
        "direct {} deg / {} MPa, seed {seed}: peak {:.3} MPa, measured {:.3} ({:+.1} %), {}{}",
        d.angle_deg,
        d.normal_stress_mpa,
        d.peak_mpa,
        d.measured_mpa,
        d.error_pct,
        d.failure_mode,
        failed_mark(&d.status)
    )
}

/// A finished post-cycling run, as a line above the progress bar.
fn cyclic_line(r: &CyclicRow) -> String {
    format!(
        "cyclic {} deg / {} MPa, N = {}: peak after cycling {:.3} MPa, residual {:.3} MPa{}",
        r.angle_deg,
        r.normal_stress_mpa,
        r.cycles,
        r.peak_mpa,
        r.residual_mpa,
        failed_mark(&r.status)
    )
}

/// Most packings `--packings` takes.
pub const MAX_PACKINGS: u32 = 20;

/// A case's row over its packings (`rows`: the first packing first): the mean peak and its
/// error, spread, and the failure mode of the mean largest dilation. One packing: its row.
fn over_packings(rows: &[DirectRow], c: &Case, base: &RunParams) -> DirectRow {
    let mut row = rows[0].clone();
    let n = rows.len();
    if n < 2 {
        return row;
    }
    let peaks: Vec<f64> = rows.iter().map(|r| r.peak_mpa).collect();
    let mean = peaks.iter().sum::<f64>() / n as f64;
    let var = peaks.iter().map(|p| (p - mean) * (p - mean)).sum::<f64>() / (n - 1) as f64;
    let dilation = rows.iter().map(|r| r.max_dilation_m).sum::<f64>() / n as f64;
    let (angle, lambda) = (c.angle_deg, base.specimen.wavelength_m);
    row.peak_mpa = mean;
    row.error_pct = 100.0 * (mean - c.measured_mpa) / c.measured_mpa;
    row.packings = n;
    row.peak_sd_mpa = var.sqrt();
    row.peak_min_mpa = peaks.iter().copied().fold(f64::INFINITY, f64::min);
    row.peak_max_mpa = peaks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    row.failure_mode = failure_mode::classify(dilation, angle, lambda)
        .name()
        .into();
    row.climbing_index = failure_mode::climbing_index(dilation, angle, lambda);
    row.cost_s = rows.iter().map(|r| r.cost_s).sum();
    row.max_dilation_m = dilation;
    if let Some(failed) = rows.iter().find(|r| r.status != "complete") {
        row.status = failed.status.clone();
    }
    row
}

fn cyclic_row(c: &Case, n: u32, r: &CyclicResult, p: &RunParams, reference_mpa: f64) -> CyclicRow {
    let last = r.run.curve.last();
    let after = r.cycles.last();
    let cycling = r.cracks_after_cycling();
    let count = |f: &dyn Fn(&CrackEvent) -> bool| cycling.iter().filter(|e| f(e)).count() as u64;
    let by_region = r.cycling_cracks_by_region();
    let monotonic_dilation = r
        .run
        .curve
        .iter()
        .skip_while(|c| c.step <= after.map_or(0, |a| a.step))
        .map(|c| mm(c.normal_disp))
        .fold(f64::NEG_INFINITY, f64::max);
    CyclicRow {
        angle_deg: c.angle_deg,
        normal_stress_mpa: c.normal_stress_mpa,
        seed: p.specimen.seed,
        amplitude: PAPER_AMPLITUDE,
        reference_peak_mpa: reference_mpa,
        cycles: n,
        peak_mpa: r.run.peak_mpa,
        residual_mpa: r.run.residual_mpa,
        cracks_tensile: last.map_or(0, |l| l.cracks_tensile),
        cracks_shear: last.map_or(0, |l| l.cracks_shear),
        cycling_cracks: after.map_or(0, |a| a.cracks_tensile + a.cracks_shear),
        cycling_tensile: count(&|e| e.kind == BreakKind::Tensile),
        cycling_shear: count(&|e| e.kind == BreakKind::Shear),
        cycling_subordinate: by_region.map_or(0, |r| r[Region::Subordinate as usize]),
        cycling_primary: by_region.map_or(0, |r| r[Region::Primary as usize]),
        dilation_after_cycling_mm: after.map_or(0.0, |a| mm(a.normal_disp)),
        max_dilation_mm: monotonic_dilation,
        state_hash: format!("{:016x}", r.run.state_hash),
        status: status(&r.run.error),
        cost: series::Cost::default(),
    }
}

/// The series' shear velocity (m/s): `--series-velocity`; else the config's
/// `loading.shear_velocity_m_s` if it sets one (the whole job at one rate); else
/// [`SERIES_VELOCITY_M_S`]. Checked by the parameters' own range.
fn series_velocity(
    args: &PaperArgs,
    sa: &SpecimenArgs,
    base: &RunParams,
) -> Result<f64, InputError> {
    let config_sets = sa
        .config
        .as_deref()
        .is_some_and(|c| rockjoint_run::config::sets(c, "loading", "shear_velocity_m_s"));
    let v = match (args.series_velocity, config_sets) {
        (Some(v), _) => v,
        (None, true) => base.loading.shear_velocity_m_s,
        (None, false) => SERIES_VELOCITY_M_S,
    };
    let mut p = *base;
    p.loading.shear_velocity_m_s = v;
    p.validate()
        .map_err(|e| InputError(format!("--series-velocity: {e}")))?;
    Ok(v)
}

/// The `paper` subcommand.
pub fn run(args: &PaperArgs) -> anyhow::Result<()> {
    let mut sa = args.specimen.clone();
    if sa.angle.is_some() || sa.normal_stress.is_some() {
        return Err(InputError(
            "--angle / --normal-stress: not options of `paper` (it runs the cases of Table 2)"
                .into(),
        )
        .into());
    }
    // The job's resolution is coarse unless asked for: by --resolution, or by a config
    // file that sets specimen.radius_factor itself (not one that only tweaks a material
    // parameter, whose other defaults include the medium radius factor).
    let config_sets_resolution = sa
        .config
        .as_deref()
        .is_some_and(|c| rockjoint_run::config::sets(c, "specimen", "radius_factor"));
    if sa.resolution.is_none() && !config_sets_resolution {
        sa.resolution = Some("coarse".into());
    }
    let (mut base, resolution) = sa.params()?;
    crate::args::set_max_disp(&mut base, args.max_disp_mm)?;
    // The job's cycles skip settled loops unless asked otherwise (--cycle-jump, or the
    // config's loading.cycle_jump): measured against every cycle simulated in
    // docs/cyclic-damage.md ("The cycle jump in the paper job").
    let config_sets_jump = sa
        .config
        .as_deref()
        .is_some_and(|c| rockjoint_run::config::sets(c, "loading", "cycle_jump"));
    if !config_sets_jump {
        base.loading.cycle_jump = rockjoint_core::params::CycleJump::Auto;
    }
    args.protocol.apply(&mut base);
    base.validate().map_err(|e| InputError(e.to_string()))?;
    let series_velocity_m_s = series_velocity(args, &sa, &base)?;
    let mut cycles: Vec<u32> = match &args.cycles {
        None => PAPER_CYCLES.to_vec(),
        Some(list) => list
            .iter()
            .map(|&n| {
                u32::try_from(n).ok().filter(|&n| n > 0).ok_or_else(|| {
                    InputError(format!(
                        "--cycles: each count must be a whole number > 0, got {n}"
                    ))
                })
            })
            .collect::<Result<_, _>>()?,
    };
    cycles.sort_unstable();
    cycles.dedup();
    if cycles.is_empty() {
        return Err(InputError("--cycles: give at least one count".into()).into());
    }
    if !(1..=MAX_PACKINGS).contains(&args.packings) {
        return Err(InputError(format!(
            "--packings: must be in 1..={MAX_PACKINGS}, got {}",
            args.packings
        ))
        .into());
    }
    if !(1..=args.packings).contains(&args.cyclic_packings) {
        return Err(InputError(format!(
            "--cyclic-packings: must be in 1..={} (--packings), got {}",
            args.packings, args.cyclic_packings
        ))
        .into());
    }
    let out = OutputDir::check(&args.out, args.force)?;
    let cases = table2_cases();
    let threads = sa.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| anyhow::anyhow!("thread pool: {e}"))?;
    let started = Instant::now();
    let packings = args.packings;
    // In work units (UNITS_PER_MM): every direct test, and per case its longest chain of
    // cycles and a post-cycling run per count.
    let d = direct_units(&base);
    let mut at_series_velocity = base;
    at_series_velocity.loading.shear_velocity_m_s = series_velocity_m_s;
    let ds = direct_units(&at_series_velocity);
    let own_direct = match series_velocity_m_s == base.loading.shear_velocity_m_s {
        true => 0,
        false => ds,
    };
    let series = match args.quick {
        true => 0,
        false => own_direct + cycles.len() as u64 * ds + u64::from(cycles[cycles.len() - 1]),
    };
    let total =
        cases.len() as u64 * (u64::from(packings) * d + series * u64::from(args.cyclic_packings));
    let bar = crate::progress::progress_bar(total, "units of work");
    bar.set_message("paper job");
    let cache = sa.cache();
    let sink = Mutex::new(Vec::new());
    type CaseResult = ((usize, u32), anyhow::Result<CaseOutput>);
    let results: Mutex<Vec<CaseResult>> = Mutex::new(Vec::new());
    pool.scope_fifo(|s| {
        // The first packings (with their long series) first, the others after.
        for k in 0..packings {
            for (i, c) in cases.iter().enumerate() {
                let (sink, results, bar, cache, cycles) = (&sink, &results, &bar, &cache, &cycles);
                let mut p = case_params(&base, c);
                p.specimen.seed = base.specimen.seed.wrapping_add(k as u64);
                let plan = SeriesPlan {
                    cycles,
                    run: !args.quick && k < args.cyclic_packings,
                    amplitude_of: args.protocol.amplitude_of(),
                    velocity_m_s: series_velocity_m_s,
                };
                s.spawn_fifo(move |s| {
                    let r = run_case(c, k, &p, plan, cache.as_ref(), s, sink, bar);
                    if let Ok(mut v) = results.lock() {
                        v.push(((i, k), r));
                    }
                });
            }
        }
    });
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let mut results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker panicked"))?;
    results.sort_by_key(|r| r.0);
    let mut by_case: Vec<Vec<DirectRow>> = vec![Vec::new(); cases.len()];
    let mut files = Vec::new();
    let mut particles = 0;
    let mut direct_packings = Vec::new();
    let mut series_direct = Vec::new();
    for ((i, k), r) in results {
        let out = r?;
        direct_packings.push(packing_row(
            &out.direct,
            base.specimen.seed.wrapping_add(k as u64),
        ));
        by_case[i].push(out.direct);
        files.push(out.file);
        files.extend(out.series_file);
        series_direct.extend(out.series_direct);
        particles = out.particles;
    }
    let direct: Vec<DirectRow> = by_case
        .iter()
        .zip(&cases)
        .map(|(rows, c)| over_packings(rows, c, &base))
        .collect();
    let mut cyclic_rows = sink
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker panicked"))?;
    // Order by case (table order), then cycle count: independent of the schedule.
    let case_index = |r: &CyclicRow| {
        cases
            .iter()
            .position(|c| c.angle_deg == r.angle_deg && c.normal_stress_mpa == r.normal_stress_mpa)
            .unwrap_or(usize::MAX)
    };
    cyclic_rows.sort_by_key(|(_, r, _)| (case_index(r), r.cycles, r.seed));
    let mut cyclic = Vec::new();
    for (_, row, file) in cyclic_rows {
        cyclic.push(row);
        if !file.curve.is_empty() {
            files.push(file);
        }
    }
    let cost = JobCost {
        direct_s: direct.iter().map(|d| d.cost_s).sum(),
        // fold from +0: an empty f64 sum is -0, printed "-0" by --quick.
        cycling_s: cyclic.iter().fold(0.0, |s, c| s + c.cost.cycling_s),
        monotonic_after_cycling_s: cyclic.iter().fold(0.0, |s, c| s + c.cost.monotonic_s),
        wall_s: elapsed,
    };
    let mut report = Report {
        resolution,
        reversal: base.loading.reversal.name().into(),
        amplitude_of: args.protocol.amplitude_of().name().into(),
        series_velocity_m_s,
        particles,
        direct,
        direct_packings,
        series_direct,
        cyclic_means: report::cyclic_means(&cyclic),
        cyclic,
        lab_trend: Vec::new(),
        rom: None,
        elapsed_s: elapsed,
        cost,
    };
    report.lab_trend = surrogate::lab_trends(&report);
    let runs_csv = surrogate::runs_table(&report)?;
    // A ROM needs the cycles' effect on the strength: no series, no ROM. A fit that fails
    // must not cost the simulations' results: they are written all the same.
    let rom = match report.cyclic.is_empty() {
        true => None,
        false => surrogate::fit_rom(&runs_csv)
            .map_err(|e| eprintln!("warning: no ROM from the job's runs (runs.csv): {e}"))
            .ok(),
    };
    report.rom = rom.as_ref().map(|(_, summary)| summary.clone());
    let rom_json = rom
        .map(|(fitted, _)| serde_json::to_string_pretty(&fitted.saved))
        .transpose()?;
    output::write(&out, &report, &files, &runs_csv, rom_json.as_deref())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        output::print_tables(&report);
        println!("results in {}", out.path().display());
    }
    Ok(())
}
