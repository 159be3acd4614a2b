//! Relaxing a start towards a glass: damped steps of the scheme in which
//! every gas particle has the pressure p_i = ρ_i / ρ_t(x_i) (a specific
//! energy E_i = 1/((γ − 1) ρ_t(x_i)) set afresh before each step, the
//! velocities set to zero), so that the pressure forces push the gas from
//! where its summed density is above the target ρ_t towards where it is
//! below, until p is uniform, that is, until ρ_i = ρ_t(x_i) (the constant
//! is 1 when the particles' masses add up to ∫ρ_t). Each step moves a
//! particle along its pressure acceleration a by 0.3 h² a/c² (at most
//! 0.1 h; c² = γ p/ρ): short-wave errors go in a few steps, a long wave
//! in about (λ/h)² steps. What stays is the kernel's own smoothing of
//! features not much wider than it. The same neighbour search, kernel and boundaries as the
//! run, so periodic sides and walls hold the gas as they will in the run.
//! What a lattice cannot give — a relaxed arrangement at a density jump
//! between two lattices, or a density that varies smoothly with equal
//! masses — comes from here (Arth et al. 2019 and Diehl et al. 2015 give
//! other ways to the same end).

use super::Sim;
use crate::math::Vector;
use crate::{Error, Result};

/// The displacement of a relaxation step over h² a/c².
const SHIFT: f64 = 0.3;
/// The longest displacement of a step, over h.
const MAX_SHIFT: f64 = 0.1;

/// How far a relaxation took the gas towards its target density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relaxation {
    /// Damped steps taken.
    pub iterations: usize,
    /// The root mean square of ρ_i/ρ_t(x_i) − 1 over the gas at the start.
    pub misfit_before: f64,
    /// The same after the last step.
    pub misfit_after: f64,
}

impl<const D: usize> Sim<D> {
    /// Relax the gas for `iterations` steps towards the arrangement whose
    /// summed density is `target` (see the module's text). Only positions
    /// change: each gas particle keeps its velocity and specific internal
    /// energy (so its density and pressure follow from where it ends), and
    /// the time and step count stay. Flow sides that create or remove
    /// particles (inflow, outflow, recycle) are refused: the relaxed gas
    /// would not be the gas that was given.
    pub fn relax(
        &mut self,
        target: &dyn Fn(&Vector<D>) -> f64,
        iterations: usize,
    ) -> Result<Relaxation> {
        use crate::boundary::BoundaryKind::{Inflow, Outflow, Recycle};
        if self.is_partitioned() {
            return Err(Error::arg(
                "relax",
                "relax the gas before it is split across ranks (one part relaxes alone)",
            ));
        }
        let b = &self.boundaries.kinds;
        if [Inflow, Outflow, Recycle].into_iter().any(|k| b.any(k)) {
            return Err(Error::arg(
                "relax",
                "cannot relax gas between inflow, outflow or recycle sides",
            ));
        }
        self.prepare()?;
        let misfit_before = self.misfit(target)?;
        let gm1 = self.eos.gamma - 1.0;
        // The rows stay in place from here (no reordering, no events).
        let kept: Vec<(Vector<D>, f64)> = (0..self.gas)
            .map(|i| {
                (
                    self.particles.velocity[i],
                    self.particles.internal_energy[i],
                )
            })
            .collect();
        let moved = self.relax_steps(target, iterations, gm1);
        for (i, (v, e)) in kept.into_iter().enumerate() {
            self.particles.velocity[i] = v;
            self.particles.internal_energy[i] = e;
        }
        moved?;
        // The summed density does not depend on the energy.
        self.derive()?;
        self.rates_valid = false;
        let misfit_after = self.misfit(target)?;
        Ok(Relaxation {
            iterations,
            misfit_before,
            misfit_after,
        })
    }

    /// The steps of [`Sim::relax`] (the velocities and energies are its to
    /// put back, also when a step fails).
    fn relax_steps(
        &mut self,
        target: &dyn Fn(&Vector<D>) -> f64,
        iterations: usize,
        gm1: f64,
    ) -> Result<()> {
        for _ in 0..iterations {
            let p = &mut self.particles;
            for i in 0..self.gas {
                p.velocity[i] = Vector::<D>::zeros();
                p.internal_energy[i] = 1.0 / (gm1 * target(&p.position[i]));
            }
            self.derive()?;
            self.evaluate_rates(self.time)?;
            let p = &mut self.particles;
            for i in 0..self.gas {
                let h = p.smoothing_length[i];
                let mut d = self.rates[i].acceleration * (SHIFT * h * h / p.sound_speed[i].powi(2));
                let length = d.norm();
                if length > MAX_SHIFT * h {
                    d *= MAX_SHIFT * h / length;
                }
                p.position[i] += d;
            }
            self.boundaries
                .after_step(&mut self.particles, &mut self.gas)?;
            self.boundaries.wrap(&mut self.particles.position);
        }
        Ok(())
    }

    /// The root mean square of ρ_i/ρ_t(x_i) − 1 over the gas; a target that
    /// is not a positive number is refused with the position.
    fn misfit(&self, target: &dyn Fn(&Vector<D>) -> f64) -> Result<f64> {
        let p = &self.particles;
        let mut sum = 0.0;
        for i in 0..self.gas {
            let t = target(&p.position[i]);
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::arg(
                    "relax",
                    format!(
                        "the target density at {:?} is {t}, not a positive number",
                        p.position[i].as_slice()
                    ),
                ));
            }
            sum += (p.density[i] / t - 1.0).powi(2);
        }
        Ok((sum / self.gas.max(1) as f64).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{Boundaries, BoundaryKind};
    use crate::domain::Domain;
    use crate::eos::IdealGas;
    use crate::hydro::SchemeConfig;

    /// A jittered periodic lattice in 2D relaxes to a uniform density, and
    /// a lattice of one spacing relaxes to a density that varies smoothly.
    fn periodic_square(n: usize, jitter: f64) -> Sim<2> {
        let mut b = Boundaries::<2>::default();
        for a in 0..2 {
            b.low[a] = BoundaryKind::Periodic;
            b.high[a] = BoundaryKind::Periodic;
        }
        let domain = Domain::new(Vector::<2>::zeros(), Vector::<2>::from_element(1.0)).unwrap();
        let mut sim = Sim::new(
            IdealGas::new(5.0 / 3.0).unwrap(),
            domain,
            b,
            SchemeConfig::default(),
        )
        .unwrap();
        let dx = 1.0 / n as f64;
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 0..n * n {
            let x = Vector::<2>::new(
                (0.5 + (k % n) as f64 + jitter * next()) * dx,
                (0.5 + (k / n) as f64 + jitter * next()) * dx,
            );
            sim.add_gas(x, Vector::<2>::zeros(), dx * dx, 1.0, 1.0)
                .unwrap();
        }
        sim
    }

    #[test]
    fn a_jittered_lattice_relaxes_to_a_uniform_density() {
        let mut sim = periodic_square(32, 0.4);
        let r = sim.relax(&|_| 1.0, 100).unwrap();
        // Measured: 0.0453 → 0.00047 in 100 steps.
        assert!(r.misfit_before > 0.04, "{r:?}");
        assert!(r.misfit_after < 0.0006, "{r:?}");
        // Only the positions moved.
        let p = sim.particles();
        assert!(p.velocity.iter().all(|v| v.norm() == 0.0));
        assert!(p.internal_energy.iter().all(|&e| e == 1.0));
        assert_eq!((sim.time(), sim.steps()), (0.0, 0));
    }

    #[test]
    fn equal_masses_relax_to_a_smooth_target() {
        // ρ_t = 1 + 0.3 sin(4π x) (a wavelength of 16 spacings, 13 h): the
        // mean is 1, as the lattice's mass. What is left is the kernel's
        // own smoothing of a wave not much longer than it (about (k h)²).
        let mut sim = periodic_square(32, 0.0);
        let target = |x: &Vector<2>| 1.0 + 0.3 * (4.0 * std::f64::consts::PI * x[0]).sin();
        let r = sim.relax(&target, 200).unwrap();
        // Measured: 0.235 → 0.0325 in 200 steps.
        assert!(r.misfit_before > 0.23, "{r:?}");
        assert!(r.misfit_after < 0.036, "{r:?}");
    }

    #[test]
    fn a_target_that_is_not_positive_is_refused() {
        let mut sim = periodic_square(8, 0.0);
        let e = sim.relax(&|_| -1.0, 1).unwrap_err().to_string();
        assert!(
            e.contains("relax") && e.contains("not a positive number"),
            "{e}"
        );
    }
}
