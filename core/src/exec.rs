//! Executors: who runs the per-contact and per-particle work.
//!
//! The core splits each step into passes over index ranges whose items are independent
//! (a contact writes only itself; a particle writes only itself). An [`Executor`] may run
//! the chunks of a pass in any order, on any number of threads; the per-chunk results
//! are merged with a commutative, associative `combine` over integers, so the outcome is
//! bit-identical whatever the schedule. The core ships the [`Serial`] executor; the host
//! adds a rayon one.

/// Runs `map` over disjoint chunks of `items` and folds the results with `combine`.
pub trait Executor: Sync {
    /// `map(offset, chunk)` receives each chunk with the index of its first item.
    fn map_reduce<T, R, M, C>(&self, items: &mut [T], map: M, combine: C, identity: R) -> R
    where
        T: Send,
        R: Send + Sync + Copy,
        M: Fn(usize, &mut [T]) -> R + Sync,
        C: Fn(R, R) -> R + Sync;
}

/// One thread, one chunk.
#[derive(Clone, Copy, Debug, Default)]
pub struct Serial;

impl Executor for Serial {
    fn map_reduce<T, R, M, C>(&self, items: &mut [T], map: M, combine: C, identity: R) -> R
    where
        T: Send,
        R: Send + Sync + Copy,
        M: Fn(usize, &mut [T]) -> R + Sync,
        C: Fn(R, R) -> R + Sync,
    {
        combine(identity, map(0, items))
    }
}

/// Splits into fixed-size chunks and runs them one after the other (in reverse order, to
/// exercise order independence in tests).
#[derive(Clone, Copy, Debug)]
pub struct Chunked(pub usize);

impl Executor for Chunked {
    fn map_reduce<T, R, M, C>(&self, items: &mut [T], map: M, combine: C, identity: R) -> R
    where
        T: Send,
        R: Send + Sync + Copy,
        M: Fn(usize, &mut [T]) -> R + Sync,
        C: Fn(R, R) -> R + Sync,
    {
        let size = self.0.max(1);
        let n = items.len();
        let mut acc = identity;
        let mut end = n;
        while end > 0 {
            let start = (end - 1) / size * size;
            acc = combine(acc, map(start, &mut items[start..end]));
            end = start;
        }
        acc
    }
}
