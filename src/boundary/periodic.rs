//! Periodic axes: a particle that leaves re-enters at the opposite side, and
//! pairs interact through the boundary — the seed's modified search (eq. 26)
//! lives in the cell list ([`crate::search`]); here positions are mapped back
//! into the box after every drift. Recycling axes wrap the same way.

use crate::domain::Domain;
use crate::math::Vector;

/// Map positions on the axes that wrap back into [lo, hi).
pub fn wrap<const D: usize>(wrapping: [bool; D], position: &mut [Vector<D>], domain: &Domain<D>) {
    if !wrapping.iter().any(|&w| w) {
        return;
    }
    let (lo, hi) = (&domain.lo, &domain.hi);
    for x in position.iter_mut() {
        for a in 0..D {
            if wrapping[a] && (x[a] < lo[a] || x[a] >= hi[a]) {
                let len = hi[a] - lo[a];
                let mut y = lo[a] + (x[a] - lo[a]).rem_euclid(len);
                if y >= hi[a] {
                    y = lo[a];
                }
                x[a] = y;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_wrap_into_the_half_open_box_on_wrapping_axes_only() {
        let domain =
            Domain::<2>::new(Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1.0, 2.0)).unwrap();
        let mut x = vec![
            Vector::<2>::new(1.25, 2.5),
            Vector::<2>::new(-0.25, -0.5),
            Vector::<2>::new(1.0, 0.5),
            Vector::<2>::new(0.5, 0.5),
        ];
        wrap([true, false], &mut x, &domain);
        assert_eq!(x[0], Vector::<2>::new(0.25, 2.5));
        assert_eq!(x[1], Vector::<2>::new(0.75, -0.5));
        assert_eq!(x[2], Vector::<2>::new(0.0, 0.5), "hi itself maps to lo");
        assert_eq!(x[3], Vector::<2>::new(0.5, 0.5));
        // Round-off below lo by less than an ulp of the period must not land on hi.
        let mut tiny = vec![Vector::<2>::new(-1e-17, 0.0)];
        wrap([true, true], &mut tiny, &domain);
        assert!(tiny[0][0] >= 0.0 && tiny[0][0] < 1.0);
    }
}
