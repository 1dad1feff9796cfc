//! Executors: who runs the per-contact and per-particle work.
//!
//! The core splits each step into passes over index ranges whose items are independent
//! (a contact writes only itself; a particle writes only itself). An [`Executor`] may run
//! the chunks of a pass in any order, on any number of threads; the per-chunk results
//! are merged with a commutative, associative `combine` over integers, so the outcome is
//! bit-identical whatever the schedule. The core ships the [`Serial`] executor and the
//! test executor [`Chunked`]; the host adds a rayon one.

/// Runs `map` over disjoint chunks and folds the results with `combine`.
pub trait Executor: Sync {
    /// `map(offset, chunk)` receives each chunk with the index of its first item.
    fn map_reduce<T, R, M, C>(&self, items: &mut [T], map: M, combine: C, identity: R) -> R
    where
        T: Send,
        R: Send + Sync + Copy,
        M: Fn(usize, &mut [T]) -> R + Sync,
        C: Fn(R, R) -> R + Sync;

    /// As [`Executor::map_reduce`] over two slices split at the same boundaries (the
    /// shorter length is used): `map(offset, chunk_a, chunk_b)`.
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
        combine(identity, map(0, &mut a[..n], &mut b[..n]))
    }
}

/// Fixed-size chunks run last to first, to exercise order independence in tests.
#[derive(Clone, Copy, Debug)]
pub struct Chunked(pub usize);

impl Chunked {
    /// `(start, end)` of the chunks of `n` items, last chunk first.
    fn bounds(&self, n: usize) -> impl Iterator<Item = (usize, usize)> {
        let size = self.0.max(1);
        let count = n.div_ceil(size);
        (0..count)
            .rev()
            .map(move |k| (k * size, ((k + 1) * size).min(n)))
    }
}

impl Executor for Chunked {
    fn map_reduce<T, R, M, C>(&self, items: &mut [T], map: M, combine: C, identity: R) -> R
    where
        T: Send,
        R: Send + Sync + Copy,
        M: Fn(usize, &mut [T]) -> R + Sync,
        C: Fn(R, R) -> R + Sync,
    {
        self.bounds(items.len()).fold(identity, |acc, (s, e)| {
            combine(acc, map(s, &mut items[s..e]))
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
        self.bounds(n).fold(identity, |acc, (s, e)| {
            combine(acc, map(s, &mut a[s..e], &mut b[s..e]))
        })
    }
}
