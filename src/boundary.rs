//! Boundary conditions, one kind per axis and side.
//!
//! Each kind acts at one of two moments: at set-up (Morris walls create their
//! virtual particles) and after every position update (periodic axes wrap).
//! A kind a scene does not use costs nothing in the pair loops: walls are
//! ordinary rows of the particle arrays and periodicity lives in the cell list.

use crate::math::{Vector, AXIS_NAMES};
use crate::particles::{Kind, NewParticle, Particles};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// What happens at one side of one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryKind {
    /// Gas–vacuum: nothing special, particles may leave.
    #[default]
    Free,
    /// Particles leaving re-enter at the opposite side; pairs interact through
    /// the boundary (the seed's modified search, eq. 26, in the cell list).
    Periodic,
    /// Morris wall: fixed virtual particles outside the box that take part in
    /// the sums, zero velocity, density and energy evolving as for gas.
    MorrisWall,
}

/// Which side of an axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Low,
    High,
}

/// The boundary kinds of a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundaries<const D: usize> {
    pub low: [BoundaryKind; D],
    pub high: [BoundaryKind; D],
}

impl<const D: usize> Default for Boundaries<D> {
    fn default() -> Self {
        Boundaries {
            low: [BoundaryKind::Free; D],
            high: [BoundaryKind::Free; D],
        }
    }
}

impl<const D: usize> Boundaries<D> {
    pub fn get(&self, axis: usize, side: Side) -> BoundaryKind {
        match side {
            Side::Low => self.low[axis],
            Side::High => self.high[axis],
        }
    }
    pub fn set(&mut self, axis: usize, side: Side, kind: BoundaryKind) {
        match side {
            Side::Low => self.low[axis] = kind,
            Side::High => self.high[axis] = kind,
        }
    }
    /// Axes on which pairs interact through the boundary.
    pub fn wrapping(&self) -> [bool; D] {
        std::array::from_fn(|a| self.low[a] == BoundaryKind::Periodic)
    }
    pub fn has_walls(&self) -> bool {
        self.low.iter().chain(&self.high).any(|k| *k == BoundaryKind::MorrisWall)
    }

    /// Refuse contradictory settings, naming the scene key `boundary.<axis>`.
    pub fn validate(&self) -> Result<()> {
        for a in 0..D {
            let (lo, hi) = (self.low[a], self.high[a]);
            if (lo == BoundaryKind::Periodic) != (hi == BoundaryKind::Periodic) {
                return Err(Error::scene(
                    format!("boundary.{}", AXIS_NAMES[a]),
                    "periodic must be set on both sides of an axis",
                ));
            }
        }
        Ok(())
    }

    /// Map positions on periodic axes back into [lo, hi).
    pub fn wrap(&self, position: &mut [Vector<D>], lo: &Vector<D>, hi: &Vector<D>) {
        let wrap = self.wrapping();
        if !wrap.iter().any(|&w| w) {
            return;
        }
        for x in position.iter_mut() {
            for a in 0..D {
                if wrap[a] && (x[a] < lo[a] || x[a] >= hi[a]) {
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
}

/// Create the Morris wall particles: the gas within `depth` of each wall side
/// is mirrored across the wall. For gas on a lattice (the scenes') this
/// continues the lattice outside the box, layer by layer; axes are treated in
/// turn, so corners between two walls are filled too. Wall particles take the
/// mirrored gas particle's mass, density, energy and h, with zero velocity.
/// Returns the number of particles created.
pub fn create_morris_walls<const D: usize>(
    particles: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    depth: f64,
    next_id: &mut u64,
) -> usize {
    let before = particles.len();
    for a in 0..D {
        for side in [Side::Low, Side::High] {
            if boundaries.get(a, side) != BoundaryKind::MorrisWall {
                continue;
            }
            let wall = match side {
                Side::Low => lo[a],
                Side::High => hi[a],
            };
            let n = particles.len();
            for i in 0..n {
                let x = particles.position[i];
                let inside = match side {
                    Side::Low => x[a] - wall,
                    Side::High => wall - x[a],
                };
                if inside < 0.0 || inside >= depth {
                    continue;
                }
                let mut y = x;
                y[a] = 2.0 * wall - x[a];
                particles.push(
                    *next_id,
                    NewParticle {
                        kind: Kind::MorrisWall,
                        position: y,
                        velocity: Vector::<D>::zeros(),
                        mass: particles.mass[i],
                        density: particles.density[i],
                        internal_energy: particles.internal_energy[i],
                        smoothing_length: particles.smoothing_length[i],
                    },
                );
                *next_id += 1;
            }
        }
    }
    particles.len() - before
}
