//! A rayon executor for the core's passes. The bits do not depend on the thread count:
//! chunks are independent and their results merge by integer operations.

use rayon::prelude::*;
use rockjoint_core::exec::Executor;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Runs each pass on a rayon pool.
pub struct Rayon {
    pool: rayon::ThreadPool,
    threads: usize,
}

/// Passes shorter than this run on the calling thread (scheduling would cost more).
const MIN_PARALLEL: usize = 1024;

impl Rayon {
    /// A pool of `threads` workers (0 = all cores).
    pub fn new(threads: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let threads = pool.current_num_threads();
        Ok(Rayon { pool, threads })
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs `f` on one of the pool's threads. A stepping loop run this way forks each pass
    /// inside the pool (work stealing) instead of injecting it from outside and sleeping
    /// until it is done, twice per step.
    ///
    /// While `f` runs, every other worker polls the pool for work instead of going to
    /// sleep between passes (`keep_stealing`): a pass lasts a fraction of a millisecond,
    /// about what a sleeping worker takes to be woken on this VM, and an idle rayon worker
    /// falls asleep after a few dozen empty rounds. The polling workers burn their cores
    /// while `f` runs, as a compute job may.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        if self.threads <= 1 {
            return self.pool.install(f);
        }
        let helpers = self.threads - 1;
        let started = AtomicUsize::new(0);
        let done = AtomicBool::new(false);
        self.pool.install(|| {
            rayon::scope(|s| {
                for _ in 0..helpers {
                    s.spawn(|_| keep_stealing(&started, &done));
                }
                // Every helper job must have been taken by another worker before `f`
                // forks: were this thread to pick one up while it waits inside a join,
                // it would poll until `f` is done, which it then never is.
                while started.load(Ordering::Acquire) < helpers {
                    std::thread::yield_now();
                }
                // Set on return and on unwinding alike, so that a panic in `f` reaches
                // the caller instead of leaving the helpers polling forever.
                let _stop = StopOnDrop(&done);
                f()
            })
        })
    }

    /// Sixteen chunks per thread: work stealing then evens out the load (contacts differ in
    /// cost, and the calling thread starts before the others wake). Measured on the medium
    /// 1 mm run, 2 threads, three runs each: 4 chunks per thread 22.3 s, 16: 20.2-20.6 s,
    /// 32: 20.2 s. Chunking never changes the bits.
    fn chunk(&self, n: usize) -> usize {
        n.div_ceil(self.threads * 16).max(128)
    }
}

/// Sets the helpers' `done` flag when dropped.
struct StopOnDrop<'a>(&'a AtomicBool);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// A helper worker of [`Rayon::install`]: runs whatever the pool has (the halves of the
/// passes that the working thread forks) until `done`, never sleeping in between.
fn keep_stealing(started: &AtomicUsize, done: &AtomicBool) {
    started.fetch_add(1, Ordering::AcqRel);
    while !done.load(Ordering::Acquire) {
        if rayon::yield_now() != Some(rayon::Yield::Executed) {
            // Lets the OS run another thread on this core if it has one (more threads
            // than cores); returns at once when it has none.
            std::thread::yield_now();
        }
    }
}

impl Executor for Rayon {
    fn map_reduce<T, R, M, C>(&self, items: &mut [T], map: M, combine: C, identity: R) -> R
    where
        T: Send,
        R: Send + Sync + Copy,
        M: Fn(usize, &mut [T]) -> R + Sync,
        C: Fn(R, R) -> R + Sync,
    {
        if self.threads <= 1 || items.len() < MIN_PARALLEL {
            return combine(identity, map(0, items));
        }
        let chunk = self.chunk(items.len());
        self.pool.install(|| {
            items
                .par_chunks_mut(chunk)
                .enumerate()
                .map(|(i, c)| map(i * chunk, c))
                .reduce(|| identity, &combine)
        })
    }

    fn map_reduce_zip<A, B, R, M, C>(
        &self,
        a: &mut [A],
        b: &mut [B],
        map: M,
        combine: C,
        identity: R,
    ) -> R
    where
        A: Send,
        B: Send,
        R: Send + Sync + Copy,
        M: Fn(usize, &mut [A], &mut [B]) -> R + Sync,
        C: Fn(R, R) -> R + Sync,
    {
        let n = a.len().min(b.len());
        let (a, b) = (&mut a[..n], &mut b[..n]);
        if self.threads <= 1 || n < MIN_PARALLEL {
            return combine(identity, map(0, a, b));
        }
        let chunk = self.chunk(n);
        self.pool.install(|| {
            a.par_chunks_mut(chunk)
                .zip(b.par_chunks_mut(chunk))
                .enumerate()
                .map(|(i, (ca, cb))| map(i * chunk, ca, cb))
                .reduce(|| identity, &combine)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pass over `n` items inside the pool: each item records the offset of its chunk
    /// plus its index, the reduction sums them (every item counted once, in any order).
    fn pass(exec: &Rayon, n: usize) -> u64 {
        let mut items = vec![0u64; n];
        let total = exec.map_reduce(
            &mut items,
            |offset, chunk| {
                for (j, x) in chunk.iter_mut().enumerate() {
                    *x = (offset + j) as u64;
                }
                chunk.iter().sum::<u64>()
            },
            |a, b| a + b,
            0,
        );
        assert!(items.iter().enumerate().all(|(i, &x)| x == i as u64));
        total
    }

    #[test]
    fn installed_passes_finish_with_every_item_once_for_any_thread_count() {
        let n = 50_000;
        let expected = (n as u64 - 1) * n as u64 / 2;
        for threads in [1, 2, 3] {
            let exec = Rayon::new(threads).unwrap();
            // Many short passes: the helpers poll between them and must stop at the end.
            let sums = exec.install(|| (0..200).map(|_| pass(&exec, n)).collect::<Vec<_>>());
            assert!(sums.iter().all(|&s| s == expected), "{threads} threads");
            // The pool is usable again afterwards, from outside and installed.
            assert_eq!(pass(&exec, n), expected);
            assert_eq!(exec.install(|| pass(&exec, n)), expected);
        }
    }

    #[test]
    fn a_panic_inside_install_reaches_the_caller_and_the_pool_still_works() {
        let exec = Rayon::new(2).unwrap();
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            exec.install(|| {
                pass(&exec, 10_000);
                panic!("inside the stepping loop")
            })
        }));
        assert!(caught.is_err());
        assert_eq!(exec.install(|| pass(&exec, 10_000)), 9_999 * 10_000 / 2);
    }

    #[test]
    fn a_nested_install_does_not_deadlock() {
        let exec = Rayon::new(2).unwrap();
        let n = 10_000;
        let inner = exec.install(|| exec.install(|| pass(&exec, n)) + pass(&exec, n));
        assert_eq!(inner, 2 * ((n as u64 - 1) * n as u64 / 2));
    }
}
