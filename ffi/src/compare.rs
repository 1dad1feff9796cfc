//! Model vs measurement from C, on arrays: how wrong a ROM is on a caller's measurements
//! ([`rj_rom_compare`]), and which physical effect it is missing ([`rj_rom_diagnose`]:
//! the `rockjoint diagnose` of a table, with the ROM as the current model, refitted).
//!
//! ```c
//! rj_measurement rows[40];            /* conditions and measured peaks */
//! double predicted[40];
//! rj_errors e;
//! rj_rom_compare(rom, rows, 40, predicted, &e);       /* e.rmse_mpa, e.mape_pct */
//! rj_candidate best[8];
//! rj_diagnosis d;
//! rj_rom_diagnose(rom, rows, 40, best, 8, NULL, 0, &d); /* d.verdict, d.effect */
//! ```

use crate::args::{check, input, out};
use crate::error::{guard, rj_status, Failure};
use crate::rom::{rj_condition, rj_rom};
use rockjoint_core::diagnose::errors;
use rockjoint_core::rom::condition::{Condition, Observation};
use rockjoint_core::rom::model::predict;
use rockjoint_run::measurements::{Row, Table};
use std::ffi::c_char;

/// One measured test: its condition and strengths.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_measurement {
    pub condition: rj_condition,
    /// Measured peak shear strength, >= 0.
    pub peak_mpa: f64,
    /// Measured residual strength, >= 0; NaN when not measured.
    pub residual_mpa: f64,
}

/// Errors of a model's peak strength on the measurements.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct rj_errors {
    /// Root-mean-square error.
    pub rmse_mpa: f64,
    /// Mean absolute percentage error over the rows with a non-zero peak.
    pub mape_pct: f64,
    pub count: usize,
}

/// Length of the effect names in [`rj_candidate`] and [`rj_diagnosis`] (NUL included).
pub const RJ_NAME_LEN: usize = 40;

/// An effect the diagnosis tried, added to the model and everything refitted.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rj_candidate {
    /// Effect name (`abrasion_hardening`, ...), NUL-terminated.
    pub effect: [c_char; RJ_NAME_LEN],
    pub rmse_mpa: f64,
    /// k-fold cross-validated RMSE.
    pub cv_rmse_mpa: f64,
    /// AICc of the model with the effect minus the model's (negative: better).
    pub delta_aicc: f64,
    /// Supported by both criteria (AICc lower by more than 10 and a lower CV error).
    pub significant: bool,
}

/// Verdicts of [`rj_rom_diagnose`].
pub const RJ_VERDICT_MISSING_EFFECT: u32 = 0;
pub const RJ_VERDICT_NO_MISSING_EFFECT: u32 = 1;
pub const RJ_VERDICT_UNEXPLAINED_STRUCTURE: u32 = 2;
/// A candidate points the way, but the table cannot settle it (`rows_to_settle`).
pub const RJ_VERDICT_WEAK_EVIDENCE: u32 = 3;

/// Most effects one verdict names ([`rj_diagnosis`]`.effects`): a single effect, a pair
/// or a triple missing together.
pub const RJ_MAX_NAMED_EFFECTS: usize = 3;

/// The strengths a verdict may be about ([`rj_diagnosis`]`.quantity`).
pub const RJ_QUANTITY_PEAK: u32 = 0;
pub const RJ_QUANTITY_RESIDUAL: u32 = 1;

/// The rules that decide a verdict ([`rj_diagnosis`]`.rule`; `docs/diagnosis.md`): the
/// misfit is within the measurements' scatter; a column term beat every effect; an effect
/// passed; the residuals follow a column; nothing passed; effects together passed and beat
/// the best single effect with its best companion; nothing passed but the best candidate
/// has some support (weak evidence).
pub const RJ_RULE_NOISE_FLOOR: u32 = 0;
pub const RJ_RULE_COLUMN_TERM: u32 = 1;
pub const RJ_RULE_EFFECT: u32 = 2;
pub const RJ_RULE_TREND: u32 = 3;
pub const RJ_RULE_NOTHING_SIGNIFICANT: u32 = 4;
pub const RJ_RULE_COMBINATION: u32 = 5;
pub const RJ_RULE_SMALL_GAIN: u32 = 6;

/// The outcome of a diagnosis.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rj_diagnosis {
    /// `RJ_VERDICT_*`.
    pub verdict: u32,
    /// The missing effect (`RJ_VERDICT_MISSING_EFFECT`; the first of `effects`) or the
    /// effect weak evidence points to (`RJ_VERDICT_WEAK_EVIDENCE`), else empty.
    pub effect: [c_char; RJ_NAME_LEN],
    /// The column the residuals follow (`RJ_VERDICT_UNEXPLAINED_STRUCTURE`), else empty.
    pub covariate: [c_char; RJ_NAME_LEN],
    /// The current model refitted to the measurements.
    pub model_rmse_mpa: f64,
    pub model_cv_rmse_mpa: f64,
    /// Candidates tried; the first `min(candidates, capacity)` are in the caller's array,
    /// best first.
    pub candidates: usize,
    /// The strength the verdict is about (`RJ_QUANTITY_*`): peak and residual strength
    /// are judged apart, the first with a finding (peak first) gives the verdict.
    pub quantity: u32,
    /// The rule that decided it (`RJ_RULE_*`).
    pub rule: u32,
    /// Every effect the verdict names (missing together) or points to (weak evidence);
    /// the first `effect_count` are set, the first is `effect`.
    pub effects: [[c_char; RJ_NAME_LEN]; RJ_MAX_NAMED_EFFECTS],
    pub effect_count: usize,
    /// Weak evidence: the rows in all at which tests like these would settle it; 0 when
    /// none would (or the verdict is not weak).
    pub rows_to_settle: usize,
}

fn name(s: &str) -> [c_char; RJ_NAME_LEN] {
    let mut out = [0 as c_char; RJ_NAME_LEN];
    for (o, b) in out.iter_mut().zip(s.bytes().take(RJ_NAME_LEN - 1)) {
        *o = b as c_char;
    }
    out
}

/// `n` rows at `rows`, checked: a table named for messages, or the first bad field.
///
/// # Safety
/// `rows` must point to `n` readable `rj_measurement`s (or be NULL with `n` = 0).
unsafe fn table(rows: *const rj_measurement, n: usize) -> Result<Table, Failure> {
    if n == 0 {
        return Err(Failure::new(
            rj_status::InvalidArgument,
            "rows: no measurements",
        ));
    }
    check(rows, "rows")?;
    if n > isize::MAX as usize / std::mem::size_of::<rj_measurement>() {
        return Err(Failure::new(
            rj_status::InvalidArgument,
            format!("rows: {n} rows is more than memory holds"),
        ));
    }
    // SAFETY: non-NULL and aligned; `n` rows readable by the contract.
    let rows = unsafe { std::slice::from_raw_parts(rows, n) };
    let mut out = Vec::with_capacity(n);
    for (i, m) in rows.iter().enumerate() {
        let c = m.condition;
        let observation = Observation {
            condition: Condition {
                angle_deg: c.angle_deg,
                normal_stress_mpa: c.normal_stress_mpa,
                amplitude: c.amplitude,
                cycles: c.cycles,
            },
            peak_mpa: m.peak_mpa,
            residual_mpa: (!m.residual_mpa.is_nan()).then_some(m.residual_mpa),
        };
        observation
            .validate()
            .map_err(|e| Failure::new(rj_status::InvalidArgument, format!("rows[{i}]: {e}")))?;
        out.push(Row {
            test_id: format!("rows[{i}]"),
            line: i as u64,
            observation,
        });
    }
    Ok(Table {
        path: "the C caller's rows".into(),
        hash: String::new(),
        rows: out,
        covariates: vec![],
        text_columns: vec![],
        text_values: vec![],
    })
}

/// Peak-strength errors of a ROM on `n` measurements; the predicted peaks go to
/// `predicted` (`n` doubles) unless it is NULL. A row out of range is refused with
/// `RJ_STATUS_INVALID_ARGUMENT` naming it (`rows[3]: normal_stress_mpa ...`).
///
/// # Safety
/// `rom` must be a live handle; `rows` must point to `n` readable rows; `predicted` NULL or
/// `n` writable doubles; `errors` a writable `rj_errors`.
#[no_mangle]
pub unsafe extern "C" fn rj_rom_compare(
    rom: *const rj_rom,
    rows: *const rj_measurement,
    n: usize,
    predicted: *mut f64,
    errors_out: *mut rj_errors,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on every pointer.
        let (r, e) = unsafe { (input(rom, "rom")?, out(errors_out, "errors")?) };
        let t = unsafe { table(rows, n) }?;
        let rom = &r.rom;
        let got: Vec<f64> = t
            .rows
            .iter()
            .map(|row| predict(&rom.spec, &rom.params, &row.observation.condition).peak_mpa)
            .collect();
        if !predicted.is_null() {
            check(predicted, "predicted")?;
            // SAFETY: aligned, and `n` writable doubles by the contract.
            unsafe { std::ptr::copy_nonoverlapping(got.as_ptr(), predicted, n) };
        }
        let found = errors(
            t.rows
                .iter()
                .zip(&got)
                .map(|(row, &p)| (row.observation.peak_mpa, p)),
        );
        *e = rj_errors {
            rmse_mpa: found.rmse_mpa,
            mape_pct: found.mape_pct,
            count: found.count,
        };
        Ok(())
    })
}

/// Diagnoses `n` measurements with the ROM as the current model (refitted to them): each
/// catalogue effect it lacks is added in turn, everything refitted, and ranked by AICc
/// and cross-validated RMSE, then the verdict (as `rockjoint diagnose`). The best
/// `capacity` candidates go to `candidates` (may be NULL when `capacity` = 0); the verdict
/// in words to `explanation` (`explanation_len` bytes, NUL-terminated, truncated to fit;
/// may be NULL). Needs enough rows to fit the model with an effect more (else
/// `RJ_STATUS_INVALID_ARGUMENT`).
///
/// # Safety
/// `rom` must be a live handle; `rows` `n` readable rows; `candidates` NULL or `capacity`
/// writable `rj_candidate`s; `explanation` NULL or `explanation_len` writable bytes;
/// `diagnosis` a writable `rj_diagnosis`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rj_rom_diagnose(
    rom: *const rj_rom,
    rows: *const rj_measurement,
    n: usize,
    candidates: *mut rj_candidate,
    capacity: usize,
    explanation: *mut c_char,
    explanation_len: usize,
    diagnosis: *mut rj_diagnosis,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on every pointer.
        let (r, d) = unsafe { (input(rom, "rom")?, out(diagnosis, "diagnosis")?) };
        if capacity > 0 {
            check(candidates, "candidates")?;
        }
        let t = unsafe { table(rows, n) }?;
        let report = rockjoint_run::diagnosis::report_with(
            &r.rom.spec,
            Some(&r.rom.params),
            "the C caller's ROM, refitted",
            &t,
        )
        .map_err(|e| Failure::new(rj_status::InvalidArgument, e.0))?;
        for (k, c) in report.candidates.iter().take(capacity).enumerate() {
            // SAFETY: k < capacity writable candidates (the contract).
            unsafe {
                *candidates.add(k) = rj_candidate {
                    effect: name(&c.effect),
                    rmse_mpa: c.rmse_mpa,
                    cv_rmse_mpa: c.cv_rmse_mpa,
                    delta_aicc: c.delta_ic,
                    significant: c.significant,
                }
            };
        }
        let v = &report.verdict;
        *d = rj_diagnosis {
            verdict: match v.kind.as_str() {
                "missing_effect" => RJ_VERDICT_MISSING_EFFECT,
                "no_missing_effect" => RJ_VERDICT_NO_MISSING_EFFECT,
                "weak_evidence" => RJ_VERDICT_WEAK_EVIDENCE,
                _ => RJ_VERDICT_UNEXPLAINED_STRUCTURE,
            },
            effect: name(v.effect.as_deref().unwrap_or("")),
            covariate: name(v.covariate.as_deref().unwrap_or("")),
            model_rmse_mpa: report.model.rmse_mpa,
            model_cv_rmse_mpa: report.model.cv_rmse_mpa,
            candidates: report.candidates.len(),
            quantity: match v.quantity.as_deref() {
                Some("residual") => RJ_QUANTITY_RESIDUAL,
                _ => RJ_QUANTITY_PEAK,
            },
            rule: match v.rule.as_deref() {
                Some("noise_floor") => RJ_RULE_NOISE_FLOOR,
                Some("column_term") => RJ_RULE_COLUMN_TERM,
                Some("effect") => RJ_RULE_EFFECT,
                Some("trend") => RJ_RULE_TREND,
                Some("combination") => RJ_RULE_COMBINATION,
                Some("small_gain") => RJ_RULE_SMALL_GAIN,
                _ => RJ_RULE_NOTHING_SIGNIFICANT,
            },
            effects: core::array::from_fn(|k| name(v.effects.get(k).map_or("", |e| e.as_str()))),
            effect_count: v.effects.len().min(RJ_MAX_NAMED_EFFECTS),
            rows_to_settle: v.rows_to_settle.unwrap_or(0),
        };
        if !explanation.is_null() && explanation_len > 0 {
            let text = v.explanation.as_bytes();
            let k = text.len().min(explanation_len - 1);
            // SAFETY: `explanation_len` writable bytes (the contract); k + 1 <= that.
            unsafe {
                std::ptr::copy_nonoverlapping(text.as_ptr(), explanation.cast::<u8>(), k);
                *explanation.add(k) = 0;
            }
        }
        Ok(())
    })
}
