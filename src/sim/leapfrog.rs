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
//!
//! With the compatible energy update (`SchemeConfig::compatible_energy`,
//! after Owen 2014) E is not taken from the mean of the two dE/dt: each
//! half kick, v → v + a Δt/2, changes E_i by Δt/2 times the work rate of
//! the same pair forces at the half kick's mean velocity w = (v + v')/2
//! (the scheme's [`crate::hydro::Scheme::work_rates`]), plus the heat flow
//! of its rates. Pair by pair that is minus the kinetic energy the half
//! kick gives, Σ m (v'² − v²)/2 = Σ m a·w Δt/2: the total energy is kept
//! to round-off whatever Δt, where the mean of the rates (evaluated at the
//! predicted velocity) keeps it only to the step's truncation error.

use super::integrate::{Update, REORDER_EVERY};
use super::{Sim, Stage, StepInfo};
use crate::hydro::Neighbourhood;
use crate::math::Vector;
use crate::parallel::Exec;
use crate::Result;
use std::time::Instant;

/// Buffers of the compatible energy update.
#[derive(Clone, Debug, Default)]
pub(super) struct KickScratch<const D: usize> {
    /// Per row, the velocity u at a half kick's start and the acceleration
    /// a of the kick: w = u + c a over it.
    velocity: Vec<Vector<D>>,
    acceleration: Vec<Vector<D>>,
    /// The work rates [L(u), L(a)] of the last pass (see
    /// [`crate::hydro::Scheme::work_rates`]).
    work: Vec<[f64; 2]>,
    /// E after the step's first half kick, by row.
    half_energy: Vec<f64>,
    /// Scratch for reordering `half_energy`.
    reordered: Vec<f64>,
    /// Δt of the step whose closing half kick left `work` for the next
    /// opening one (the same rates, lists and rows).
    carried: Option<f64>,
}

impl<const D: usize> KickScratch<D> {
    /// Its per-row buffers, each to grow to room for `rows` rows, into `r`.
    pub(super) fn buffers<'a>(&'a mut self, rows: usize, r: &mut crate::memory::Reservation<'a>) {
        r.add(&mut self.velocity, rows);
        r.add(&mut self.acceleration, rows);
        r.add(&mut self.work, rows);
        r.add(&mut self.half_energy, rows);
        r.add(&mut self.reordered, rows);
    }

    /// E after the opening half kick, by row (empty when there is none).
    pub(super) fn half_energy_mut(&mut self) -> &mut Vec<f64> {
        &mut self.half_energy
    }

    /// The work rates that the last closing half kick left for the next
    /// opening one, with its Δt (`None`: the next step computes its own).
    pub(super) fn carried(&self) -> Option<(f64, &[[f64; 2]])> {
        self.carried.map(|dt| (dt, self.work.as_slice()))
    }

    /// Put back what [`KickScratch::carried`] gave.
    pub(super) fn set_carried(&mut self, carried: Option<(f64, Vec<[f64; 2]>)>) {
        match carried {
            Some((dt, work)) => {
                self.carried = Some(dt);
                self.work = work;
            }
            None => self.carried = None,
        }
    }
}

/// The two half kicks of a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum HalfKick {
    /// With a_n at x_n: v_n → v_n + a_n Δt/2.
    Opening,
    /// With a_{n+1} at x_{n+1}: on to v_{n+1}.
    Closing,
}

impl<const D: usize> Sim<D> {
    /// One leapfrog step (see the module doc).
    pub(super) fn step_kdk(&mut self, t_limit: f64) -> Result<StepInfo> {
        self.begin_step(t_limit)?;
        self.save();
        if !self.rates_valid {
            self.evaluate_rates(self.time)?;
            self.kick.carried = None;
        }
        self.rates_valid = false;
        let (dt, limiter, criteria) = self.choose_timestep(t_limit)?;
        std::mem::swap(&mut self.k1, &mut self.rates);
        let compatible = self.scheme.config().compatible();
        if compatible {
            self.compatible_energy(dt, HalfKick::Opening);
        }
        self.advance_stage(dt, Update::Drift);
        if self.steps % REORDER_EVERY == REORDER_EVERY - 1 {
            self.reorder_drifted(compatible);
        }
        self.boundaries.wrap(&mut self.particles.position);
        if let Err(e) = self.exchange().and_then(|()| self.derive()) {
            self.restore();
            return Err(e);
        }
        if let Err(e) = self.evaluate_rates(self.time + dt) {
            self.restore();
            return Err(e);
        }
        self.advance_stage(dt, Update::Kick);
        if compatible {
            self.compatible_energy(dt, HalfKick::Closing);
        }
        let rows = self.particles.len();
        let (reflected, events) = self.boundaries_after_step()?;
        // Outflow buffers that left are dropped uncounted: the row count
        // tells (the pair lists and κ must describe the rows).
        let changed_here = reflected.count > 0
            || events.created > 0
            || events.removed > 0
            || self.particles.len() != rows;
        // On one part or another: every part derives afresh, as one process would.
        let rows_changed = match self.any_part(changed_here) {
            Ok(changed) => changed,
            Err(e) => {
                self.restore();
                return Err(e);
            }
        };
        let derived = if rows_changed {
            self.exchange().and_then(|()| self.derive())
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

    /// The compatible energy of one half kick (see the module doc), from
    /// the state saved at the start of the step, the rates a_n (`k1`) and,
    /// closing, a_{n+1} (`rates`, the last force pass). Opening, E after it
    /// goes to `half_energy` (the drift predicts E for the evaluation as
    /// without the update); closing, E_{n+1} is that plus the second half
    /// kick's change.
    ///
    /// Both half kicks around x_{n+1} use the rates a_{n+1}: closing, w =
    /// v_{n+½} + a Δt_n/4; opening the next step, w = v_{n+½} + a (Δt_n/2 +
    /// Δt_{n+1}/4). One pass gives L(v_{n+½}) and L(a) for both (L is
    /// linear): the opening kick takes them over when the rates were kept.
    fn compatible_energy(&mut self, dt: f64, kick: HalfKick) {
        let clock = Instant::now();
        let n = self.particles.len();
        let exec = Exec::new(&self.pool, n);
        let (half, quarter) = (0.5 * dt, 0.25 * dt);
        let (s, p) = (&self.saved, &self.particles);
        let (k1, k2) = (&self.k1, &self.rates);
        let KickScratch {
            velocity: u,
            acceleration: a,
            work,
            half_energy,
            carried,
            ..
        } = &mut self.kick;
        // The kick's factor c of L(a), and whether the last pass serves.
        let (c, taken) = match (kick, *carried) {
            (HalfKick::Opening, Some(last_dt)) => (0.5 * last_dt + quarter, true),
            _ => (quarter, false),
        };
        if !taken {
            // u: opening v_n, closing v_{n+½} = v_n + a_n Δt/2; a: the
            // kick's rates. Rows that do not move as gas keep the velocity
            // the force pass saw.
            let rates = if kick == HalfKick::Opening { k1 } else { k2 };
            u.resize(n, Vector::<D>::zeros());
            a.resize(n, Vector::<D>::zeros());
            exec.for_each2(u, a, |i, u, a| {
                if !p.kind[i].is_gas() {
                    (*u, *a) = (p.velocity[i], Vector::<D>::zeros());
                    return;
                }
                *u = if kick == HalfKick::Opening {
                    s.velocity[i]
                } else {
                    s.velocity[i] + k1[i].acceleration * half
                };
                *a = rates[i].acceleration;
            });
            let roles = self.boundaries.roles(p, self.gas, &mut self.roles);
            let hood = Neighbourhood {
                exec,
                pairs: &self.pairs,
                geometry: &self.geometry,
            };
            work.resize(n, [0.0; 2]);
            self.scheme.work_rates(&hood, p, roles, u, a, work);
        }
        let work = &*work;
        let e = &mut self.particles.internal_energy;
        let kind = &self.particles.kind;
        match kick {
            HalfKick::Opening => {
                half_energy.resize(n, 0.0);
                exec.for_each(half_energy, |i, h| {
                    let [lu, la] = work[i];
                    *h = s.internal_energy[i] + (lu + c * la + k1[i].heat_rate) * half;
                });
                *carried = None;
            }
            HalfKick::Closing => {
                exec.for_each(e, |i, e| {
                    if kind[i].evolves() {
                        let [lu, la] = work[i];
                        *e = half_energy[i] + (lu + c * la + k2[i].heat_rate) * half;
                    }
                });
                *carried = Some(dt);
            }
        }
        self.timings.add(Stage::Rates, clock);
    }

    /// Rows reordered by cell between the drift and the evaluation, the
    /// saved state and the rates a_n with them (and, with the compatible
    /// energy update, E after the first half kick), so that the kick finds
    /// them in the new order and no step evaluates its rates afresh for
    /// it (the derive that follows rebuilds the lists).
    fn reorder_drifted(&mut self, compatible: bool) {
        self.sort_rows_by_cell();
        self.saved.permute(&self.order, &mut self.permute);
        let (k1, scratch) = (&self.k1, &mut self.rates);
        scratch.clear();
        scratch.extend(self.order.iter().map(|&o| k1[o as usize]));
        std::mem::swap(&mut self.k1, &mut self.rates);
        if compatible {
            let KickScratch {
                half_energy,
                reordered,
                ..
            } = &mut self.kick;
            reordered.clear();
            reordered.extend(self.order.iter().map(|&o| half_energy[o as usize]));
            std::mem::swap(reordered, half_energy);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::boundary::{Boundaries, BoundaryKind};
    use crate::domain::Domain;
    use crate::eos::IdealGas;
    use crate::hydro::{Integrator, SchemeConfig};
    use crate::math::Vector;
    use crate::sim::Sim;

    /// A periodic 2D box of jittered lattice gas whose colliding streams
    /// shock within a few steps, with the artificial conductivity and the
    /// grad-h terms on (every kind of pair term): |ΔE|/E after `steps`
    /// leapfrog steps at Courant number 0.6, with or without the
    /// compatible energy update. The rows are reordered on the way.
    fn energy_drift(compatible: bool, steps: usize) -> f64 {
        let mut b = Boundaries::<2>::default();
        for a in 0..2 {
            b.low[a] = BoundaryKind::Periodic;
            b.high[a] = BoundaryKind::Periodic;
        }
        let domain = Domain::new(Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1.0, 1.0)).unwrap();
        let scheme = SchemeConfig {
            integrator: Integrator::Kdk,
            courant: Some(0.6),
            conductivity: 0.5,
            grad_h: Some(true),
            compatible_energy: Some(compatible),
            ..SchemeConfig::default()
        };
        let mut sim = Sim::<2>::new(IdealGas::new(5.0 / 3.0).unwrap(), domain, b, scheme).unwrap();
        let n = 20;
        let dx = 1.0 / n as f64;
        let tau = std::f64::consts::TAU;
        for k in 0..n * n {
            let jitter = |s: usize| 0.2 * (((k * s) % 13) as f64 / 12.0 - 0.5);
            let x = ((k % n) as f64 + 0.5 + jitter(7)) * dx;
            let y = ((k / n) as f64 + 0.5 + jitter(11)) * dx;
            let v = Vector::<2>::new((tau * y).sin(), 0.5 * (tau * x).cos());
            let e = 1.0 + 0.5 * (tau * (x + y)).sin();
            sim.add_gas(Vector::<2>::new(x, y), v, dx * dx, 1.0, e)
                .unwrap();
        }
        let total = |sim: &Sim<2>| {
            let t = sim.totals();
            t.kinetic_energy + t.internal_energy
        };
        sim.prepare().unwrap();
        let before = total(&sim);
        for _ in 0..steps {
            sim.step().unwrap();
        }
        ((total(&sim) - before) / before).abs()
    }

    #[test]
    fn the_compatible_update_keeps_the_total_energy_to_round_off() {
        let compatible = energy_drift(true, 40);
        let mean_of_rates = energy_drift(false, 40);
        // Measured: 1.7e-16 against 1.1e-4.
        assert!(compatible < 1e-14, "{compatible:e}");
        assert!(mean_of_rates > 1e-5, "{mean_of_rates:e}");
    }
}
