//! A direct or pre-peak cyclic shear test (CNL, paper sections 4.3-4.4) driven from C,
//! event by event, so that a host loop can interleave its own I/O.
//!
//! ```c
//! rj_test *t = NULL;
//! if (rj_test_new_direct(toml, strlen(toml), 1, &t) != RJ_STATUS_OK) { /* rj_last_error */ }
//! rj_event ev;
//! do {
//!     if (rj_test_advance(t, &ev) != RJ_STATUS_OK) break;
//!     /* RJ_EVENT_KIND_POINT: a curve row every loading.record_interval_m; log it ... */
//! } while (ev.kind != RJ_EVENT_KIND_FINISHED);
//! uint64_t hash; rj_test_state_hash(t, &hash);
//! rj_test_free(t);
//! ```
//!
//! A cyclic test ([`rj_test_new_cyclic`]) also reports each cycle (`RJ_EVENT_KIND_CYCLE`)
//! and the end of cycling (`RJ_EVENT_KIND_CYCLING_DONE`). Either kind saves to and loads
//! from a caller's buffer ([`crate::checkpoint`]).

use crate::args::{input, out, text};
use crate::error::{guard, rj_status, Failure};
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::cyclic::{CycleRecord, CyclicSpec, LowerBound};
use rockjoint_core::protocol::direct::CurvePoint;
use rockjoint_core::protocol::observe::{mm, stress_pa};
use rockjoint_run::exec::Rayon;
use rockjoint_run::shear_test::{ShearTest, TestEvent};
use rockjoint_run::specimen::{build_specimen, Specimen};
use rockjoint_run::TestFailure;
use std::ffi::c_char;

/// Resolutions of docs/design.md (`specimen.radius_factor` of each).
pub const RJ_RESOLUTION_COARSE: u32 = 0;
pub const RJ_RESOLUTION_MEDIUM: u32 = 1;
pub const RJ_RESOLUTION_PAPER: u32 = 2;

/// Most worker threads a test may ask for (a typo like 100000 would otherwise spawn them).
pub const RJ_MAX_THREADS: u32 = 1024;

/// Lower bounds of the cycles ([`rj_cyclic_spec::lower_bound`]).
/// Unload to zero shear stress (the paper's scheme).
pub const RJ_LOWER_BOUND_ZERO: u32 = 0;
/// Unload to -A x peak (fully reversed cycles).
pub const RJ_LOWER_BOUND_REVERSE: u32 = 1;

/// What the cyclic stage of [`rj_test_new_cyclic`] does.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_cyclic_spec {
    /// Amplitude `A`, a fraction of the direct peak strength in (0, 1) (paper: 0.5).
    pub amplitude: f64,
    /// Direct peak strength of this specimen (MPa), > 0: from a direct test of the same
    /// configuration, or measured.
    pub direct_peak_mpa: f64,
    /// Number of cycles `N` (paper: 20 to 500).
    pub cycles: u32,
    /// `RJ_LOWER_BOUND_ZERO` or `RJ_LOWER_BOUND_REVERSE`.
    pub lower_bound: u32,
}

/// What [`rj_test_advance`] stopped for.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum rj_event_kind {
    /// Consolidation under the normal load finished; shearing begins.
    Consolidated = 0,
    /// A curve row (`loading.record_interval_m` of shear since the last).
    Point = 1,
    /// A cycle ended (cyclic tests).
    Cycle = 2,
    /// The N cycles are done; monotonic shear begins (cyclic tests; the point to save a
    /// checkpoint to grow the series from).
    CyclingDone = 3,
    /// The test reached `loading.max_disp_m`.
    Finished = 4,
}

/// Observables at an event (units in the names).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_point {
    pub step: u64,
    pub shear_disp_mm: f64,
    /// Mean over the interval since the last row (0 outside `RJ_EVENT_KIND_POINT`).
    pub shear_stress_mpa: f64,
    /// Dilation, upward positive.
    pub normal_disp_mm: f64,
    /// Mean normal stress over the interval (0 outside `RJ_EVENT_KIND_POINT`).
    pub normal_stress_mpa: f64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
}

/// One completed cycle (the columns of `cycles.csv`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_cycle {
    /// 1-based.
    pub cycle: u32,
    /// Step at which it ended.
    pub step: u64,
    pub disp_min_mm: f64,
    pub disp_max_mm: f64,
    pub normal_disp_mm: f64,
    /// Largest and smallest (smoothed) shear stress of the cycle.
    pub stress_max_mpa: f64,
    pub stress_min_mpa: f64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    /// Frictional work dissipated at the smooth joint's contacts during the cycle (J, for
    /// the specimen's thickness).
    pub joint_work_j: f64,
}

/// An event of [`rj_test_advance`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rj_event {
    pub kind: rj_event_kind,
    /// The curve row for `RJ_EVENT_KIND_POINT`; otherwise the step and crack counts now.
    pub point: rj_point,
    /// A `RJ_EVENT_KIND_POINT` of the monotonic stage after cycling.
    pub monotonic: bool,
    /// The cycle for `RJ_EVENT_KIND_CYCLE` (zeros otherwise).
    pub cycle: rj_cycle,
}

/// An opaque shear test (direct or cyclic): specimen, protocol, what it produced, worker
/// pool.
pub struct rj_test {
    pub(crate) specimen: Specimen,
    pub(crate) params: RunParams,
    /// `summary.json`'s resolution, kept in checkpoints.
    pub(crate) resolution: String,
    pub(crate) test: ShearTest,
    pub(crate) exec: Rayon,
    /// Why the test stopped, once it has.
    failed: Option<TestFailure>,
}

impl rj_test {
    pub(crate) fn new(
        specimen: Specimen,
        params: RunParams,
        resolution: String,
        test: ShearTest,
        exec: Rayon,
    ) -> Self {
        rj_test {
            specimen,
            params,
            resolution,
            test,
            exec,
            failed: None,
        }
    }
}

/// The `specimen.radius_factor` of a resolution (`RJ_RESOLUTION_*`), for configuration
/// text.
///
/// # Safety
/// `factor` must be NULL or point to a writable `double`.
#[no_mangle]
pub unsafe extern "C" fn rj_resolution_radius_factor(
    resolution: u32,
    factor: *mut f64,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on `factor`.
        let factor = unsafe { out(factor, "factor") }?;
        *factor = match resolution {
            RJ_RESOLUTION_COARSE => Resolution::Coarse,
            RJ_RESOLUTION_MEDIUM => Resolution::Medium,
            RJ_RESOLUTION_PAPER => Resolution::Paper,
            other => {
                return Err(Failure::new(
                    rj_status::InvalidArgument,
                    format!("resolution: {other} is none of RJ_RESOLUTION_COARSE, _MEDIUM, _PAPER"),
                ))
            }
        }
        .radius_factor();
        Ok(())
    })
}

/// The worker pool for `threads` (0 = all cores, at most [`RJ_MAX_THREADS`]).
pub(crate) fn pool(threads: u32) -> Result<Rayon, Failure> {
    if threads > RJ_MAX_THREADS {
        return Err(Failure::new(
            rj_status::InvalidArgument,
            format!("threads: {threads} is more than {RJ_MAX_THREADS}"),
        ));
    }
    Rayon::new(threads as usize)
        .map_err(|e| Failure::new(rj_status::InvalidArgument, format!("threads: {e}")))
}

fn invalid_config(e: impl std::fmt::Display) -> Failure {
    Failure::new(rj_status::InvalidConfig, format!("config: {e}"))
}

/// Parses the configuration text and builds its specimen.
///
/// # Safety
/// `config_toml` must point to `config_len` readable bytes (or be NULL with length 0).
unsafe fn specimen_from(
    config_toml: *const c_char,
    config_len: usize,
    threads: u32,
) -> Result<(Specimen, RunParams, Rayon), Failure> {
    // SAFETY: the caller's contract.
    let config = unsafe { text(config_toml, config_len, "config_toml") }?;
    let params = rockjoint_run::config::parse(config).map_err(invalid_config)?;
    params.validate().map_err(invalid_config)?;
    let exec = pool(threads)?;
    let specimen = build_specimen(&params, &exec, None)
        .map_err(|e| Failure::of("building the specimen: ", e))?;
    Ok((specimen, params, exec))
}

fn resolution_name(p: &RunParams) -> String {
    format!("factor {}", p.specimen.radius_factor)
}

/// Builds a specimen from configuration text (the TOML of `rockjoint --config`: every
/// parameter of docs/design.md, defaults for the rest) and prepares its direct shear
/// test. The packing is generated (no cache). `threads` = 0 uses all cores, at most
/// [`RJ_MAX_THREADS`]; the results do not depend on it. On success `*test` owns a new
/// handle (release it with [`rj_test_free`]); on failure `*test` is left unchanged.
///
/// # Safety
/// `config_toml` must point to `config_len` readable bytes (or be NULL with length 0);
/// `test` must point to a writable `rj_test *`.
#[no_mangle]
pub unsafe extern "C" fn rj_test_new_direct(
    config_toml: *const c_char,
    config_len: usize,
    threads: u32,
    test: *mut *mut rj_test,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on both pointers.
        let test = unsafe { out(test, "test") }?;
        let (specimen, params, exec) = unsafe { specimen_from(config_toml, config_len, threads) }?;
        let run =
            ShearTest::direct(&params, specimen.assembly.timestep_s).map_err(invalid_config)?;
        let resolution = resolution_name(&params);
        *test = Box::into_raw(Box::new(rj_test::new(
            specimen, params, resolution, run, exec,
        )));
        Ok(())
    })
}

/// As [`rj_test_new_direct`], for a pre-peak cyclic test: consolidation, `spec->cycles`
/// cycles between the lower bound and `amplitude x direct_peak_mpa`, then monotonic shear
/// to `loading.max_disp_m`.
///
/// # Safety
/// As [`rj_test_new_direct`]; `spec` must point to a readable `rj_cyclic_spec`.
#[no_mangle]
pub unsafe extern "C" fn rj_test_new_cyclic(
    config_toml: *const c_char,
    config_len: usize,
    spec: *const rj_cyclic_spec,
    threads: u32,
    test: *mut *mut rj_test,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on the pointers.
        let (test, spec) = unsafe { (out(test, "test")?, input(spec, "spec")?) };
        let lower_bound = match spec.lower_bound {
            RJ_LOWER_BOUND_ZERO => LowerBound::Zero,
            RJ_LOWER_BOUND_REVERSE => LowerBound::Reverse,
            other => {
                return Err(Failure::new(
                    rj_status::InvalidArgument,
                    format!(
                        "spec.lower_bound: {other} is neither RJ_LOWER_BOUND_ZERO nor _REVERSE"
                    ),
                ))
            }
        };
        let cyclic = CyclicSpec {
            amplitude: spec.amplitude,
            direct_peak_pa: spec.direct_peak_mpa * 1e6,
            cycles: spec.cycles,
            lower_bound,
        };
        cyclic
            .validate()
            .map_err(|e| Failure::new(rj_status::InvalidArgument, format!("spec: {e}")))?;
        let (specimen, params, exec) = unsafe { specimen_from(config_toml, config_len, threads) }?;
        let run = ShearTest::cyclic(&params, cyclic, "C caller", specimen.assembly.timestep_s)
            .map_err(|e| Failure::new(rj_status::InvalidArgument, format!("spec: {e}")))?;
        let resolution = resolution_name(&params);
        *test = Box::into_raw(Box::new(rj_test::new(
            specimen, params, resolution, run, exec,
        )));
        Ok(())
    })
}

/// Releases a test (NULL is ignored).
///
/// # Safety
/// `test` must be NULL or a handle from an `rj_test_new_*` or [`crate::rj_test_checkpoint_load`]
/// not yet freed.
#[no_mangle]
pub unsafe extern "C" fn rj_test_free(test: *mut rj_test) {
    // A panic in a destructor would abort rather than unwind into C: nothing to report.
    let _ = guard(|| {
        if !test.is_null() {
            // SAFETY: the caller's contract: a live handle.
            drop(unsafe { Box::from_raw(test) });
        }
        Ok(())
    });
}

/// Runs the test to its next event and reports it. After `RJ_EVENT_KIND_FINISHED`, further
/// calls report `FINISHED` again. A stopped simulation returns the status of why it
/// stopped (`RJ_STATUS_OVERFLOW`, `RJ_STATUS_CAPACITY_EXCEEDED`,
/// `RJ_STATUS_TARGET_NOT_REACHED`, `RJ_STATUS_SIMULATION_FAILED`), now and on every later
/// call.
///
/// # Safety
/// `test` must be a live handle; `event` must point to a writable `rj_event`.
#[no_mangle]
pub unsafe extern "C" fn rj_test_advance(test: *mut rj_test, event: *mut rj_event) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on both pointers.
        let (t, event) = unsafe { (out(test, "test")?, out(event, "event")?) };
        if let Some(why) = t.failed {
            return Err(Failure::of("", why));
        }
        let (w, th) = (t.params.specimen.width_m, t.params.specimen.thickness_m);
        let (world, exec) = (&mut t.specimen.world, &t.exec);
        // The steps run on a pool thread, as the CLI's: each pass then forks inside the
        // pool instead of waking it from outside twice per step.
        let next = exec
            .install(|| t.test.next_event(world, exec))
            .map_err(|why| {
                t.failed = Some(why);
                Failure::of("", why)
            })?;
        let (kind, row, monotonic, cycle) = match next {
            TestEvent::Consolidated { .. } => (rj_event_kind::Consolidated, None, false, None),
            TestEvent::Point { point, monotonic } => {
                (rj_event_kind::Point, Some(point), monotonic, None)
            }
            TestEvent::Cycle(c) => (rj_event_kind::Cycle, None, false, Some(c)),
            TestEvent::CyclingDone => (rj_event_kind::CyclingDone, None, false, None),
            TestEvent::Finished => (rj_event_kind::Finished, None, false, None),
        };
        let tally = world.state.cracks;
        *event = rj_event {
            kind,
            point: match row {
                Some(c) => point(&c, w, th),
                None => rj_point {
                    step: world.state.step,
                    cracks_tensile: tally.tensile,
                    cracks_shear: tally.shear,
                    ..rj_point::default()
                },
            },
            monotonic,
            cycle: cycle.map(|c| cycle_of(&c, w, th)).unwrap_or_default(),
        };
        Ok(())
    })
}

fn mpa(force: i64, width_m: f64, thickness_m: f64) -> f64 {
    stress_pa(force, width_m, thickness_m) * 1e-6
}

fn point(c: &CurvePoint, width_m: f64, thickness_m: f64) -> rj_point {
    rj_point {
        step: c.step,
        shear_disp_mm: mm(c.shear_disp),
        shear_stress_mpa: mpa(c.shear_force, width_m, thickness_m),
        normal_disp_mm: mm(c.normal_disp),
        normal_stress_mpa: mpa(c.normal_force, width_m, thickness_m),
        cracks_tensile: c.cracks_tensile,
        cracks_shear: c.cracks_shear,
    }
}

fn cycle_of(c: &CycleRecord, width_m: f64, thickness_m: f64) -> rj_cycle {
    rj_cycle {
        cycle: c.cycle,
        step: c.step,
        disp_min_mm: mm(c.disp_min),
        disp_max_mm: mm(c.disp_max),
        normal_disp_mm: mm(c.normal_disp),
        stress_max_mpa: mpa(c.force_max, width_m, thickness_m),
        stress_min_mpa: mpa(c.force_min, width_m, thickness_m),
        cracks_tensile: c.cracks_tensile,
        cracks_shear: c.cracks_shear,
        joint_work_j: rockjoint_core::units::convert::energy_j(c.joint_work),
    }
}

/// The state hash of the test's integer state (the `state_hash` of `summary.json`).
///
/// # Safety
/// `test` must be a live handle; `hash` must point to a writable `uint64_t`.
#[no_mangle]
pub unsafe extern "C" fn rj_test_state_hash(test: *mut rj_test, hash: *mut u64) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on both pointers.
        let (t, hash) = unsafe { (out(test, "test")?, out(hash, "hash")?) };
        *hash = t.specimen.world.state_hash();
        Ok(())
    })
}
