//! The seed paper's scheme: summation density (or the continuity equation,
//! eq. 7) with fixed or adaptive h, the energy equation (8) or its
//! own-pressure form, momentum (9) with the Monaghan viscosity (11–12), and
//! the time-step criteria of eqs. 23–24.

mod density;
mod force;

pub use force::PairFactor;

use super::{
    DensityPass, Neighbourhood, Rates, Scheme, SchemeConfig, SmoothingRule, TimestepCriteria,
};
use crate::hydro::NeighbourRole;
use crate::kernel::{CubicSpline, Kernel, KernelKind, WendlandC2};
use crate::parallel::Exec;
use crate::particles::Particles;

/// In an adaptive solve h may grow by this factor within one set of pair
/// lists; a particle that wants more makes the engine rebuild them from the
/// h it reached (rare: h changes little in one stage).
const GROWTH: f64 = 1.1;

/// The seed scheme in D dimensions, with its scratch (kept between stages:
/// no allocation once warm).
pub struct Seed<const D: usize> {
    config: SchemeConfig,
    eta: f64,
    /// Fixed h, the same for every particle: the force pass skips the pair
    /// mean of h and ∇W.
    uniform_h: bool,
    factors: Vec<PairFactor<D>>,
    /// max_j |μ_ij| per row from the last force pass (eq. 24).
    max_mu: Vec<f64>,
}

impl<const D: usize> Seed<D> {
    pub fn new(config: SchemeConfig) -> Self {
        Seed {
            eta: config.eta_for(D),
            config,
            uniform_h: false,
            factors: Vec::new(),
            max_mu: Vec::new(),
        }
    }

    fn density_with<K: Kernel>(&self, n: &Neighbourhood<D>, p: &mut Particles<D>) -> DensityPass {
        if !self.sums_density() {
            return DensityPass::default();
        }
        if !self.adapts_smoothing() {
            density::summation_density::<K, D>(n.exec, p, n.pairs, n.geometry);
            return DensityPass::default();
        }
        density::adaptive_density::<K, D>(n.exec, p, n.pairs, n.geometry, self.eta, GROWTH)
    }

    fn forces_with<K: Kernel>(
        &mut self,
        n: &Neighbourhood<D>,
        p: &Particles<D>,
        roles: Option<&[NeighbourRole<D>]>,
        out: &mut [Rates<D>],
    ) {
        force::pair_factors::<K, D>(n.exec, p, &mut self.factors);
        self.max_mu.resize(p.len(), 0.0);
        let (exec, f, kind, pairs, g) = (n.exec, &self.factors, &p.kind, n.pairs, n.geometry);
        let (visc, energy, mu) = (&self.config.viscosity, self.config.energy, &mut self.max_mu);
        match (self.uniform_h, roles) {
            (true, None) => force::rates::<K, D, true, false>(
                exec,
                f,
                kind,
                &[],
                pairs,
                g,
                visc,
                energy,
                out,
                mu,
            ),
            (false, None) => force::rates::<K, D, false, false>(
                exec,
                f,
                kind,
                &[],
                pairs,
                g,
                visc,
                energy,
                out,
                mu,
            ),
            (true, Some(roles)) => force::rates::<K, D, true, true>(
                exec, f, kind, roles, pairs, g, visc, energy, out, mu,
            ),
            (false, Some(roles)) => force::rates::<K, D, false, true>(
                exec, f, kind, roles, pairs, g, visc, energy, out, mu,
            ),
        }
    }
}

impl<const D: usize> Scheme<D> for Seed<D> {
    fn config(&self) -> &SchemeConfig {
        &self.config
    }

    fn eta(&self) -> f64 {
        self.eta
    }

    /// Pairs within support · max(h_i, h_j), with room for h to grow by
    /// [`GROWTH`] in an adaptive summation solve.
    fn search_reach(&self) -> f64 {
        let growth = if self.adapts_smoothing() && self.sums_density() {
            GROWTH
        } else {
            1.0
        };
        self.support() * growth
    }

    fn prepare(&mut self, p: &Particles<D>) {
        let h0 = p.smoothing_length[0];
        self.uniform_h = self.config.smoothing == SmoothingRule::Fixed
            && p.smoothing_length.iter().all(|&h| h == h0);
    }

    /// With continuity density and adaptive h: h = η (m/ρ)^(1/D) from the
    /// integrated ρ.
    fn before_search(&self, exec: Exec, p: &mut Particles<D>) {
        if !(self.adapts_smoothing() && !self.sums_density()) {
            return;
        }
        let eta = self.eta;
        let (mass, density) = (&p.mass, &p.density);
        let inv_d = 1.0 / D as f64;
        exec.for_each(&mut p.smoothing_length, |i, h| {
            *h = eta * (mass[i] / density[i]).powf(inv_d)
        });
    }

    fn density(&self, n: &Neighbourhood<D>, p: &mut Particles<D>) -> DensityPass {
        match self.config.kernel {
            KernelKind::CubicSpline => self.density_with::<CubicSpline>(n, p),
            KernelKind::WendlandC2 => self.density_with::<WendlandC2>(n, p),
        }
    }

    fn forces(
        &mut self,
        n: &Neighbourhood<D>,
        p: &Particles<D>,
        roles: Option<&[NeighbourRole<D>]>,
        out: &mut [Rates<D>],
    ) {
        match self.config.kernel {
            KernelKind::CubicSpline => self.forces_with::<CubicSpline>(n, p, roles, out),
            KernelKind::WendlandC2 => self.forces_with::<WendlandC2>(n, p, roles, out),
        }
    }

    /// Δt1 = (h/|a|)^½ over the gas (eq. 23; boundary rows do not move) and
    /// Δt2 = h / (c + 1.2(α c + β max_j|μ_ij|)) over every row (eq. 24).
    fn timestep(&self, exec: Exec, p: &Particles<D>, rates: &[Rates<D>]) -> TimestepCriteria {
        let (alpha, beta) = (self.config.viscosity.alpha, self.config.viscosity.beta);
        let max_mu = &self.max_mu;
        let (dt_force, dt_courant, max_mu, max_signal_speed) = exec.map_reduce(
            p.len(),
            (f64::INFINITY, f64::INFINITY, 0.0, 0.0),
            |i| {
                let h = p.smoothing_length[i];
                let c = p.sound_speed[i];
                let a = rates[i].acceleration.norm();
                let dt1 = if p.kind[i].is_gas() && a > 0.0 {
                    (h / a).sqrt()
                } else {
                    f64::INFINITY
                };
                let signal = c + 1.2 * (alpha * c + beta * max_mu[i]);
                (dt1, h / signal, max_mu[i], signal)
            },
            |a: (f64, f64, f64, f64), b| (a.0.min(b.0), a.1.min(b.1), a.2.max(b.2), a.3.max(b.3)),
        );
        TimestepCriteria {
            dt_force,
            dt_courant,
            max_mu,
            max_signal_speed,
        }
    }
}
