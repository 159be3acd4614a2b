//! Per-particle neighbour lists for one evaluation.
//!
//! Within one stage of a step the positions do not move, so the cell list is
//! walked once: every particle records the indices of the particles within
//! the search radius, and every pass of the stage (the Newton iterations of
//! the density solve, the rates) runs over those lists. Separations are
//! recomputed from the positions, through a periodic boundary by the
//! minimum image ([`super::Geometry`]) — the seed's modified search
//! (eq. 26) done once, in the cell list, and reproduced here exactly.

use super::CellList;
use crate::math::Vector;
use crate::memory::{self, Reservation};
use crate::parallel::Exec;
use crate::{Error, Result};
use std::sync::atomic::{AtomicU64, Ordering};

/// Flag bit of a gathered entry whose pair the other particle's own search misses.
const ONE_SIDED: u32 = 1 << 31;

/// Per particle, the entries of one build.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    /// Entries found by the particle's own search (the first ones of its list).
    gathered: u32,
    /// Of those, the ones flagged [`ONE_SIDED`].
    one_sided: u32,
}

/// The neighbours of every particle (the particle itself included), `stride`
/// slots per particle.
///
/// Built as gather + transpose: each particle i searches the cell list with
/// its own radius reach·h_i and records what it finds, in the cell list's
/// order; a pair that only the particle with the larger h finds (r_ij ≥
/// reach·h_i) is then appended to the other particle's list, in increasing
/// index. Particles whose search crosses a periodic boundary search with the
/// largest radius instead and need nothing appended: across the boundary the
/// separations two particles compute of each other can differ in the last
/// bit, and a pair decided from both sides could then be listed twice.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    stride: usize,
    count: Vec<u32>,
    index: Vec<u32>,
    tally: Vec<Tally>,
    /// Per particle: the squared radius of its own search (∞ for one that
    /// crosses a periodic boundary).
    own2: Vec<f64>,
    reach: f64,
    /// Which build the lists hold (see [`Self::generation`]).
    generation: u64,
    /// Entries of all lists (see [`Self::total`]).
    total: usize,
}

/// Generations of all pair lists of the process: a build is never confused
/// with another list's.
static GENERATION: AtomicU64 = AtomicU64::new(1);

impl PairList {
    /// Record, for every particle i, every particle j with r_ij <
    /// `reach`·max(h_i, h_j), once (the cell list may have cells of any size;
    /// every radius on a periodic axis must be ≤ half the period). Reuses its
    /// buffers; grows the stride when a particle has more neighbours than fit.
    /// The result does not depend on the number of threads. Memory the
    /// lists cannot have is [`Error::OutOfMemory`]; the lists are then
    /// unusable until a build succeeds.
    pub fn build<const D: usize>(
        &mut self,
        exec: Exec,
        cells: &CellList<D>,
        position: &[Vector<D>],
        smoothing_length: &[f64],
        reach: f64,
    ) -> Result<()> {
        let mut none: Vec<()> = Vec::new();
        self.build_gathering(
            exec,
            cells,
            position,
            smoothing_length,
            reach,
            &mut none,
            |_| (),
            |_, _, _| {},
        )
    }

    /// [`Self::build`], folding in the same walk, for every particle i, what
    /// a pass over its neighbours would gather: `out[i]` starts as `start(i)`
    /// and `visit(&mut out[i], j, r²_ij)` sees every particle j of i's own
    /// search, in the order of its list — those with r_ij < `reach`·h_i
    /// (a wider radius for a particle near a periodic boundary when a
    /// particle of larger h is near one too: some of them not kept, all of
    /// them farther than `reach`·h_i from i). The entries appended to i's
    /// list from the other side are farther than `reach`·h_i too: a sum of a kernel of support ≤
    /// `reach`·h_i, gathered here, is the sum over the whole list.
    #[allow(clippy::too_many_arguments)]
    pub fn build_gathering<const D: usize, S, I, V>(
        &mut self,
        exec: Exec,
        cells: &CellList<D>,
        position: &[Vector<D>],
        smoothing_length: &[f64],
        reach: f64,
        out: &mut Vec<S>,
        start: I,
        visit: V,
    ) -> Result<()>
    where
        S: Send + Copy + Default,
        I: Fn(usize) -> S + Sync + Send,
        V: Fn(&mut S, usize, f64) + Sync + Send,
    {
        let h = smoothing_length;
        let n = position.len();
        // The largest h of the particles whose own search crosses a periodic
        // boundary: a pair across one has r_ij < reach·h of one of them, so
        // a search of reach·max(h_i, wrap_h) finds every partner of i
        // across a boundary (not reach·max h over all the gas, which in a
        // periodic box with a hot centre, as Sedov's, made every particle
        // near a boundary search the centre's radius).
        let wrap_h = exec.map_reduce(
            n,
            0.0f64,
            |i| {
                if cells.wraps(&position[i], reach * h[i]) {
                    h[i]
                } else {
                    0.0
                }
            },
            f64::max,
        );
        assert!(n < ONE_SIDED as usize, "too many particles for u32 indices");
        self.reach = reach;
        self.generation = GENERATION.fetch_add(1, Ordering::Relaxed);
        let mut r = Reservation::new();
        r.add(out, n);
        r.add(&mut self.count, n);
        r.add(&mut self.tally, n);
        r.add(&mut self.own2, n);
        r.commit("the pair lists", n)?;
        out.resize(n, S::default());
        self.count.resize(n, 0);
        self.tally.resize(n, Tally::default());
        // A particle's own search finds j iff r_ij² < own2[i], the cell list's
        // test: within reach·h_i, or, for one whose search of
        // reach·max(h_i, wrap_h) crosses a periodic boundary, within that
        // (its partners across the boundary find it too: no entry across a
        // boundary is ever one-sided).
        self.own2.resize(n, 0.0);
        exec.for_each(&mut self.own2, |i, o| {
            let wide = reach * h[i].max(wrap_h);
            let own = if cells.wraps(&position[i], wide) {
                wide
            } else {
                reach * h[i]
            };
            *o = own * own;
        });
        if self.stride == 0 {
            self.stride = 16;
        }
        let mut grown_from = self.stride;
        loop {
            let stride = self.stride;
            if memory::grow(&mut self.index, n * stride).is_err() {
                // The lists of the last stride that fitted stay (unusable).
                self.stride = grown_from;
                let bytes = (n * stride * std::mem::size_of::<u32>()) as u64
                    + (n * (4 + std::mem::size_of::<Tally>() + 8)) as u64;
                return Err(Error::out_of_memory(
                    format!("the pair lists ({stride} neighbours a particle)"),
                    bytes,
                    n as u64,
                ));
            }
            grown_from = stride;
            self.index.resize(n * stride, 0);
            let own2 = &self.own2;
            exec.for_each_chunk(
                &mut self.index,
                stride,
                &mut self.tally,
                out,
                |i, slots, tally, gathered| {
                    // Written unconditionally, kept by advancing k: whether a
                    // candidate is kept is unpredictable, a store is cheap. The
                    // flag: j's own search (the same test, the same r² when
                    // neither crosses a periodic boundary) misses i.
                    let last = slots.len() - 1;
                    let (mut k, mut one_sided) = (0usize, 0u32);
                    let x = &position[i];
                    let mut sums = start(i);
                    let own = reach * h[i];
                    if own2[i] <= own * own {
                        // Everything within reach·h_i is kept.
                        cells.for_each_neighbour(x, reach * h[i], |j, _dx, r2| {
                            visit(&mut sums, j, r2);
                            let one = r2 >= own2[j];
                            slots[k.min(last)] = j as u32 | (ONE_SIDED * one as u32);
                            k += 1;
                            one_sided += one as u32;
                        });
                    } else {
                        let hi = h[i];
                        cells.for_each_neighbour(x, own2[i].sqrt(), |j, _dx, r2| {
                            visit(&mut sums, j, r2);
                            let reach_ij = reach * hi.max(h[j]);
                            let keep = r2 < reach_ij * reach_ij;
                            let one = r2 >= own2[j];
                            slots[k.min(last)] = j as u32 | (ONE_SIDED * one as u32);
                            k += keep as usize;
                            one_sided += (keep & one) as u32;
                        });
                    }
                    *tally = Tally {
                        gathered: k as u32,
                        one_sided,
                    };
                    *gathered = sums;
                },
            );
            // The last slot is scratch for rejected candidates: a particle
            // that filled it has lost an entry, and the lists are rebuilt wider.
            let most = self.tally.iter().map(|t| t.gathered).max().unwrap_or(0) as usize;
            if most >= stride {
                self.stride = Self::stride_for(most);
                continue;
            }
            let most = self.transpose();
            if most <= stride {
                break;
            }
            self.stride = Self::stride_for(most);
        }
        Ok(())
    }

    /// The stride a build gives lists whose longest has `most` entries.
    pub fn stride_for(most: usize) -> usize {
        most + most / 4 + 2
    }

    /// The lists' buffers, each to grow to room for `rows` particles of
    /// `stride` slots, into `r`.
    pub fn buffers<'a>(&'a mut self, rows: usize, stride: usize, r: &mut Reservation<'a>) {
        r.add(&mut self.count, rows);
        r.add(&mut self.tally, rows);
        r.add(&mut self.own2, rows);
        r.add(&mut self.index, rows.saturating_mul(stride));
    }

    /// Append every one-sided entry j of the list of i to the list of j
    /// (visiting i in increasing order, so appended entries are in increasing
    /// index) and clear the flags. Work in proportion to the lists holding
    /// such entries. Returns the longest list: if it exceeds the stride, some
    /// entries were dropped, and the lists must be rebuilt wider.
    fn transpose(&mut self) -> usize {
        let stride = self.stride;
        for (c, t) in self.count.iter_mut().zip(&self.tally) {
            *c = t.gathered;
        }
        for i in 0..self.tally.len() {
            let Tally {
                gathered,
                mut one_sided,
            } = self.tally[i];
            let slots = i * stride..i * stride + gathered as usize;
            for s in slots {
                if one_sided == 0 {
                    break;
                }
                let e = self.index[s];
                if e & ONE_SIDED == 0 {
                    continue;
                }
                one_sided -= 1;
                let j = (e & !ONE_SIDED) as usize;
                self.index[s] = j as u32;
                let at = self.count[j] as usize;
                if at < stride {
                    self.index[j * stride + at] = i as u32;
                }
                self.count[j] += 1;
            }
        }
        let (most, total) = self
            .count
            .iter()
            .fold((0u32, 0usize), |(m, t), &c| (m.max(c), t + c as usize));
        self.total = total;
        most as usize
    }

    /// Neighbours of particle `i` (itself included): those its own search
    /// found, in the cell list's order, then those only the other particle's
    /// search found, in increasing index.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let start = i * self.stride;
        &self.index[start..start + self.count[i] as usize]
    }

    /// Which build the lists hold: different for every build of every list
    /// of the process, so that what was gathered in a walk
    /// ([`Self::build_gathering`]) can be matched to the lists it came with.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Slots per particle: the entries of i's list are slots i·stride … of
    /// the lists' layout, which a pass may mirror with per-entry data.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The reach (in units of max(h_i, h_j)) the lists were built with.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// Total number of recorded pairs (counted by the build).
    pub fn total(&self) -> usize {
        self.total
    }
}
