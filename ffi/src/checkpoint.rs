//! Checkpoints of a test to and from a caller's buffer: the container of
//! `rockjoint_run::checkpoint` (versioned, checksummed postcard), the same bytes as the
//! CLI's `checkpoint-latest.rjck`. A buffer saved from C resumes with `rockjoint shear
//! --resume` or `rockjoint cyclic --resume`, and a CLI checkpoint loads here.
//!
//! ```c
//! size_t n = 0;
//! rj_test_checkpoint_save(t, NULL, 0, &n);          /* RJ_STATUS_BUFFER_TOO_SMALL, n = size */
//! uint8_t *buf = malloc(n);
//! rj_test_checkpoint_save(t, buf, n, &n);           /* RJ_STATUS_OK */
//! rj_test *again = NULL;
//! rj_test_checkpoint_load(buf, n, 1, &again);       /* continues with the same bits */
//! ```

use crate::args::{bytes, out};
use crate::error::{checkpoint_status, guard, rj_status, Failure};
use crate::shear_test::{pool, rj_test};
use rockjoint_run::checkpoint::Checkpoint;
use rockjoint_run::CheckpointError;

/// Saves the whole state of a test into `buf` (`capacity` bytes) and stores its length in
/// `*len`. When `capacity` is too small (`buf` may then be NULL), nothing is written,
/// `*len` is the size needed and `RJ_STATUS_BUFFER_TOO_SMALL` returned.
///
/// # Safety
/// `test` must be a live handle; `buf` NULL or `capacity` writable bytes; `len` a writable
/// `size_t`.
#[no_mangle]
pub unsafe extern "C" fn rj_test_checkpoint_save(
    test: *mut rj_test,
    buf: *mut u8,
    capacity: usize,
    len: *mut usize,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on `test` and `len`.
        let (t, len) = unsafe { (out(test, "test")?, out(len, "len")?) };
        let encoded =
            Checkpoint::capture(&mut t.specimen, &t.params, &t.resolution, t.test.clone())
                .encode()
                .map_err(|e| Failure::new(rj_status::SimulationFailed, e.to_string()))?;
        *len = encoded.len();
        if capacity < encoded.len() {
            return Err(Failure::new(
                rj_status::BufferTooSmall,
                format!(
                    "buf: the checkpoint takes {} bytes, capacity is {capacity}",
                    encoded.len()
                ),
            ));
        }
        if buf.is_null() {
            return Err(Failure::new(rj_status::NullArgument, "buf is NULL"));
        }
        // SAFETY: `buf` has `capacity` >= encoded.len() writable bytes (the contract).
        unsafe { std::ptr::copy_nonoverlapping(encoded.as_ptr(), buf, encoded.len()) };
        Ok(())
    })
}

/// Rebuilds a test from checkpoint bytes (`len` bytes at `buf`). Bytes that are no
/// checkpoint or are truncated are refused with `RJ_STATUS_INVALID_CHECKPOINT`, another
/// format version's with `RJ_STATUS_CHECKPOINT_VERSION`, damaged ones with
/// `RJ_STATUS_CHECKPOINT_CORRUPT`; the message says why.
/// `threads` as for `rj_test_new_direct`. On success `*test` owns a new handle.
///
/// # Safety
/// `buf` must point to `len` readable bytes; `test` to a writable `rj_test *`.
#[no_mangle]
pub unsafe extern "C" fn rj_test_checkpoint_load(
    buf: *const u8,
    len: usize,
    threads: u32,
    test: *mut *mut rj_test,
) -> rj_status {
    guard(|| {
        // SAFETY: the caller's contract on both pointers.
        let (data, test) = unsafe { (bytes(buf, len, "buf")?, out(test, "test")?) };
        let invalid =
            |e: CheckpointError| Failure::new(checkpoint_status(&e), format!("checkpoint: {e}"));
        let ck = Checkpoint::decode(data).map_err(invalid)?;
        let specimen = ck.restore().map_err(invalid)?;
        let exec = pool(threads)?;
        *test = Box::into_raw(Box::new(rj_test::new(
            specimen,
            ck.params,
            ck.resolution,
            ck.test,
            exec,
        )));
        Ok(())
    })
}
