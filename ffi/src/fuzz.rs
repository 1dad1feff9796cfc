//! Every entry point called through its C signature with random arguments (proptest):
//! a status every time, never `RJ_STATUS_PANIC`, handles written only on success and
//! always releasable. (Miri cannot run here: its rustup component is not installable on
//! this machine, which reaches only the package registries. valgrind runs the C test.)
//!
//! Random pointers cannot be dereferenced safely, so pointer arguments are drawn from
//! NULL, misaligned (a valid buffer plus one byte) and valid.
//!
//! Long because every exported function has its own arm; one file keeps the arms beside
//! the list of exports they must cover.

use super::*;
use proptest::prelude::*;
use std::ffi::c_char;
use std::sync::OnceLock;

/// A 60 x 50 mm coarse specimen (about 200 discs: built in milliseconds), 0.1 mm of
/// shear, as (table, key, value) with `extra` put in (replacing the same key).
fn tiny_config_with(extra: Option<(&str, &str, String)>) -> String {
    let mut factor = 0.0;
    // SAFETY: a valid out pointer.
    assert_eq!(
        unsafe { rj_resolution_radius_factor(RJ_RESOLUTION_COARSE, &mut factor) },
        rj_status::Ok
    );
    let mut lines = vec![
        ("specimen", "radius_factor", format!("{factor:?}")),
        ("specimen", "width_m", "0.060".to_string()),
        ("specimen", "height_m", "0.050".to_string()),
        ("specimen", "angle_deg", "15.0".to_string()),
        ("loading", "max_disp_m", "1.0e-4".to_string()),
    ];
    if let Some((table, key, value)) = extra {
        lines.retain(|(t, k, _)| !(*t == table && *k == key));
        lines.push((table, key, value));
    }
    let mut text = String::new();
    for table in ["specimen", "loading", "material", "nonsense"] {
        let mine: Vec<_> = lines.iter().filter(|(t, _, _)| *t == table).collect();
        if !mine.is_empty() {
            text.push_str(&format!("[{table}]\n"));
            for (_, k, v) in mine {
                text.push_str(&format!("{k} = {v}\n"));
            }
        }
    }
    text
}

fn tiny_config() -> String {
    tiny_config_with(None)
}

/// Keys of the configuration, and some that are not.
const KEYS: [(&str, &str); 11] = [
    ("specimen", "angle_deg"),
    ("specimen", "seed"),
    ("specimen", "porosity"),
    ("specimen", "radius_factor"),
    ("loading", "normal_stress_pa"),
    ("loading", "shear_velocity_m_s"),
    ("material", "bond_tensile_strength_pa"),
    ("material", "joint_friction"),
    ("material", "damping"),
    ("specimen", "angel_deg"),
    ("nonsense", "x"),
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        (-1.0e7f64..1.0e7).prop_map(|v| format!("{v:?}")),
        (0.0f64..1.0).prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z\"\\[\\]=.]{0,8}",
    ]
}

/// The tiny configuration with one key set to a random value (in range, out of range,
/// of the wrong type, garbage), or an unknown key.
fn config() -> impl Strategy<Value = String> {
    (0..KEYS.len(), value()).prop_map(|(k, v)| {
        let (table, key) = KEYS[k];
        tiny_config_with(Some((table, key, v)))
    })
}

/// NULL, misaligned, or valid `T` storage.
#[derive(Clone, Copy, Debug)]
enum Ptr {
    Null,
    Misaligned,
    Valid,
}

fn ptr() -> impl Strategy<Value = Ptr> {
    prop_oneof![1 => Just(Ptr::Null), 1 => Just(Ptr::Misaligned), 8 => Just(Ptr::Valid)]
}

/// A pointer of kind `p` into `storage` (16-byte aligned, room for a `T` past one byte).
fn pointer<T>(p: Ptr, storage: &mut [u128; 16]) -> *mut T {
    let base = storage.as_mut_ptr().cast::<u8>();
    match p {
        Ptr::Null => std::ptr::null_mut(),
        // SAFETY: within `storage`; never dereferenced (misaligned pointers are refused).
        Ptr::Misaligned => unsafe { base.add(1) }.cast(),
        Ptr::Valid => base.cast(),
    }
}

fn not_a_panic(s: rj_status) -> Result<(), TestCaseError> {
    prop_assert_ne!(s, rj_status::Panic, "a panic reached the boundary");
    Ok(())
}

/// A checkpoint of the tiny direct test part way (built once).
fn checkpoint() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let cfg = tiny_config();
        let mut t = std::ptr::null_mut();
        // SAFETY: valid pointers and lengths throughout.
        unsafe {
            assert_eq!(
                rj_test_new_direct(cfg.as_ptr().cast(), cfg.len(), 1, &mut t),
                rj_status::Ok
            );
            let mut ev = std::mem::zeroed::<rj_event>();
            for _ in 0..3 {
                assert_eq!(rj_test_advance(t, &mut ev), rj_status::Ok);
            }
            let mut len = 0;
            assert_eq!(
                rj_test_checkpoint_save(t, std::ptr::null_mut(), 0, &mut len),
                rj_status::BufferTooSmall
            );
            let mut buf = vec![0u8; len];
            assert_eq!(
                rj_test_checkpoint_save(t, buf.as_mut_ptr(), len, &mut len),
                rj_status::Ok
            );
            rj_test_free(t);
            buf
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Random configurations, lengths, pointers and thread counts: a status, a handle only
    /// on success.
    #[test]
    fn test_constructors_return_a_status(
        cfg in config(),
        cut in 0.0f64..=1.0,
        text_ptr in ptr(),
        out_ptr in ptr(),
        threads in prop_oneof![4 => 0u32..3, 1 => Just(RJ_MAX_THREADS + 1), 1 => any::<u32>()],
        cyclic in any::<bool>(),
        amplitude in prop_oneof![4 => 0.05f64..0.95, 1 => any::<f64>()],
        peak in prop_oneof![4 => 0.1f64..10.0, 1 => any::<f64>()],
        cycles in 0u32..3,
        lower_bound in prop_oneof![4 => 0u32..2, 1 => any::<u32>()],
    ) {
        // A prefix of the text: most cuts leave broken TOML.
        let len = if cut > 0.8 { cfg.len() } else { ((cfg.len() as f64) * cut) as usize };
        let text: *const c_char = match text_ptr {
            Ptr::Null => std::ptr::null(),
            _ => cfg.as_ptr().cast(),
        };
        let mut slot = [0u128; 16];
        let out: *mut *mut rj_test = pointer(out_ptr, &mut slot);
        let threads = threads.min(RJ_MAX_THREADS + 1);
        let spec = rj_cyclic_spec { amplitude, direct_peak_mpa: peak, cycles, lower_bound };
        // SAFETY: text is NULL or `len` readable bytes; out is NULL, misaligned or valid.
        let s = unsafe {
            if cyclic {
                rj_test_new_cyclic(text, len, &spec, threads, out)
            } else {
                rj_test_new_direct(text, len, threads, out)
            }
        };
        not_a_panic(s)?;
        if s == rj_status::Ok {
            prop_assert!(matches!(out_ptr, Ptr::Valid));
            // SAFETY: a handle was written to the valid slot.
            let t = unsafe { *out };
            prop_assert!(!t.is_null());
            let mut ev = rj_event {
                kind: rj_event_kind::Consolidated,
                point: rj_point::default(),
                monotonic: false,
                cycle: rj_cycle::default(),
            };
            // SAFETY: a live handle and a valid event.
            not_a_panic(unsafe { rj_test_advance(t, &mut ev) })?;
            unsafe { rj_test_free(t) };
        } else if matches!(out_ptr, Ptr::Valid) {
            // SAFETY: the valid slot, zeroed above.
            prop_assert!(unsafe { *out }.is_null(), "a handle written on failure");
        }
    }

    /// Damaged checkpoint bytes: refused with a status, never a panic; intact ones load.
    #[test]
    fn checkpoint_load_returns_a_status(
        flips in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 0..4),
        cut in prop_oneof![Just(1.0f64), 0.0f64..1.0],
        threads in 0u32..3,
    ) {
        let mut bytes = checkpoint().to_vec();
        for (at, mask) in &flips {
            let i = at.index(bytes.len());
            bytes[i] ^= mask;
        }
        bytes.truncate(((bytes.len() as f64) * cut) as usize);
        let mut t = std::ptr::null_mut();
        // SAFETY: `bytes` is readable for its length; `t` is a valid slot.
        let s = unsafe { rj_test_checkpoint_load(bytes.as_ptr(), bytes.len(), threads, &mut t) };
        not_a_panic(s)?;
        if flips.is_empty() && cut == 1.0 {
            prop_assert_eq!(s, rj_status::Ok);
        }
        if s == rj_status::Ok {
            unsafe { rj_test_free(t) };
        } else {
            prop_assert!(
                matches!(
                    s,
                    rj_status::InvalidCheckpoint
                        | rj_status::CheckpointCorrupt
                        | rj_status::CheckpointVersion
                ),
                "{:?}",
                s
            );
            prop_assert!(t.is_null());
        }
    }

    /// Saving into buffers of random capacity and pointer kinds.
    #[test]
    fn checkpoint_save_returns_a_status(capacity in 0usize..200_000, buf_ptr in ptr(), len_ptr in ptr()) {
        let mut t = std::ptr::null_mut();
        let ck = checkpoint();
        // SAFETY: valid bytes and slot.
        prop_assert_eq!(unsafe { rj_test_checkpoint_load(ck.as_ptr(), ck.len(), 1, &mut t) }, rj_status::Ok);
        let mut buf = vec![0u8; capacity.max(1)];
        let b = match buf_ptr {
            Ptr::Null => std::ptr::null_mut(),
            _ => buf.as_mut_ptr(),
        };
        let mut slot = [0u128; 16];
        let len: *mut usize = pointer(len_ptr, &mut slot);
        // SAFETY: b is NULL or `capacity` writable bytes; len NULL, misaligned or valid.
        let s = unsafe { rj_test_checkpoint_save(t, b, capacity, len) };
        not_a_panic(s)?;
        if s == rj_status::Ok {
            // SAFETY: valid when Ok.
            let n = unsafe { *len };
            prop_assert_eq!(&buf[..n], ck);
        } else if matches!(len_ptr, Ptr::Valid) && capacity >= ck.len() {
            prop_assert_eq!(s, rj_status::NullArgument);
        }
        unsafe { rj_test_free(t) };
    }

    /// Any condition, NaN and infinities included: a finite prediction or a refusal.
    #[test]
    fn rom_predict_returns_a_status(
        angle in prop_oneof![0.0f64..90.0, any::<f64>()],
        sigma in prop_oneof![0.1f64..20.0, any::<f64>()],
        amplitude in prop_oneof![0.0f64..=1.0, any::<f64>()],
        cycles in prop_oneof![0.0f64..1000.0, any::<f64>()],
        cond_ptr in ptr(),
        pred_ptr in ptr(),
    ) {
        let rom = rom();
        let mut cslot = [0u128; 16];
        let c: *mut rj_condition = pointer(cond_ptr, &mut cslot);
        if matches!(cond_ptr, Ptr::Valid) {
            // SAFETY: the valid slot.
            unsafe { *c = rj_condition { angle_deg: angle, normal_stress_mpa: sigma, amplitude, cycles } };
        }
        let mut pslot = [0u128; 16];
        let p: *mut rj_prediction = pointer(pred_ptr, &mut pslot);
        // SAFETY: pointers NULL, misaligned or valid; rom live.
        let s = unsafe { rj_rom_predict(rom.0, c, p) };
        not_a_panic(s)?;
        if s == rj_status::Ok {
            // SAFETY: valid when Ok.
            let got = unsafe { *p };
            prop_assert!(got.peak_mpa.is_finite() && got.residual_mpa.is_finite(), "{:?}", got);
        }
    }

    /// Random JSON-ish text as a ROM file.
    #[test]
    fn rom_load_returns_a_status(text in "\\PC{0,64}", mutate in any::<prop::sample::Index>()) {
        let mut json = ROM_JSON.to_string();
        let at = mutate.index(json.len());
        let at = (0..=at).rev().find(|&i| json.is_char_boundary(i)).unwrap_or(0);
        json.insert_str(at, &text);
        let mut r = std::ptr::null_mut();
        // SAFETY: valid text and slot.
        let s = unsafe { rj_rom_load_json(json.as_ptr().cast(), json.len(), &mut r) };
        not_a_panic(s)?;
        if s == rj_status::Ok {
            unsafe { rj_rom_free(r) };
        } else {
            prop_assert!(r.is_null());
        }
    }

    /// The error accessor and the resolution query with any sizes and values.
    #[test]
    fn small_entries_return_a_status(len in 0usize..64, resolution in any::<u32>(), written in ptr()) {
        let mut factor = 0.0;
        // SAFETY: a valid out pointer.
        let s = unsafe { rj_resolution_radius_factor(resolution, &mut factor) };
        not_a_panic(s)?;
        prop_assert_eq!(s == rj_status::Ok, resolution <= RJ_RESOLUTION_PAPER);
        let mut buf = vec![0 as c_char; len.max(1)];
        let mut slot = [0u128; 16];
        let w: *mut usize = pointer(written, &mut slot);
        // SAFETY: `len` writable bytes; `written` NULL, misaligned (ignored) or valid.
        let s = unsafe { rj_last_error(buf.as_mut_ptr(), len, w) };
        prop_assert!(matches!(s, rj_status::Ok | rj_status::BufferTooSmall), "{:?}", s);
        if len > 0 {
            prop_assert!(buf[..len].contains(&0), "not NUL-terminated");
        }
    }
}

fn measurement() -> impl Strategy<Value = rj_measurement> {
    let finite_or_any = |lo: f64, hi: f64| prop_oneof![40 => lo..hi, 1 => any::<f64>()];
    (
        finite_or_any(0.0, 60.0),
        finite_or_any(0.5, 8.0),
        finite_or_any(0.0, 1.0),
        finite_or_any(0.0, 500.0),
        finite_or_any(0.0, 10.0),
        prop_oneof![10 => Just(f64::NAN), 10 => 0.0f64..5.0, 1 => any::<f64>()],
    )
        .prop_map(|(a, s, amp, n, peak, residual)| rj_measurement {
            condition: rj_condition {
                angle_deg: a,
                normal_stress_mpa: s,
                amplitude: amp,
                cycles: n,
            },
            peak_mpa: peak,
            residual_mpa: residual,
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// Compare and diagnose on random rows (any values, NaN included), counts and
    /// pointers: a status; on success finite errors and a known verdict.
    #[test]
    fn compare_and_diagnose_return_a_status(
        rows in proptest::collection::vec(measurement(), 0..14),
        claimed in prop_oneof![Just(None), (0usize..20).prop_map(Some)],
        rows_ptr in ptr(),
        predicted_ptr in ptr(),
        capacity in 0usize..4,
        explanation_len in 0usize..64,
    ) {
        // Never more rows claimed than there are (that would be the caller's UB).
        let n = claimed.unwrap_or(rows.len()).min(rows.len());
        let r: *const rj_measurement = match rows_ptr {
            Ptr::Null => std::ptr::null(),
            // SAFETY: within the vector (or its dangling start when empty); never read
            // when misaligned.
            Ptr::Misaligned => unsafe { rows.as_ptr().cast::<u8>().add(1) }.cast(),
            Ptr::Valid => rows.as_ptr(),
        };
        let mut predicted = vec![0.0f64; n + 1];
        let p: *mut f64 = match predicted_ptr {
            Ptr::Null => std::ptr::null_mut(),
            Ptr::Misaligned => unsafe { predicted.as_mut_ptr().cast::<u8>().add(1) }.cast(),
            Ptr::Valid => predicted.as_mut_ptr(),
        };
        let mut e = rj_errors::default();
        // SAFETY: `n` readable rows and `n` writable doubles behind valid pointers.
        let s = unsafe { rj_rom_compare(rom().0, r, n, p, &mut e) };
        not_a_panic(s)?;
        if s == rj_status::Ok {
            prop_assert!(e.rmse_mpa.is_finite() && e.count == n, "{:?}", e);
        }
        let mut best = [rj_candidate {
            effect: [0; RJ_NAME_LEN],
            rmse_mpa: 0.0,
            cv_rmse_mpa: 0.0,
            delta_aicc: 0.0,
            significant: false,
        }; 4];
        let mut why = vec![0 as c_char; explanation_len.max(1)];
        let mut d = std::mem::MaybeUninit::<rj_diagnosis>::zeroed();
        // SAFETY: as above; `capacity` <= 4 candidates, `explanation_len` bytes.
        let s = unsafe {
            rj_rom_diagnose(rom().0, r, n, best.as_mut_ptr(), capacity, why.as_mut_ptr(), explanation_len, d.as_mut_ptr())
        };
        not_a_panic(s)?;
        if s == rj_status::Ok {
            // SAFETY: written on success.
            let d = unsafe { d.assume_init() };
            prop_assert!(d.verdict <= RJ_VERDICT_WEAK_EVIDENCE);
            prop_assert!(d.effect_count <= RJ_MAX_NAMED_EFFECTS);
            prop_assert!(d.effect.contains(&0) && d.covariate.contains(&0));
            if explanation_len > 0 {
                prop_assert!(why[..explanation_len].contains(&0));
            }
        }
    }
}

/// A ROM file's text: the fit of the bundled Table 2.
const ROM_JSON: &str = include_str!("../tests/rom-table2.json");

struct Rom(*mut rj_rom);
// SAFETY: the ROM is immutable once loaded; predictions only read it.
unsafe impl Sync for Rom {}
unsafe impl Send for Rom {}

fn rom() -> &'static Rom {
    static ROM: OnceLock<Rom> = OnceLock::new();
    ROM.get_or_init(|| {
        let mut r = std::ptr::null_mut();
        // SAFETY: valid text and slot.
        let s = unsafe { rj_rom_load_json(ROM_JSON.as_ptr().cast(), ROM_JSON.len(), &mut r) };
        assert_eq!(s, rj_status::Ok, "the bundled ROM loads");
        Rom(r)
    })
}
