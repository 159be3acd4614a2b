//! The kick–drift–kick leapfrog ([`crate::hydro::Integrator::Kdk`]): one
//! force evaluation a step. From the rates a_n kept from the last step:
//! positions drift to x_n + v_n Δt + a_n Δt²/2 with velocity, energy (and
//! ρ with the continuity equation) predicted from a_n; the state is
//! derived there and the rates a_{n+1} evaluated; the closing kick gives
//! v, E (and ρ) the mean of a_n and a_{n+1} over Δt, as RK2's corrector.
//! The positions, and so ρ and h, do not change in the kick: only the
//! equation of state is brought up to date, and a_{n+1} is the next step's
//! a_n. A step in which the boundaries mirror, create or remove particles
//! makes the next one evaluate its rates afresh; the rows are reordered
//! between a drift and its evaluation, with the saved state and a_n.

use super::integrate::{Update, REORDER_EVERY};
use super::{Sim, StepInfo};
use crate::Result;

impl<const D: usize> Sim<D> {
    /// One leapfrog step (see the module doc).
    pub(super) fn step_kdk(&mut self, t_limit: f64) -> Result<StepInfo> {
        self.begin_step(t_limit)?;
        self.save();
        if !self.rates_valid {
            self.evaluate_rates(self.time)?;
        }
        self.rates_valid = false;
        let (dt, limiter, criteria) = self.choose_timestep(t_limit)?;
        std::mem::swap(&mut self.k1, &mut self.rates);
        self.advance_stage(dt, Update::Drift);
        if self.steps % REORDER_EVERY == REORDER_EVERY - 1 {
            self.reorder_drifted();
        }
        self.boundaries.wrap(&mut self.particles.position);
        if let Err(e) = self.derive() {
            self.restore();
            return Err(e);
        }
        if let Err(e) = self.evaluate_rates(self.time + dt) {
            self.restore();
            return Err(e);
        }
        self.advance_stage(dt, Update::Kick);
        let (reflected, events) = self.boundaries_after_step()?;
        let rows_changed = reflected.count > 0 || events.created > 0 || events.removed > 0;
        let derived = if rows_changed {
            self.derive()
        } else {
            self.after_kick()
        };
        if let Err(e) = derived {
            self.restore();
            return Err(e);
        }
        self.rates_valid = !rows_changed;
        Ok(self.end_step(t_limit, dt, limiter, criteria, reflected, events))
    }

    /// Rows reordered by cell between the drift and the evaluation, the
    /// saved state and the rates a_n with them, so that the kick finds
    /// them in the new order and no step evaluates its rates afresh for
    /// it (the derive that follows rebuilds the lists).
    fn reorder_drifted(&mut self) {
        self.sort_rows_by_cell();
        self.saved.permute(&self.order, &mut self.permute);
        let (k1, scratch) = (&self.k1, &mut self.rates);
        scratch.clear();
        scratch.extend(self.order.iter().map(|&o| k1[o as usize]));
        std::mem::swap(&mut self.k1, &mut self.rates);
    }
}
