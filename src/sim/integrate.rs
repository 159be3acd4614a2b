//! The step (seed eqs. 13–24): rates at state n → Δt → predicted state →
//! derived state → rates again → average (RK2) → boundaries act → derived
//! state. A step that fails puts back the state it started from.

use super::{Sim, Stage, StepInfo, TimestepLimiter};
use std::time::Instant;
use crate::hydro::{Neighbourhood, Rates};
use crate::math::Vector;
use crate::parallel::Exec;
use crate::{Error, Result};

/// How often (in steps) the particle arrays are reordered by cell.
const REORDER_EVERY: u64 = 16;

impl<const D: usize> Sim<D> {
    /// One step of the scheme (eqs. 13–24).
    pub fn step(&mut self) -> Result<StepInfo> {
        self.step_until(f64::INFINITY)
    }

    /// One step, shortened if needed so as not to pass `t_limit`.
    pub fn step_until(&mut self, t_limit: f64) -> Result<StepInfo> {
        let clock = Instant::now();
        let result = self.step_rk2(t_limit);
        self.timings.total += clock.elapsed().as_secs_f64();
        result
    }

    /// The RK2 step of eqs. 13–21 (see [`Sim::step_until`]).
    fn step_rk2(&mut self, t_limit: f64) -> Result<StepInfo> {
        self.prepare()?;
        if t_limit.is_nan() || t_limit <= self.time {
            return Err(Error::arg(
                "t_limit",
                format!("{t_limit} is not after t = {}", self.time),
            ));
        }
        if self.steps % REORDER_EVERY == REORDER_EVERY - 1 {
            self.reorder()?;
        }
        let n = self.particles.len();
        self.rates.resize(n, Rates::default());
        self.k1.resize(n, Rates::default());
        self.save();
        self.evaluate_rates(self.time)?;
        let (mut dt, mut limiter, criteria) = self.timestep();
        if self.time + dt >= t_limit {
            dt = t_limit - self.time;
            limiter = TimestepLimiter::Output;
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::Unstable {
                time: self.time,
                particle: None,
                quantity: "time_step",
                value: dt,
            });
        }
        let n = Neighbourhood {
            exec: Exec::new(&self.pool, self.particles.len()),
            pairs: &self.pairs,
            geometry: &self.geometry,
        };
        self.scheme.after_timestep(&n, &mut self.particles, dt);
        std::mem::swap(&mut self.k1, &mut self.rates);
        self.advance_stage(dt, false);
        self.boundaries.wrap(&mut self.particles.position);
        if let Err(e) = self.derive() {
            self.restore();
            return Err(e);
        }
        if let Err(e) = self.evaluate_rates(self.time + dt) {
            self.restore();
            return Err(e);
        }
        self.advance_stage(dt, true);
        let clock = Instant::now();
        let (reflected, events) =
            self.boundaries
                .after_step(&mut self.particles, &mut self.gas, &mut self.next_id);
        self.timings.add(Stage::Boundaries, clock);
        self.boundaries.wrap(&mut self.particles.position);
        if self.gas == 0 {
            self.restore();
            return Err(Error::NotReady(format!(
                "the step to t = {} would leave no gas particles in the box",
                self.time + dt
            )));
        }
        if let Err(e) = self.derive() {
            self.restore();
            return Err(e);
        }
        self.time = if limiter == TimestepLimiter::Output {
            t_limit
        } else {
            self.time + dt
        };
        self.steps += 1;
        self.reflections.count += reflected.count;
        self.reflections.deepest = self.reflections.deepest.max(reflected.deepest);
        self.created += events.created as u64;
        self.removed += events.removed as u64;
        Ok(StepInfo {
            time: self.time,
            dt,
            step: self.steps,
            limiter,
            particle_count: self.gas,
            created: events.created,
            removed: events.removed,
            max_mu: criteria.max_mu,
            max_signal_speed: criteria.max_signal_speed,
            dt_force: criteria.dt_force,
            dt_courant: criteria.dt_courant,
        })
    }

    /// Step until t = `t_end` exactly (the last step is shortened). Returns the
    /// last step's info, or `None` if already there.
    pub fn advance_to(&mut self, t_end: f64) -> Result<Option<StepInfo>> {
        let mut last = None;
        while self.time < t_end {
            last = Some(self.step_until(t_end)?);
        }
        Ok(last)
    }

    /// The rates at the current state (time `time`) into `self.rates`: the
    /// scheme's force pass, the boundaries' forces, the external
    /// acceleration if there is one; refuses a non-finite external acceleration.
    fn evaluate_rates(&mut self, time: f64) -> Result<()> {
        let n = Neighbourhood {
            exec: Exec::new(&self.pool, self.particles.len()),
            pairs: &self.pairs,
            geometry: &self.geometry,
        };
        let roles = self
            .boundaries
            .roles(&self.particles, self.gas, &mut self.roles);
        let clock = Instant::now();
        self.scheme
            .forces(&n, &self.particles, roles, &mut self.rates);
        self.timings.add(Stage::Rates, clock);
        self.timings.force_evaluations += 1;
        let clock = Instant::now();
        let exec = Exec::new(&self.pool, self.gas);
        self.boundaries.add_forces(
            exec,
            &self.particles,
            &self.cells,
            &mut self.rates[..self.gas],
        );
        self.timings.add(Stage::Boundaries, clock);
        let Some(external) = self.external.as_mut() else {
            return Ok(());
        };
        let gas = self.gas;
        let out = &mut self.external_out;
        out.clear();
        out.resize(gas, Vector::<D>::zeros());
        external.accelerations(time, &self.particles.position[..gas], out);
        for (i, a) in out.iter().enumerate() {
            if let Some(&value) = a.iter().find(|v| !v.is_finite()) {
                return Err(Error::Unstable {
                    time,
                    particle: Some(self.particles.id[i]),
                    quantity: "external_acceleration",
                    value,
                });
            }
            self.rates[i].acceleration += a;
        }
        Ok(())
    }

    fn save(&mut self) {
        self.saved.clone_from(&self.particles);
        self.saved_gas = self.gas;
    }

    /// Put back the state saved at the start of the step.
    fn restore(&mut self) {
        self.particles.clone_from(&self.saved);
        self.gas = self.saved_gas;
        // The cell list must describe the restored positions.
        let _ = self.rebuild_cells();
    }

    /// One RK2 stage update from the saved state: predictor (rates k1) or
    /// corrector (average of k1 and k2, positions with the mean of the start
    /// and predicted velocities), eqs. 13–21. Density is integrated only when
    /// the scheme does not sum it.
    fn advance_stage(&mut self, dt: f64, corrector: bool) {
        let continuity = !self.scheme.sums_density();
        let exec = Exec::new(&self.pool, self.particles.len());
        let p = &mut self.particles;
        let s = &self.saved;
        let (k1, k2) = (&self.k1, &self.rates);
        let half = 0.5 * dt;
        let kind = &p.kind;
        exec.for_each2(&mut p.position, &mut p.velocity, |i, x, v| {
            if !kind[i].is_gas() {
                if kind[i].drifts() {
                    // Flow buffers move with their constant velocity.
                    *x = s.position[i] + s.velocity[i] * dt;
                }
                return;
            }
            if corrector {
                *x = s.position[i] + (s.velocity[i] + *v) * half;
                *v = s.velocity[i] + (k1[i].acceleration + k2[i].acceleration) * half;
            } else {
                *x = s.position[i] + s.velocity[i] * dt;
                *v = s.velocity[i] + k1[i].acceleration * dt;
            }
        });
        exec.for_each2(&mut p.internal_energy, &mut p.density, |i, e, rho| {
            if !kind[i].evolves() {
                return;
            }
            if corrector {
                *e = s.internal_energy[i] + (k1[i].energy_rate + k2[i].energy_rate) * half;
                if continuity {
                    *rho = s.density[i] + (k1[i].density_rate + k2[i].density_rate) * half;
                }
            } else {
                *e = s.internal_energy[i] + k1[i].energy_rate * dt;
                if continuity {
                    *rho = s.density[i] + k1[i].density_rate * dt;
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use crate::boundary::Boundaries;
    use crate::domain::Domain;
    use crate::eos::IdealGas;
    use crate::hydro::SchemeConfig;
    use crate::math::Vector;
    use crate::potential::Uniform;
    use crate::sim::{Sim, TimestepLimiter};
    use crate::Error;

    /// One gas particle alone: no pair forces, only what is switched on.
    fn lonely(velocity: f64) -> Sim<1> {
        let domain = Domain::new(Vector::<1>::new(-10.0), Vector::<1>::new(10.0)).unwrap();
        let gas = IdealGas::new(1.4).unwrap();
        let mut sim =
            Sim::new(gas, domain, Boundaries::default(), SchemeConfig::default()).unwrap();
        sim.add_gas(
            Vector::<1>::new(0.0),
            Vector::<1>::new(velocity),
            1.0,
            1.0,
            1.0,
        )
        .unwrap();
        sim
    }

    #[test]
    fn rk2_is_exact_for_a_constant_acceleration_and_lands_on_the_limit() {
        let mut sim = lonely(0.5);
        sim.set_external_acceleration(Some(Box::new(Uniform(Vector::<1>::new(-2.0)))));
        let info = sim.step_until(0.01).unwrap();
        assert_eq!(info.limiter, TimestepLimiter::Output);
        assert_eq!(sim.time(), 0.01);
        let t = 0.01;
        let p = sim.particles();
        assert!((p.position[0][0] - (0.5 * t - t * t)).abs() < 1e-15);
        assert!((p.velocity[0][0] - (0.5 - 2.0 * t)).abs() < 1e-15);
        assert_eq!(p.internal_energy[0], 1.0, "no neighbours, no heating");
        assert!(sim.step_until(0.01).is_err(), "the limit must lie ahead");
    }

    #[test]
    fn a_failed_step_keeps_the_state_it_started_from() {
        struct Nan;
        impl crate::potential::ExternalAcceleration<1> for Nan {
            fn accelerations(&mut self, _t: f64, _x: &[Vector<1>], out: &mut [Vector<1>]) {
                out.fill(Vector::<1>::new(f64::NAN));
            }
        }
        let mut sim = lonely(0.0);
        sim.set_external_acceleration(Some(Box::new(Nan)));
        sim.prepare().unwrap();
        let before = sim.snapshot();
        match sim.step() {
            Err(Error::Unstable {
                particle, quantity, ..
            }) => {
                assert_eq!(particle, Some(0));
                assert_eq!(quantity, "external_acceleration");
            }
            other => panic!("expected an unstable step, got {other:?}"),
        }
        assert_eq!(sim.snapshot(), before);
        assert_eq!(sim.steps(), 0);
    }
}
