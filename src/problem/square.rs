//! The square test (Saitoh & Makino 2013; Hopkins 2015): a dense square
//! (the middle half of a periodic box along x and y, ρ 4 in the standard
//! test) in pressure equilibrium with light gas around it (ρ 1, p 2.5 for
//! both, γ 5/3), at rest or carried along at one velocity. Nothing should
//! happen; a scheme with a spurious surface tension at the contact rounds
//! the square's corners and shakes the pressure.
//!
//! The scene's regions lay the square and its surroundings out (each its own
//! lattice spacing, so that all particles have one mass, and one pressure);
//! the set-up only sets the velocity.

use super::blast::Seed;
use crate::diagnostics::Snapshot;
use crate::math::Vector;
use std::collections::HashSet;

/// The square [lo, hi] in the periodic box [box_lo, box_hi], carried at
/// `velocity`, with the densities inside and outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Square {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    pub box_lo: [f64; 2],
    pub box_hi: [f64; 2],
    pub velocity: [f64; 2],
    /// ρ inside and outside the square.
    pub densities: [f64; 2],
}

impl Square {
    /// Set every particle moving at the square's velocity (v_z = 0).
    pub fn advect<const D: usize>(&self, gas: &mut [Seed<D>]) {
        for s in gas.iter_mut() {
            let mut v = Vector::<D>::zeros();
            v[0] = self.velocity[0];
            v[1] = self.velocity[1];
            s.velocity = v;
        }
    }

    /// Whether (x, y) is inside the square carried for time t (through the
    /// periodic box).
    pub fn contains(&self, x: f64, y: f64, t: f64) -> bool {
        [x, y].iter().enumerate().all(|(a, &c)| {
            let period = self.box_hi[a] - self.box_lo[a];
            // c moved back to t = 0, then into the period starting at lo.
            let back = c - self.velocity[a] * t - self.lo[a];
            let c0 = back - period * (back / period).floor();
            c0 < self.hi[a] - self.lo[a]
        })
    }

    /// The pressure scatter: the standard deviation of p over the gas
    /// divided by its mean (0 in equilibrium).
    pub fn pressure_scatter(s: &Snapshot) -> f64 {
        let n = s.len() as f64;
        if s.is_empty() {
            return 0.0;
        }
        let mean = s.pressure.iter().sum::<f64>() / n;
        let var = s.pressure.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / n;
        var.sqrt() / mean
    }

    /// The share of the square's particles (those inside it in `initial`,
    /// by id) that are inside the carried square in `now` (1 at t = 0; it
    /// falls as the corners round off or the square mixes away).
    pub fn inside_fraction(&self, initial: &Snapshot, now: &Snapshot) -> f64 {
        let tagged: HashSet<u64> = (0..initial.len())
            .filter(|&k| self.contains(initial.x(k, 0), initial.x(k, 1), initial.time))
            .map(|k| initial.id[k])
            .collect();
        if tagged.is_empty() {
            return 0.0;
        }
        let inside = (0..now.len())
            .filter(|&k| {
                tagged.contains(&now.id[k]) && self.contains(now.x(k, 0), now.x(k, 1), now.time)
            })
            .count();
        inside as f64 / tagged.len() as f64
    }

    /// The volume of the dense gas (Σ m/ρ over the particles denser than
    /// the mean of the two densities) over the square's area: about 1
    /// while the square keeps its density.
    pub fn dense_area(&self, s: &Snapshot) -> f64 {
        let threshold = 0.5 * (self.densities[0] + self.densities[1]);
        let volume: f64 = (0..s.len())
            .filter(|&k| s.density[k] > threshold)
            .map(|k| s.mass[k] / s.density[k])
            .sum();
        volume / ((self.hi[0] - self.lo[0]) * (self.hi[1] - self.lo[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(velocity: [f64; 2]) -> Square {
        Square {
            lo: [0.25, 0.25],
            hi: [0.75, 0.75],
            box_lo: [0.0, 0.0],
            box_hi: [1.0, 1.0],
            velocity,
            densities: [4.0, 1.0],
        }
    }

    /// A 20 × 20 lattice, ρ 4 inside the square and 1 outside (volumes
    /// m/ρ that add up to the box).
    fn lattice(sq: &Square, t: f64) -> Snapshot {
        let mut s = Snapshot {
            dimension: 2,
            time: t,
            ..Default::default()
        };
        for k in 0..400 {
            let (x, y) = (
                0.025 + 0.05 * (k % 20) as f64,
                0.025 + 0.05 * (k / 20) as f64,
            );
            let rho = if sq.contains(x, y, 0.0) { 4.0 } else { 1.0 };
            s.id.push(k);
            let moved = |c: f64, v: f64| (c + v * t).rem_euclid(1.0);
            s.position
                .extend([moved(x, sq.velocity[0]), moved(y, sq.velocity[1])]);
            s.velocity.extend(sq.velocity);
            s.density.push(rho);
            s.mass.push(rho * 0.0025);
            s.pressure.push(2.5);
        }
        s
    }

    #[test]
    fn a_square_carried_through_the_box_keeps_its_particles_and_area() {
        let sq = square([1.0, 0.5]);
        assert!(sq.contains(0.3, 0.7, 0.0) && !sq.contains(0.2, 0.5, 0.0));
        assert!(sq.contains(0.1, 0.9, 0.8), "(0.3, 0.5) carried 0.8");
        let initial = lattice(&sq, 0.0);
        let later = lattice(&sq, 0.8);
        assert_eq!(sq.inside_fraction(&initial, &initial), 1.0);
        assert_eq!(sq.inside_fraction(&initial, &later), 1.0);
        assert!((sq.dense_area(&initial) - 1.0).abs() < 1e-12);
        assert_eq!(Square::pressure_scatter(&initial), 0.0);
        // The square left behind: only its particles already there count.
        let diagonal = square([1.0, 1.0]);
        let stopped = lattice(&square([0.0, 0.0]), 0.5);
        let f = diagonal.inside_fraction(&lattice(&diagonal, 0.0), &stopped);
        assert!((f - 0.0).abs() < 1e-12, "{f}");
        // Half the particles at p = 2 and half at 3: 0.2 scatter.
        let mut shaken = initial.clone();
        for (k, p) in shaken.pressure.iter_mut().enumerate() {
            *p = if k % 2 == 0 { 2.0 } else { 3.0 };
        }
        assert!((Square::pressure_scatter(&shaken) - 0.2).abs() < 1e-15);
    }
}
