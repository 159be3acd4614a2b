//! Running a per-particle loop serially or on the simulation's thread pool.
//!
//! Every loop here writes only its own particle's row, so the serial and the
//! parallel run give bit-identical results. Small systems run serially on the
//! caller's thread: handing a pass of a few thousand particles to a pool costs
//! more than the pass.

use rayon::prelude::*;

/// Below this many particles a pass runs on the calling thread.
pub const PARALLEL_THRESHOLD: usize = 4096;
/// Minimum particles per rayon task.
const MIN_CHUNK: usize = 512;

/// Where per-particle loops run.
#[derive(Clone, Copy)]
pub struct Exec<'a> {
    pool: Option<&'a rayon::ThreadPool>,
}

impl<'a> Exec<'a> {
    /// Parallel on `pool` when `n` particles are worth it (and the pool has
    /// more than one thread), serial otherwise.
    pub fn new(pool: &'a rayon::ThreadPool, n: usize) -> Self {
        let parallel = n >= PARALLEL_THRESHOLD && pool.current_num_threads() > 1;
        Exec {
            pool: parallel.then_some(pool),
        }
    }

    /// `f(i, &mut out[i])` for every i.
    pub fn for_each<T, F>(self, out: &mut [T], f: F)
    where
        T: Send,
        F: Fn(usize, &mut T) + Sync + Send,
    {
        match self.pool {
            Some(pool) => pool.install(|| {
                out.par_iter_mut()
                    .enumerate()
                    .with_min_len(MIN_CHUNK)
                    .for_each(|(i, o)| f(i, o))
            }),
            None => out.iter_mut().enumerate().for_each(|(i, o)| f(i, o)),
        }
    }

    /// `f(i, &mut a[i], &mut b[i])` for every i.
    pub fn for_each2<A, B, F>(self, a: &mut [A], b: &mut [B], f: F)
    where
        A: Send,
        B: Send,
        F: Fn(usize, &mut A, &mut B) + Sync + Send,
    {
        match self.pool {
            Some(pool) => pool.install(|| {
                a.par_iter_mut()
                    .zip(b.par_iter_mut())
                    .enumerate()
                    .with_min_len(MIN_CHUNK)
                    .for_each(|(i, (x, y))| f(i, x, y))
            }),
            None => a
                .iter_mut()
                .zip(b.iter_mut())
                .enumerate()
                .for_each(|(i, (x, y))| f(i, x, y)),
        }
    }

    /// `f(i, &mut a[i], &mut b[i])` for every i, returning the sum of what
    /// the calls return (an integer sum: the same for any grouping). No
    /// shared counter is touched per row.
    pub fn for_each2_sum<A, B, F>(self, a: &mut [A], b: &mut [B], f: F) -> u64
    where
        A: Send,
        B: Send,
        F: Fn(usize, &mut A, &mut B) -> u64 + Sync + Send,
    {
        match self.pool {
            Some(pool) => pool.install(|| {
                a.par_iter_mut()
                    .zip(b.par_iter_mut())
                    .enumerate()
                    .with_min_len(MIN_CHUNK)
                    .map(|(i, (x, y))| f(i, x, y))
                    .sum()
            }),
            None => a
                .iter_mut()
                .zip(b.iter_mut())
                .enumerate()
                .map(|(i, (x, y))| f(i, x, y))
                .sum(),
        }
    }

    /// `f(i, &mut a[i], &mut b[i], &mut c[i])` for every i, returning the
    /// sum of what the calls return (as [`Exec::for_each2_sum`]).
    pub fn for_each3_sum<A, B, C, F>(self, a: &mut [A], b: &mut [B], c: &mut [C], f: F) -> u64
    where
        A: Send,
        B: Send,
        C: Send,
        F: Fn(usize, &mut A, &mut B, &mut C) -> u64 + Sync + Send,
    {
        match self.pool {
            Some(pool) => pool.install(|| {
                a.par_iter_mut()
                    .zip(b.par_iter_mut().zip(c.par_iter_mut()))
                    .enumerate()
                    .with_min_len(MIN_CHUNK)
                    .map(|(i, (x, (y, z)))| f(i, x, y, z))
                    .sum()
            }),
            None => a
                .iter_mut()
                .zip(b.iter_mut().zip(c.iter_mut()))
                .enumerate()
                .map(|(i, (x, (y, z)))| f(i, x, y, z))
                .sum(),
        }
    }

    /// `f(i, &mut chunk_i, &mut a[i], &mut b[i])` where chunk_i is the i-th
    /// block of `stride` elements of `out`.
    pub fn for_each_chunk<T, A, B, F>(
        self,
        out: &mut [T],
        stride: usize,
        a: &mut [A],
        b: &mut [B],
        f: F,
    ) where
        T: Send,
        A: Send,
        B: Send,
        F: Fn(usize, &mut [T], &mut A, &mut B) + Sync + Send,
    {
        match self.pool {
            Some(pool) => pool.install(|| {
                out.par_chunks_mut(stride)
                    .zip(a.par_iter_mut().zip(b.par_iter_mut()))
                    .enumerate()
                    .with_min_len(MIN_CHUNK)
                    .for_each(|(i, (c, (x, y)))| f(i, c, x, y))
            }),
            None => out
                .chunks_mut(stride)
                .zip(a.iter_mut().zip(b.iter_mut()))
                .enumerate()
                .for_each(|(i, (c, (x, y)))| f(i, c, x, y)),
        }
    }

    /// Reduce `map(i)` over 0..n with an associative and commutative `reduce`
    /// (min, max, or): the result does not depend on the grouping.
    pub fn map_reduce<R, M, Red>(self, n: usize, identity: R, map: M, reduce: Red) -> R
    where
        R: Copy + Send + Sync,
        M: Fn(usize) -> R + Sync + Send,
        Red: Fn(R, R) -> R + Sync + Send,
    {
        match self.pool {
            Some(pool) => pool.install(|| {
                (0..n)
                    .into_par_iter()
                    .with_min_len(MIN_CHUNK)
                    .map(&map)
                    .reduce(|| identity, &reduce)
            }),
            None => (0..n).map(map).fold(identity, reduce),
        }
    }
}
