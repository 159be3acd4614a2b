//! The box the gas lives in: [lo, hi] per axis, and its sides.

use crate::math::{Vector, AXIS_NAMES};
use crate::{Error, Result};

/// The simulation box [lo, hi], finite with lo < hi on every axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain<const D: usize> {
    pub lo: Vector<D>,
    pub hi: Vector<D>,
}

impl<const D: usize> Domain<D> {
    /// The box [lo, hi]; refuses a non-finite or empty axis (argument `domain`).
    pub fn new(lo: Vector<D>, hi: Vector<D>) -> Result<Self> {
        for a in 0..D {
            if !(lo[a].is_finite() && hi[a].is_finite() && hi[a] > lo[a]) {
                return Err(Error::arg(
                    "domain",
                    format!(
                        "axis {}: need finite lo < hi, got [{}, {}]",
                        AXIS_NAMES[a], lo[a], hi[a]
                    ),
                ));
            }
        }
        Ok(Domain { lo, hi })
    }

    /// The box from coordinate slices (`D` values each; the caller checks the lengths).
    pub fn from_slices(lo: &[f64], hi: &[f64]) -> Result<Self> {
        Self::new(
            Vector::<D>::from_fn(|a, _| lo[a]),
            Vector::<D>::from_fn(|a, _| hi[a]),
        )
    }

    /// hi − lo along axis `a`.
    #[inline]
    pub fn length(&self, a: usize) -> f64 {
        self.hi[a] - self.lo[a]
    }

    /// The plane of side `side` of axis `a`.
    #[inline]
    pub fn plane(&self, a: usize, side: Side) -> f64 {
        match side {
            Side::Low => self.lo[a],
            Side::High => self.hi[a],
        }
    }

    /// How far `x` lies inside side `side` of axis `a` (negative outside).
    #[inline]
    pub fn inside(&self, x: &Vector<D>, a: usize, side: Side) -> f64 {
        match side {
            Side::Low => x[a] - self.lo[a],
            Side::High => self.hi[a] - x[a],
        }
    }
}

/// Which side of an axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Low,
    High,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::Low, Side::High];

    pub fn name(self) -> &'static str {
        match self {
            Side::Low => "low",
            Side::High => "high",
        }
    }
    /// +1 on the low side, −1 on the high side: the direction into the box.
    pub fn inward(self) -> f64 {
        match self {
            Side::Low => 1.0,
            Side::High => -1.0,
        }
    }
    /// 0 for low, 1 for high: the index of per-side arrays.
    pub fn index(self) -> usize {
        self as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_refuses_empty_or_infinite_axes_and_measures_its_sides() {
        let d = Domain::<2>::new(Vector::<2>::new(0.0, -1.0), Vector::<2>::new(2.0, 1.0)).unwrap();
        let x = Vector::<2>::new(0.5, 0.75);
        assert_eq!(d.inside(&x, 0, Side::Low), 0.5);
        assert_eq!(d.inside(&x, 1, Side::High), 0.25);
        assert_eq!(d.plane(1, Side::Low), -1.0);
        assert_eq!(d.length(0), 2.0);
        let bad = Domain::<2>::new(Vector::<2>::new(0.0, 1.0), Vector::<2>::new(1.0, 1.0));
        let Err(Error::InvalidArgument { name, reason }) = bad else {
            panic!("an empty axis must be refused")
        };
        assert_eq!(name, "domain");
        assert!(
            reason.starts_with("axis y: need finite lo < hi"),
            "{reason}"
        );
        assert!(Domain::<1>::new(Vector::<1>::new(0.0), Vector::<1>::new(f64::INFINITY)).is_err());
    }
}
