//! Per-particle neighbour lists for one evaluation.
//!
//! Within one stage of a step the positions do not move, so the cell list is
//! walked once: every particle records the indices of the particles within
//! the search radius, and every pass of the stage (the Newton iterations of
//! the density solve, the rates) runs over those lists. Separations are
//! recomputed from the positions, through a periodic boundary by the
//! minimum image — the seed's modified search (eq. 26) done once, in the
//! cell list, and reproduced here exactly.

use crate::math::Vector;
use crate::neighbours::CellList;
use crate::parallel::Exec;

/// Periodic lengths of the box, for minimum-image separations.
#[derive(Clone, Copy, Debug)]
pub struct Geometry<const D: usize> {
    /// Period along each axis (0 where the axis does not wrap).
    pub period: Vector<D>,
    /// Half the period (+∞ where the axis does not wrap).
    pub half: Vector<D>,
}

impl<const D: usize> Geometry<D> {
    pub fn new(lo: &Vector<D>, hi: &Vector<D>, wrapping: [bool; D]) -> Self {
        let mut period = Vector::<D>::zeros();
        let mut half = Vector::<D>::repeat(f64::INFINITY);
        for a in 0..D {
            if wrapping[a] {
                period[a] = hi[a] - lo[a];
                half[a] = 0.5 * period[a];
            }
        }
        Geometry { period, half }
    }

    /// x_i − x_j, through the boundary on wrapping axes (positions there lie
    /// in [lo, hi), so one period at most is removed).
    #[inline(always)]
    pub fn separation(&self, xi: &Vector<D>, xj: &Vector<D>) -> Vector<D> {
        let mut d = xi - xj;
        for a in 0..D {
            let over = (d[a] > self.half[a]) as i32 as f64;
            let under = (d[a] < -self.half[a]) as i32 as f64;
            d[a] += (under - over) * self.period[a];
        }
        d
    }
}

/// The neighbours of every particle within one radius (the particle itself
/// included), `stride` slots per particle.
#[derive(Clone, Debug, Default)]
pub struct PairList {
    stride: usize,
    count: Vec<u32>,
    index: Vec<u32>,
    radius: f64,
    reach: f64,
}

impl PairList {
    /// Record, for every particle i, the particles j within `reach`·max(h_i, h_j)
    /// (the cell list may have cells of any size). Reuses its buffers; grows
    /// the stride when a particle has more neighbours than fit.
    pub fn build<const D: usize>(
        &mut self,
        exec: Exec,
        cells: &CellList<D>,
        position: &[Vector<D>],
        smoothing_length: &[f64],
        reach: f64,
    ) {
        let radius = reach * smoothing_length.iter().fold(0.0f64, |a, &h| a.max(h));
        let n = position.len();
        self.radius = radius;
        self.reach = reach;
        self.count.resize(n, 0);
        if self.stride == 0 {
            self.stride = 16;
        }
        loop {
            let stride = self.stride;
            self.index.resize(n * stride, 0);
            exec.for_each_chunk(
                &mut self.index,
                stride,
                &mut self.count,
                |i, slots, count| {
                    let mut k = 0usize;
                    let hi = smoothing_length[i];
                    let last = slots.len() - 1;
                    cells.for_each_neighbour(&position[i], radius, |j, _dx, r2| {
                        // Written unconditionally, kept by advancing k: whether a
                        // candidate is kept is unpredictable, a store is cheap.
                        let reach_ij = reach * hi.max(smoothing_length[j]);
                        slots[k.min(last)] = j as u32;
                        k += (r2 < reach_ij * reach_ij) as usize;
                    });
                    *count = k as u32;
                },
            );
            // The last slot is scratch for rejected candidates: a particle
            // that filled it has lost an entry, and the lists are rebuilt wider.
            let most = self.count.iter().copied().max().unwrap_or(0) as usize;
            if most < stride {
                break;
            }
            self.stride = most + most / 4 + 2;
        }
    }

    /// Neighbours of particle `i` (itself included), in the cell list's order.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let start = i * self.stride;
        &self.index[start..start + self.count[i] as usize]
    }

    /// The reach (in units of max(h_i, h_j)) the lists were built with.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// The largest radius the lists were built with.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Total number of recorded pairs.
    pub fn total(&self) -> usize {
        self.count.iter().map(|&c| c as usize).sum()
    }
}
