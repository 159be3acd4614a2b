//! The step (seed eqs. 13–24): rates at state n → Δt → predicted state →
//! derived state → rates again → average (RK2) → boundaries act → derived
//! state. A step that fails puts back the state it started from. The
//! leapfrog ([`super::leapfrog`]) shares the pieces.

use super::{Sim, Stage, StepInfo, TimestepLimiter};
use crate::boundary::{BoundaryEvents, Reflections};
use crate::hydro::{Integrator, Neighbourhood, Rates, TimestepCriteria};
use crate::math::Vector;
use crate::parallel::Exec;
use crate::{Error, Result};
use std::time::Instant;

/// How often (in steps) the particle arrays are reordered by cell.
pub(super) const REORDER_EVERY: u64 = 16;

impl<const D: usize> Sim<D> {
    /// One step of the scheme (eqs. 13–24).
    pub fn step(&mut self) -> Result<StepInfo> {
        self.step_until(f64::INFINITY)
    }

    /// One step, shortened if needed so as not to pass `t_limit`.
    pub fn step_until(&mut self, t_limit: f64) -> Result<StepInfo> {
        if self.external_expected {
            return Err(Error::NotReady(
                "resumed from a checkpoint written with an external acceleration: \
                 set it again before stepping"
                    .into(),
            ));
        }
        // Preparing times itself (it may also be called on its own).
        self.prepare()?;
        let clock = Instant::now();
        let result = match self.scheme.config().integrator {
            Integrator::Rk2 => self.step_rk2(t_limit),
            Integrator::Kdk => self.step_kdk(t_limit),
        };
        self.timings.total += clock.elapsed().as_secs_f64();
        if let Err(e) = &result {
            self.abandon(e);
        }
        result
    }

    /// The RK2 step of eqs. 13–21 (see [`Sim::step_until`]).
    fn step_rk2(&mut self, t_limit: f64) -> Result<StepInfo> {
        self.begin_step(t_limit)?;
        if self.steps % REORDER_EVERY == REORDER_EVERY - 1 {
            if let Err(e) = self.reorder() {
                // The same state in another row order, the lists unbuilt:
                // the next step derives it afresh.
                self.prepared = false;
                return Err(e);
            }
        }
        self.save();
        self.evaluate_rates(self.time)?;
        let (dt, limiter, criteria) = self.choose_timestep(t_limit)?;
        std::mem::swap(&mut self.k1, &mut self.rates);
        self.advance_stage(dt, Update::Predict);
        self.boundaries.wrap(&mut self.particles.position);
        if let Err(e) = self.exchange().and_then(|()| self.derive()) {
            self.restore();
            return Err(e);
        }
        if let Err(e) = self.evaluate_rates(self.time + dt) {
            self.restore();
            return Err(e);
        }
        self.advance_stage(dt, Update::Correct);
        let (reflected, events) = self.boundaries_after_step()?;
        if let Err(e) = self.exchange().and_then(|()| self.derive()) {
            self.restore();
            return Err(e);
        }
        Ok(self.end_step(t_limit, dt, limiter, criteria, reflected, events))
    }

    /// What every step does first, once [`Sim::step_until`] has prepared
    /// the initial state: `t_limit` checked, room in every per-row buffer
    /// (the step's one capacity check: [`crate::Error::OutOfMemory`] before
    /// anything moved), the rate buffers sized to the rows.
    pub(super) fn begin_step(&mut self, t_limit: f64) -> Result<()> {
        if t_limit.is_nan() || t_limit <= self.time {
            return Err(Error::arg(
                "t_limit",
                format!("{t_limit} is not after t = {}", self.time),
            ));
        }
        let n = self.particles.len();
        self.reserve_rows(n, 0)?;
        self.rates.resize(n, Rates::default());
        self.k1.resize(n, Rates::default());
        Ok(())
    }

    /// Δt from the rates in `self.rates` (eqs. 22–24), shortened to land
    /// on `t_limit`; a Δt that is not a positive number stops the run.
    /// Then the scheme's per-step update (a viscosity switch's α over Δt).
    pub(super) fn choose_timestep(
        &mut self,
        t_limit: f64,
    ) -> Result<(f64, TimestepLimiter, TimestepCriteria)> {
        let (mut dt, mut limiter, criteria) = self.timestep()?;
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
        Ok((dt, limiter, criteria))
    }

    /// The boundaries act after the step (walls mirror, flows create and
    /// remove), positions are wrapped; a step that would leave no gas is
    /// undone.
    pub(super) fn boundaries_after_step(&mut self) -> Result<(Reflections, BoundaryEvents)> {
        let clock = Instant::now();
        let acted = self
            .boundaries
            .after_step(&mut self.particles, &mut self.gas);
        self.timings.add(Stage::Boundaries, clock);
        let (reflected, events) = match acted {
            Ok(acted) => acted,
            Err(e) => {
                // Out of memory for the particles an inflow creates, or
                // out of ids (flow::ID_GENERATION).
                self.restore();
                return Err(e);
            }
        };
        self.boundaries.wrap(&mut self.particles.position);
        if self.gas == 0 {
            let t = self.time;
            self.restore();
            return Err(Error::NotReady(format!(
                "the step from t = {t} would leave no gas particles in the box"
            )));
        }
        Ok((reflected, events))
    }

    /// The bookkeeping of a completed step and its [`StepInfo`].
    pub(super) fn end_step(
        &mut self,
        t_limit: f64,
        dt: f64,
        limiter: TimestepLimiter,
        criteria: TimestepCriteria,
        reflected: Reflections,
        events: BoundaryEvents,
    ) -> StepInfo {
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
        StepInfo {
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
        }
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
    pub(super) fn evaluate_rates(&mut self, time: f64) -> Result<()> {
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
        self.timings.force_entries += self.pairs.total() as u64;
        let clock = Instant::now();
        let exec = Exec::new(&self.pool, self.gas);
        self.boundaries
            .add_forces(exec, &self.particles, &mut self.rates[..self.gas]);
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

    pub(super) fn save(&mut self) {
        self.saved.clone_from(&self.particles);
        self.saved_gas = self.gas;
    }

    /// Put back the state saved at the start of the step.
    pub(super) fn restore(&mut self) {
        self.particles.clone_from(&self.saved);
        self.gas = self.saved_gas;
        self.rates_valid = false;
        // The cell list must describe the restored positions; if the lists
        // cannot be had (memory), the next step derives the state afresh.
        if self.rebuild_cells().is_err() {
            self.prepared = false;
        }
    }

    /// One update from the saved state with the rates k1 (of the start of
    /// the step) and, correcting, k2 (of the predicted state): eqs. 13–21.
    /// Density is integrated only when the scheme does not sum it.
    pub(super) fn advance_stage(&mut self, dt: f64, update: Update) {
        let continuity = !self.scheme.sums_density();
        let exec = Exec::new(&self.pool, self.particles.len());
        let p = &mut self.particles;
        let s = &self.saved;
        let (k1, k2) = (&self.k1, &self.rates);
        let half = 0.5 * dt;
        let kind = &p.kind;
        let corrector = matches!(update, Update::Correct | Update::Kick);
        exec.for_each2(&mut p.position, &mut p.velocity, |i, x, v| {
            if !kind[i].is_gas() {
                if kind[i].drifts() {
                    // Flow buffers move with their constant velocity.
                    *x = s.position[i] + s.velocity[i] * dt;
                }
                return;
            }
            *x = match update {
                Update::Predict => s.position[i] + s.velocity[i] * dt,
                // x_n + v_n Δt + a_n Δt²/2, where RK2's corrector puts it;
                // the kick computes the same bits again, unwrapped, so the
                // boundaries see what crossed a side.
                Update::Drift | Update::Kick => {
                    s.position[i] + (s.velocity[i] + k1[i].acceleration * half) * dt
                }
                Update::Correct => s.position[i] + (s.velocity[i] + *v) * half,
            };
            *v = if corrector {
                s.velocity[i] + (k1[i].acceleration + k2[i].acceleration) * half
            } else {
                s.velocity[i] + k1[i].acceleration * dt
            };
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

/// The updates of a step, from the state saved at its start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Update {
    /// RK2's predictor: x_n + v_n Δt, v_n + a_n Δt, E and ρ likewise.
    Predict,
    /// RK2's corrector: the mean of the start and predicted velocities
    /// moves the positions, the mean of the two rates the rest.
    Correct,
    /// The leapfrog's drift: positions to x_n + v_n Δt + a_n Δt²/2 (their
    /// final value), velocity, E and ρ predicted as in `Predict`.
    Drift,
    /// The leapfrog's closing kick: velocity, E and ρ as in `Correct`; the
    /// positions the drift's, bit for bit (before wrapping).
    Kick,
}

#[cfg(test)]
mod tests {
    use crate::boundary::Boundaries;
    use crate::domain::Domain;
    use crate::eos::IdealGas;
    use crate::hydro::{Integrator, SchemeConfig};
    use crate::math::Vector;
    use crate::potential::Uniform;
    use crate::sim::{Sim, TimestepLimiter};
    use crate::Error;

    /// One gas particle alone: no pair forces, only what is switched on.
    fn lonely(velocity: f64) -> Sim<1> {
        lonely_with(velocity, Integrator::Rk2)
    }

    fn lonely_with(velocity: f64, integrator: Integrator) -> Sim<1> {
        let domain = Domain::new(Vector::<1>::new(-10.0), Vector::<1>::new(10.0)).unwrap();
        let gas = IdealGas::new(1.4).unwrap();
        let scheme = SchemeConfig {
            integrator,
            ..SchemeConfig::default()
        };
        let mut sim = Sim::new(gas, domain, Boundaries::default(), scheme).unwrap();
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
    fn the_leapfrog_is_exact_for_a_constant_acceleration_too() {
        let mut sim = lonely_with(0.5, Integrator::Kdk);
        sim.set_external_acceleration(Some(Box::new(Uniform(Vector::<1>::new(-2.0)))));
        for t in [0.01, 0.02, 0.03] {
            sim.step_until(t).unwrap();
        }
        let t = 0.03;
        let p = sim.particles();
        assert!((p.position[0][0] - (0.5 * t - t * t)).abs() < 1e-15);
        assert!((p.velocity[0][0] - (0.5 - 2.0 * t)).abs() < 1e-15);
        // Rates kept from step to step: one evaluation a step after the first.
        assert_eq!(sim.timings().force_evaluations, 4);
    }

    #[test]
    fn a_failed_step_keeps_the_state_it_started_from() {
        a_failed_step_keeps_the_state_with(Integrator::Rk2);
        a_failed_step_keeps_the_state_with(Integrator::Kdk);
    }

    fn a_failed_step_keeps_the_state_with(integrator: Integrator) {
        // Finite at t = 0, NaN after: the step fails in its second
        // evaluation, after the state has moved.
        struct Nan;
        impl crate::potential::ExternalAcceleration<1> for Nan {
            fn accelerations(&mut self, t: f64, _x: &[Vector<1>], out: &mut [Vector<1>]) {
                out.fill(Vector::<1>::new(if t > 0.0 { f64::NAN } else { 1.0 }));
            }
        }
        let mut sim = lonely_with(0.5, integrator);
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
        assert_eq!(sim.snapshot(), before, "{integrator:?}");
        assert_eq!(sim.steps(), 0);
    }
}
