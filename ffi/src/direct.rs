//! A direct shear test (CNL, paper section 4.3) driven from C, event by event.
//!
//! ```c
//! rj_direct_test *t = NULL;
//! if (rj_direct_new(toml, strlen(toml), 1, &t) != RJ_STATUS_OK) { /* rj_last_error */ }
//! rj_event_kind kind; rj_point pt;
//! do {
//!     if (rj_direct_advance(t, &kind, &pt) != RJ_STATUS_OK) break;
//!     /* a curve row every loading.record_interval_m: log it, drive the machine ... */
//! } while (kind != RJ_EVENT_KIND_FINISHED);
//! uint64_t hash; rj_direct_state_hash(t, &hash);
//! rj_direct_free(t);
//! ```

use crate::args::{out, text};
use crate::error::{guard, rj_status, Failure};
use rockjoint::exec::Rayon;
use rockjoint::sim::{build_specimen, Specimen};
use rockjoint_core::params::{Resolution, RunParams};
use rockjoint_core::protocol::direct::{CurvePoint, DirectShear, Event};
use rockjoint_core::protocol::observe::{mm, stress_pa};
use std::ffi::c_char;

/// Resolutions of DESIGN.md (`specimen.radius_factor` of each).
pub const RJ_RESOLUTION_COARSE: u32 = 0;
pub const RJ_RESOLUTION_MEDIUM: u32 = 1;
pub const RJ_RESOLUTION_PAPER: u32 = 2;

/// Most worker threads a test may ask for (a typo like 100000 would otherwise spawn them).
pub const RJ_MAX_THREADS: u32 = 1024;

/// What [`rj_direct_advance`] stopped for.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum rj_event_kind {
    /// Consolidation under the normal load finished; shearing begins.
    Consolidated = 0,
    /// A curve row (`loading.record_interval_m` of shear since the last).
    Point = 1,
    /// The test reached `loading.max_disp_m`.
    Finished = 2,
}

/// Observables at an event (SI-derived units in the names).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_point {
    pub step: u64,
    pub shear_disp_mm: f64,
    /// Mean over the interval since the last row (0 at consolidation).
    pub shear_stress_mpa: f64,
    /// Dilation, upward positive.
    pub normal_disp_mm: f64,
    /// Mean normal stress over the interval (0 at consolidation).
    pub normal_stress_mpa: f64,
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
}

/// An opaque direct shear test: specimen, protocol, worker pool.
pub struct rj_direct_test {
    specimen: Specimen,
    params: RunParams,
    protocol: DirectShear,
    exec: Rayon,
    /// Why the test stopped, once it has.
    failed: Option<String>,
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

/// Builds a specimen from configuration text (the TOML of `rockjoint --config`: every
/// parameter of DESIGN.md section 3, defaults for the rest) and prepares its direct shear
/// test. The packing is generated (no cache). `threads` = 0 uses all cores, at most
/// [`RJ_MAX_THREADS`]; the results do not depend on it. On success `*test` owns a new handle (release it with
/// [`rj_direct_free`]); on failure `*test` is left unchanged.
///
/// # Safety
/// `config_toml` must point to `config_len` readable bytes (or be NULL with length 0);
/// `test` must point to a writable `rj_direct_test *`.
#[no_mangle]
pub unsafe extern "C" fn rj_direct_new(
    config_toml: *const c_char,
    config_len: usize,
    threads: u32,
    test: *mut *mut rj_direct_test,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on both pointers.
        let (config, test) = unsafe {
            (
                text(config_toml, config_len, "config_toml")?,
                out(test, "test")?,
            )
        };
        let params = rockjoint::io::config::parse(config)
            .map_err(|e| Failure::new(rj_status::InvalidConfig, format!("config: {e}")))?;
        params
            .validate()
            .map_err(|e| Failure::new(rj_status::InvalidConfig, format!("config: {e}")))?;
        if threads > RJ_MAX_THREADS {
            return Err(Failure::new(
                rj_status::InvalidArgument,
                format!("threads: {threads} is more than {RJ_MAX_THREADS}"),
            ));
        }
        let exec = Rayon::new(threads as usize)
            .map_err(|e| Failure::new(rj_status::InvalidArgument, format!("threads: {e}")))?;
        let specimen = build_specimen(&params, &exec, None).map_err(|e| {
            Failure::new(
                rj_status::SimulationFailed,
                format!("building the specimen: {e:#}"),
            )
        })?;
        let protocol = DirectShear::new(&params, specimen.assembly.timestep_s)
            .map_err(|e| Failure::new(rj_status::InvalidConfig, format!("config: {e}")))?;
        *test = Box::into_raw(Box::new(rj_direct_test {
            specimen,
            params,
            protocol,
            exec,
            failed: None,
        }));
        Ok(())
    })
}

/// Releases a test (NULL is ignored).
///
/// # Safety
/// `test` must be NULL or a handle from [`rj_direct_new`] not yet freed.
#[no_mangle]
pub unsafe extern "C" fn rj_direct_free(test: *mut rj_direct_test) {
    // A panic in a destructor would abort rather than unwind into C: nothing to report.
    let _ = guard(|| {
        if !test.is_null() {
            // SAFETY: the caller's contract: a live handle from rj_direct_new.
            drop(unsafe { Box::from_raw(test) });
        }
        Ok(())
    });
}

/// Runs the test to its next event and reports it. After `RJ_EVENT_KIND_FINISHED`, further
/// calls report `FINISHED` again. A stopped simulation returns
/// `RJ_STATUS_SIMULATION_FAILED` (now and on every later call).
///
/// # Safety
/// `test` must be a live handle; `kind` and `point` must point to writable values.
#[no_mangle]
pub unsafe extern "C" fn rj_direct_advance(
    test: *mut rj_direct_test,
    kind: *mut rj_event_kind,
    point: *mut rj_point,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on the three pointers.
        let (t, kind, point) =
            unsafe { (out(test, "test")?, out(kind, "kind")?, out(point, "point")?) };
        if let Some(why) = &t.failed {
            return Err(Failure::new(rj_status::SimulationFailed, why.clone()));
        }
        let world = &mut t.specimen.world;
        let event = t.protocol.advance(world, &t.exec);
        // The crack events are counted in the world's tally; the buffer must be emptied.
        world.drain_cracks(|_| {});
        let (w, th) = (t.params.specimen.width_m, t.params.specimen.thickness_m);
        let tally = world.state.cracks;
        let here = rj_point {
            step: world.state.step,
            cracks_tensile: tally.tensile,
            cracks_shear: tally.shear,
            ..rj_point::default()
        };
        match event {
            Err(e) => {
                let why = format!("the simulation stopped at step {}: {e}", world.state.step);
                t.failed = Some(why.clone());
                Err(Failure::new(rj_status::SimulationFailed, why))
            }
            Ok(Event::Consolidated { .. }) => {
                (*kind, *point) = (rj_event_kind::Consolidated, here);
                Ok(())
            }
            Ok(Event::Finished) => {
                (*kind, *point) = (rj_event_kind::Finished, here);
                Ok(())
            }
            Ok(Event::Point(c)) => {
                *kind = rj_event_kind::Point;
                *point = row(&c, w, th);
                Ok(())
            }
        }
    })
}

fn row(c: &CurvePoint, width_m: f64, thickness_m: f64) -> rj_point {
    rj_point {
        step: c.step,
        shear_disp_mm: mm(c.shear_disp),
        shear_stress_mpa: stress_pa(c.shear_force, width_m, thickness_m) * 1e-6,
        normal_disp_mm: mm(c.normal_disp),
        normal_stress_mpa: stress_pa(c.normal_force, width_m, thickness_m) * 1e-6,
        cracks_tensile: c.cracks_tensile,
        cracks_shear: c.cracks_shear,
    }
}

/// The state hash of the test's integer state (the `state_hash` of `summary.json`).
///
/// # Safety
/// `test` must be a live handle; `hash` must point to a writable `uint64_t`.
#[no_mangle]
pub unsafe extern "C" fn rj_direct_state_hash(
    test: *mut rj_direct_test,
    hash: *mut u64,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on both pointers.
        let (t, hash) = unsafe { (out(test, "test")?, out(hash, "hash")?) };
        *hash = t.specimen.world.state_hash();
        Ok(())
    })
}
