//! Direct and cyclic shear tests from keyword options, as `rockjoint shear` and
//! `rockjoint cyclic` run them: the same specimen, protocol and summary, so the same state
//! hash. Results come back in the CLI's file formats (summary JSON, curve / cycles / cracks
//! CSV); nothing is written to disk.

use crate::error;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use rockjoint_core::params::{Reversal, RunParams};
use rockjoint_core::protocol::cyclic::{CyclicSpec, LowerBound};
use rockjoint_run::exec::Rayon;
use rockjoint_run::options::{Field, OptionError, SpecimenOptions};
use rockjoint_run::packing_cache::PackingCache;
use rockjoint_run::results::csv::{cracks_csv, curve_csv, cycles_csv, cyclic_curve_csv};
use rockjoint_run::results::summary::{summary, CyclicSummary};
use rockjoint_run::results::ShearResult;
use rockjoint_run::shear_test::cyclic::run_cyclic;
use rockjoint_run::shear_test::direct::run_direct;
use rockjoint_run::shear_test::CyclicResult;
use rockjoint_run::specimen::{build_specimen, Specimen};
use std::sync::Mutex;
use std::time::Instant;

/// The keyword that sets each option, to name it in an error.
fn keyword(field: Field) -> &'static str {
    match field {
        Field::Angle => "angle_deg",
        Field::NormalStress => "normal_stress_mpa",
        Field::Resolution => "resolution",
        // Not keywords (yet): set in the config's [specimen] section.
        Field::Band => "config: specimen.band_radius_factor",
        Field::BandMargin => "config: specimen.band_margin_m",
        Field::Threads => "threads",
        Field::Effects => "effects",
        Field::MaxDisp => "max_disp_mm",
        Field::Config => "config",
    }
}

fn option_error(e: OptionError) -> PyErr {
    match e.field {
        Field::Config => error(e.reason),
        f => error(format!("{}: {}", keyword(f), e.reason)),
    }
}

/// The options every test takes, as the Python layer passes them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Options {
    specimen: SpecimenOptions,
    /// A configuration given as JSON (a dict in Python, sections as in the TOML files).
    config_json: Option<String>,
    /// Where packings are cached; `None` for the default, `Some("")` for no cache.
    cache_dir: Option<String>,
}

impl Options {
    /// The run parameters, the resolution's name and the packing cache.
    pub(crate) fn resolve(&self) -> PyResult<(RunParams, String, Option<PackingCache>)> {
        let (p, name) = match &self.config_json {
            Some(json) => {
                if self.specimen.config.is_some() {
                    return Err(error(
                        "config: give a file (str) or a dict of parameters, not both",
                    ));
                }
                // Over the resolution's set, as a file is.
                let set = match &self.specimen.resolution {
                    Some(r) => {
                        rockjoint_run::options::resolution_base(r)
                            .map_err(option_error)?
                            .0
                    }
                    None => RunParams::default(),
                };
                let base = rockjoint_run::config::parse_json_over(json, &set)
                    .map_err(|e| error(format!("config: {e}")))?;
                self.specimen.over(base, true)
            }
            None => self.specimen.params(),
        }
        .map_err(option_error)?;
        let cache = match self.cache_dir.as_deref() {
            None => Some(PackingCache::new(PackingCache::default_dir())),
            Some("") => None,
            Some(dir) => Some(PackingCache::new(dir.into())),
        };
        Ok((p, name, cache))
    }
}

/// Calls a Python progress callback `(stage, done, total)`, at most once per percent; the
/// first exception it raises is kept to be raised when the run ends (the callback is not
/// called again). Shared with the worker pool, hence the locks.
pub(crate) struct Progress {
    callback: Option<Py<PyAny>>,
    last: Mutex<(String, i64)>,
    raised: Mutex<Option<PyErr>>,
}

impl Progress {
    pub(crate) fn new(callback: Option<Py<PyAny>>) -> Self {
        Progress {
            callback,
            last: Mutex::new((String::new(), -1)),
            raised: Mutex::new(None),
        }
    }

    pub(crate) fn report(&self, stage: &str, done: f64, total: f64) {
        let Some(cb) = &self.callback else { return };
        let percent = if total > 0.0 {
            (100.0 * done / total).floor() as i64
        } else {
            0
        };
        {
            let mut last = self.last.lock().unwrap_or_else(|p| p.into_inner());
            if last.0 == stage && last.1 == percent {
                return;
            }
            *last = (stage.to_string(), percent);
        }
        if self.raised.lock().map_or(true, |r| r.is_some()) {
            return;
        }
        Python::attach(|py| {
            if let Err(e) = cb.call1(py, (stage, done, total)) {
                if let Ok(mut r) = self.raised.lock() {
                    *r = Some(e);
                }
            }
        });
    }

    pub(crate) fn finish(self) -> PyResult<()> {
        match self.raised.into_inner() {
            Ok(Some(e)) => Err(e),
            _ => Ok(()),
        }
    }
}

pub(crate) fn executor(options: &Options) -> PyResult<Rayon> {
    Rayon::new(options.specimen.threads.unwrap_or(0))
        .map_err(|e| error(format!("threads: cannot start the worker threads: {e}")))
}

pub(crate) fn specimen(
    p: &RunParams,
    exec: &Rayon,
    cache: Option<&PackingCache>,
) -> PyResult<Specimen> {
    build_specimen(p, exec, cache).map_err(|e| error(format!("{e:#}")))
}

/// What a test returns to Python: the summary (JSON), the curve, cycles (cyclic only) and
/// cracks (CSV bytes), and the failure when the simulation failed (its partial results
/// are the rest).
pub(crate) type Outcome = (
    String,
    Py<PyBytes>,
    Option<Py<PyBytes>>,
    Py<PyBytes>,
    Option<String>,
);

pub(crate) struct Files {
    summary: String,
    curve: Vec<u8>,
    cycles: Option<Vec<u8>>,
    cracks: Vec<u8>,
    failure: Option<String>,
}

impl Files {
    pub(crate) fn into_py(self, py: Python<'_>) -> Outcome {
        (
            self.summary,
            PyBytes::new(py, &self.curve).unbind(),
            self.cycles.map(|c| PyBytes::new(py, &c).unbind()),
            PyBytes::new(py, &self.cracks).unbind(),
            self.failure,
        )
    }
}

fn csv_error(e: rockjoint_run::RunError) -> PyErr {
    error(format!("{e:#}"))
}

fn json(s: &rockjoint_run::results::summary::Summary) -> PyResult<String> {
    serde_json::to_string_pretty(s).map_err(|e| error(format!("summary: {e}")))
}

/// A CNL direct shear test (`rockjoint shear`).
fn run_shear(options: &Options, progress: &Progress) -> PyResult<Files> {
    let (p, resolution, cache) = options.resolve()?;
    let exec = executor(options)?;
    let started = Instant::now();
    let total_mm = p.loading.max_disp_m * 1e3;
    exec.install(|| {
        let mut spec = specimen(&p, &exec, cache.as_ref())?;
        let result = run_direct(&mut spec, &p, &exec, |d| {
            progress.report("shearing", d.max(0.0), total_mm)
        })
        .map_err(|e| error(e.to_string()))?;
        direct_files(&spec, &p, resolution, exec.threads(), &result, started)
    })
}

/// The files of a direct test on `spec` that produced `result`.
pub(crate) fn direct_files(
    spec: &Specimen,
    p: &RunParams,
    resolution: String,
    threads: usize,
    result: &ShearResult,
    started: Instant,
) -> PyResult<Files> {
    let s = summary(
        spec,
        p,
        resolution,
        threads,
        result,
        started.elapsed().as_secs_f64(),
    );
    Ok(Files {
        summary: json(&s)?,
        curve: curve_csv(&result.curve, p).map_err(csv_error)?,
        cycles: None,
        cracks: cracks_csv(&result.cracks).map_err(csv_error)?,
        failure: result.error.map(|e| e.to_string()),
    })
}

/// The cyclic protocol's options.
#[derive(Clone, Debug)]
pub(crate) struct Cyclic {
    pub(crate) amplitude: f64,
    pub(crate) cycles: i64,
    pub(crate) lower_bound: String,
    pub(crate) reversal: Option<String>,
    pub(crate) peak_mpa: Option<f64>,
}

impl Cyclic {
    /// Checks the options (as `rockjoint cyclic` does) against a direct peak.
    pub(crate) fn spec(&self, peak_mpa: f64) -> PyResult<CyclicSpec> {
        let a = self.amplitude;
        if !(a.is_finite() && a > 0.0 && a < 1.0) {
            return Err(error(format!(
                "amplitude: must be a fraction in (0, 1) of the direct peak, got {a}"
            )));
        }
        let n = self.cycles;
        let cycles = u32::try_from(n)
            .map_err(|_| error(format!("cycles: must be a whole number >= 0, got {n}")))?;
        let lower_bound = match self.lower_bound.as_str() {
            "zero" => LowerBound::Zero,
            "reverse" => LowerBound::Reverse,
            other => {
                return Err(error(format!(
                    "lower_bound: expected `zero` or `reverse`, got `{other}`"
                )))
            }
        };
        let spec = CyclicSpec {
            amplitude: a,
            direct_peak_pa: peak_mpa * 1e6,
            cycles,
            lower_bound,
        };
        spec.validate()
            .map_err(|e| error(format!("peak_mpa / amplitude: {e}")))?;
        Ok(spec)
    }

    pub(crate) fn apply_reversal(&self, p: &mut RunParams) -> PyResult<()> {
        match self.reversal.as_deref() {
            None => {}
            Some("smooth") => p.loading.reversal = Reversal::Smooth,
            Some("instant") => p.loading.reversal = Reversal::Instant,
            Some(other) => {
                return Err(error(format!(
                    "reversal: expected `smooth` or `instant`, got `{other}`"
                )))
            }
        }
        Ok(())
    }
}

/// The direct peak (MPa) of the specimen of `p`: a direct run of it, as `rockjoint cyclic`
/// measures the peak its amplitude is a fraction of.
pub(crate) fn measure_peak(
    p: &RunParams,
    exec: &Rayon,
    cache: Option<&PackingCache>,
    progress: &Progress,
) -> PyResult<f64> {
    let total_mm = p.loading.max_disp_m * 1e3;
    let mut direct = specimen(p, exec, cache)?;
    let r = run_direct(&mut direct, p, exec, |d| {
        progress.report("direct peak", d.max(0.0), total_mm)
    })
    .map_err(|e| error(e.to_string()))?;
    match r.error {
        Some(e) => Err(error(format!("the direct run for the peak strength {e}"))),
        None => Ok(r.peak_mpa),
    }
}

/// A CNL pre-peak cyclic shear test (`rockjoint cyclic`): without `peak_mpa`, a direct run
/// of the same specimen measures the peak the amplitude is a fraction of.
fn run_cyclic_test(options: &Options, cyclic: &Cyclic, progress: &Progress) -> PyResult<Files> {
    let (mut p, resolution, cache) = options.resolve()?;
    cyclic.apply_reversal(&mut p)?;
    // Every option is checked before any work: a placeholder peak when it is measured.
    let mut spec = cyclic.spec(cyclic.peak_mpa.unwrap_or(1.0))?;
    let exec = executor(options)?;
    let started = Instant::now();
    let total_mm = p.loading.max_disp_m * 1e3;
    exec.install(|| {
        let peak_source = match cyclic.peak_mpa {
            Some(_) => "--peak-mpa",
            None => {
                spec = cyclic.spec(measure_peak(&p, &exec, cache.as_ref(), progress)?)?;
                "direct run"
            }
        };
        let mut specimen = specimen(&p, &exec, cache.as_ref())?;
        let cycles_total = f64::from(spec.cycles);
        let result = run_cyclic(&mut specimen, &p, &spec, &exec, |n, d| {
            if n < spec.cycles {
                progress.report("cycling", f64::from(n), cycles_total)
            } else {
                progress.report("after cycling", d.max(0.0), total_mm)
            }
        })
        .map_err(|e| error(e.to_string()))?;
        let run = (&spec, peak_source);
        cyclic_files(
            &specimen,
            &p,
            resolution,
            exec.threads(),
            run,
            &result,
            started,
        )
    })
}

/// The files of a cyclic test of `spec` (the peak from `peak_source`) on `specimen`.
pub(crate) fn cyclic_files(
    specimen: &Specimen,
    p: &RunParams,
    resolution: String,
    threads: usize,
    (spec, peak_source): (&CyclicSpec, &str),
    result: &CyclicResult,
    started: Instant,
) -> PyResult<Files> {
    let elapsed = started.elapsed().as_secs_f64();
    let mut s = summary(specimen, p, resolution, threads, &result.run, elapsed);
    s.cyclic = Some(CyclicSummary::new(spec, p, peak_source, result));
    Ok(Files {
        summary: json(&s)?,
        curve: cyclic_curve_csv(&result.run.curve, &result.stages, p).map_err(csv_error)?,
        cycles: Some(cycles_csv(&result.cycles, p).map_err(csv_error)?),
        cracks: cracks_csv(&result.run.cracks).map_err(csv_error)?,
        failure: result.run.error.map(|e| e.to_string()),
    })
}

/// Reads one option of a dict; `None` when absent or None.
fn get<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    d: &Bound<'py, PyDict>,
    key: &str,
) -> PyResult<Option<T>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => v
            .extract::<T>()
            .map(Some)
            .map_err(|e| error(format!("{key}: {}", Into::<PyErr>::into(e)))),
        _ => Ok(None),
    }
}

/// Refuses a key of `d` outside `known` (a typo never falls back to a default).
fn refuse_unknown(d: &Bound<'_, PyDict>, known: &[&str]) -> PyResult<()> {
    for key in d.keys() {
        let key: String = key.extract()?;
        if !known.contains(&key.as_str()) {
            return Err(error(format!(
                "unknown option `{key}` (known: {})",
                known.join(", ")
            )));
        }
    }
    Ok(())
}

const SPECIMEN_KEYS: [&str; 10] = [
    "angle_deg",
    "normal_stress_mpa",
    "resolution",
    "seed",
    "config_file",
    "config_json",
    "effects",
    "max_disp_mm",
    "threads",
    "cache_dir",
];

impl Options {
    /// The options of a dict with the [`SPECIMEN_KEYS`].
    pub(crate) fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Options> {
        refuse_unknown(d, &SPECIMEN_KEYS)?;
        Ok(Options {
            specimen: SpecimenOptions {
                angle_deg: get(d, "angle_deg")?,
                normal_stress_mpa: get(d, "normal_stress_mpa")?,
                resolution: get(d, "resolution")?,
                band: None,
                band_margin_mm: None,
                seed: get(d, "seed")?,
                config: get::<String>(d, "config_file")?.map(Into::into),
                effects: get(d, "effects")?,
                max_disp_mm: get(d, "max_disp_mm")?,
                threads: get(d, "threads")?,
            },
            config_json: get(d, "config_json")?,
            cache_dir: get(d, "cache_dir")?,
        })
    }
}

impl Cyclic {
    /// The cyclic protocol of a dict: `amplitude` and `cycles` (required), `lower_bound`,
    /// `reversal`, `peak_mpa`.
    pub(crate) fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Cyclic> {
        refuse_unknown(
            d,
            &["amplitude", "cycles", "lower_bound", "reversal", "peak_mpa"],
        )?;
        Ok(Cyclic {
            amplitude: get(d, "amplitude")?
                .ok_or_else(|| error("amplitude: required (a fraction in (0, 1))"))?,
            cycles: get(d, "cycles")?
                .ok_or_else(|| error("cycles: required (a whole number >= 0)"))?,
            lower_bound: get(d, "lower_bound")?.unwrap_or_else(|| "zero".into()),
            reversal: get(d, "reversal")?,
            peak_mpa: get(d, "peak_mpa")?,
        })
    }
}

/// Runs a direct shear test with the options of `options` (keys: [`SPECIMEN_KEYS`]);
/// returns (summary JSON, curve CSV, None, cracks CSV, failure).
#[pyfunction]
#[pyo3(signature = (options, progress=None))]
pub fn shear(
    py: Python<'_>,
    options: &Bound<'_, PyDict>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Outcome> {
    let o = Options::from_dict(options)?;
    let files = py.detach(|| {
        let progress = Progress::new(progress);
        let files = run_shear(&o, &progress);
        progress.finish()?;
        files
    })?;
    Ok(files.into_py(py))
}

/// Runs a cyclic shear test (`protocol`: amplitude, cycles, lower_bound, reversal,
/// peak_mpa); returns (summary JSON, curve CSV, cycles CSV, cracks CSV, failure).
#[pyfunction]
#[pyo3(signature = (options, protocol, progress=None))]
pub fn cyclic(
    py: Python<'_>,
    options: &Bound<'_, PyDict>,
    protocol: &Bound<'_, PyDict>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Outcome> {
    let o = Options::from_dict(options)?;
    let c = Cyclic::from_dict(protocol)?;
    let files = py.detach(|| {
        let progress = Progress::new(progress);
        let files = run_cyclic_test(&o, &c, &progress);
        progress.finish()?;
        files
    })?;
    Ok(files.into_py(py))
}
