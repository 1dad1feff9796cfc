//! The reduced-order strength model from C: load a ROM file's JSON (`rockjoint fit
//! --out rom.json`), predict peak and residual strength for a condition.

use crate::args::{input, out, text};
use crate::error::{guard, rj_status, Failure};
use rockjoint_core::rom::condition::Condition;
use rockjoint_core::rom::model::predict;
use rockjoint_run::rom_file::{Rom, SavedRom};
use std::ffi::c_char;

/// An opaque fitted ROM.
pub struct rj_rom {
    pub(crate) rom: Rom,
}

/// A test condition (the columns of the measurement format).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_condition {
    /// Primary asperity angle, in [0, 90) degrees.
    pub angle_deg: f64,
    /// Constant normal stress, > 0.
    pub normal_stress_mpa: f64,
    /// Cyclic amplitude, a fraction of the direct peak in [0, 1] (0: direct shear).
    pub amplitude: f64,
    /// Pre-peak cycles, >= 0 (0: direct shear).
    pub cycles: f64,
}

/// Peak and residual strength.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_prediction {
    pub peak_mpa: f64,
    pub residual_mpa: f64,
}

/// Loads a ROM from the JSON text of a ROM file. On success `*rom` owns a new handle
/// (release it with [`rj_rom_free`]).
///
/// # Safety
/// `json` must point to `json_len` readable bytes; `rom` to a writable `rj_rom *`.
#[no_mangle]
pub unsafe extern "C" fn rj_rom_load_json(
    json: *const c_char,
    json_len: usize,
    rom: *mut *mut rj_rom,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on both pointers.
        let (json, rom) = unsafe { (text(json, json_len, "json")?, out(rom, "rom")?) };
        let saved: SavedRom = serde_json::from_str(json).map_err(|e| {
            Failure::new(
                rj_status::InvalidConfig,
                format!("ROM JSON: not a valid ROM file: {e}"),
            )
        })?;
        let loaded = saved
            .to_rom("ROM JSON")
            .map_err(|e| Failure::new(rj_status::InvalidConfig, e.0))?;
        *rom = Box::into_raw(Box::new(rj_rom { rom: loaded }));
        Ok(())
    })
}

/// Predicts the strength of a condition. Out-of-range conditions are refused with
/// `RJ_STATUS_INVALID_ARGUMENT` and the field named.
///
/// # Safety
/// `rom` must be a live handle; `condition` a readable `rj_condition`; `prediction` a
/// writable `rj_prediction`.
#[no_mangle]
pub unsafe extern "C" fn rj_rom_predict(
    rom: *const rj_rom,
    condition: *const rj_condition,
    prediction: *mut rj_prediction,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on the three pointers.
        let (r, c, p) = unsafe {
            (
                input(rom, "rom")?,
                input(condition, "condition")?,
                out(prediction, "prediction")?,
            )
        };
        let condition = Condition {
            angle_deg: c.angle_deg,
            normal_stress_mpa: c.normal_stress_mpa,
            amplitude: c.amplitude,
            cycles: c.cycles,
        };
        condition
            .validate()
            .map_err(|e| Failure::new(rj_status::InvalidArgument, format!("condition: {e}")))?;
        let got = predict(&r.rom.spec, &r.rom.params, &condition);
        *p = rj_prediction {
            peak_mpa: got.peak_mpa,
            residual_mpa: got.residual_mpa,
        };
        Ok(())
    })
}

/// Releases a ROM (NULL is ignored).
///
/// # Safety
/// `rom` must be NULL or a handle from [`rj_rom_load_json`] not yet freed.
#[no_mangle]
pub unsafe extern "C" fn rj_rom_free(rom: *mut rj_rom) {
    let _ = guard(|| {
        if !rom.is_null() {
            // SAFETY: the caller's contract: a live handle from rj_rom_load_json.
            drop(unsafe { Box::from_raw(rom) });
        }
        Ok(())
    });
}
