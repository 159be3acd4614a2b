//! Neighbour search: the O(N) cell list ([`cells`], with the seed's search
//! across a periodic or recycling boundary, eq. 26), the per-particle pair
//! lists built from it ([`pairs`]), and the one minimum image both use
//! ([`Geometry`]).

pub mod cells;
pub mod pairs;

pub use cells::{brute_force_neighbours, CellList, NeighbourError};
pub use pairs::PairList;

use crate::math::Vector;

/// Periodic lengths of the box: the one place separations are taken
/// through a periodic boundary (minimum image).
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

    /// x_i − x_j folded to the nearest image on wrapping axes, for positions
    /// anywhere (any number of periods apart): the reference the cell list's
    /// own wrapping is checked against.
    pub fn minimum_image(&self, xi: &Vector<D>, xj: &Vector<D>) -> Vector<D> {
        let mut d = xi - xj;
        for a in 0..D {
            let len = self.period[a];
            if len > 0.0 {
                d[a] -= len * (d[a] / len).round();
            }
        }
        d
    }
}
