//! Noh's implosion (Noh 1987): cold gas of density ρ0 moving at speed u0
//! towards the centre (a plane, ν = 1; a line, ν = 2; a point, ν = 3). A
//! shock leaves the centre at D = (γ − 1) u0 / 2. Inside it the gas is at
//! rest with ρ = ρ0 ((γ + 1)/(γ − 1))^ν and specific internal energy u0²/2;
//! outside it still falls in, compressed by the convergence alone:
//! ρ = ρ0 (1 + u0 t / r)^(ν − 1), p = 0.

use super::State;
use crate::{Error, Result};

/// Noh's problem for one γ, dimension, density and infall speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noh {
    pub gamma: f64,
    pub dimension: usize,
    pub density: f64,
    pub speed: f64,
}

impl Noh {
    /// Gas of density `density` falling in at `speed` (both > 0).
    pub fn new(gamma: f64, dimension: usize, density: f64, speed: f64) -> Result<Self> {
        super::check_gas(gamma, dimension)?;
        for (name, v) in [("density", density), ("speed", speed)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::arg(name, format!("must be positive, got {v}")));
            }
        }
        Ok(Noh {
            gamma,
            dimension,
            density,
            speed,
        })
    }

    /// The shock's distance from the centre at time t.
    pub fn shock_radius(&self, t: f64) -> f64 {
        0.5 * (self.gamma - 1.0) * self.speed * t
    }

    /// The density of the shocked gas, ρ0 ((γ + 1)/(γ − 1))^ν (4, 16, 64 ρ0
    /// for γ = 5/3).
    pub fn shocked_density(&self) -> f64 {
        self.density * ((self.gamma + 1.0) / (self.gamma - 1.0)).powi(self.dimension as i32)
    }

    /// Density, radial velocity (negative: inwards) and pressure at
    /// distance `r` from the centre at time `t`.
    pub fn sample(&self, r: f64, t: f64) -> State {
        if r < self.shock_radius(t) {
            let density = self.shocked_density();
            State {
                density,
                velocity: 0.0,
                pressure: (self.gamma - 1.0) * density * 0.5 * self.speed * self.speed,
            }
        } else {
            State {
                density: self.density * (1.0 + self.speed * t / r).powi(self.dimension as i32 - 1),
                velocity: -self.speed,
                pressure: 0.0,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plateaus_are_4_16_64_and_the_shock_conserves_mass_momentum_and_energy() {
        for (dimension, plateau) in [(1, 4.0), (2, 16.0), (3, 64.0)] {
            let noh = Noh::new(5.0 / 3.0, dimension, 1.0, 1.0).unwrap();
            let t = 0.6;
            let rs = noh.shock_radius(t);
            assert!((rs - 0.2).abs() < 1e-15, "t/3");
            let (inside, outside) = (
                noh.sample(rs * (1.0 - 1e-12), t),
                noh.sample(rs * (1.0 + 1e-12), t),
            );
            assert!((inside.density - plateau).abs() < 1e-12);
            // Rankine–Hugoniot in the shock's frame (speed D outwards).
            let d = 0.5 * (noh.gamma - 1.0) * noh.speed;
            let (r1, u1, p1) = (outside.density, outside.velocity - d, outside.pressure);
            let (r2, u2, p2) = (inside.density, inside.velocity - d, inside.pressure);
            let e = |q: &State| q.pressure / ((noh.gamma - 1.0) * q.density);
            let mass = (r1 * u1, r2 * u2);
            let momentum = (r1 * u1 * u1 + p1, r2 * u2 * u2 + p2);
            let energy = (
                r1 * u1 * (e(&outside) + 0.5 * u1 * u1) + p1 * u1,
                r2 * u2 * (e(&inside) + 0.5 * u2 * u2) + p2 * u2,
            );
            for (a, b) in [mass, momentum, energy] {
                assert!((a - b).abs() < 1e-9 * a.abs(), "{dimension}D: {a} vs {b}");
            }
        }
        assert!(Noh::new(5.0 / 3.0, 2, 1.0, 0.0).is_err());
    }
}
