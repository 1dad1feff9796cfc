//! A rayon executor for the core's passes. The bits do not depend on the thread count:
//! chunks are independent and their results merge by integer operations.

use rayon::prelude::*;
use rockjoint_core::exec::Executor;

/// Runs each pass on a rayon pool.
pub struct Rayon {
    pool: rayon::ThreadPool,
    threads: usize,
}

impl Rayon {
    /// A pool of `threads` workers (0 = all cores).
    pub fn new(threads: usize) -> anyhow::Result<Self> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let threads = pool.current_num_threads();
        Ok(Rayon { pool, threads })
    }

    pub fn threads(&self) -> usize {
        self.threads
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
        if self.threads <= 1 || items.len() < 1024 {
            return combine(identity, map(0, items));
        }
        // A few chunks per thread balances load without much scheduling overhead.
        let chunk = items.len().div_ceil(self.threads * 4).max(256);
        self.pool.install(|| {
            items
                .par_chunks_mut(chunk)
                .enumerate()
                .map(|(i, c)| map(i * chunk, c))
                .reduce(|| identity, &combine)
        })
    }
}
