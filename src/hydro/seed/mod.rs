//! The seed paper's scheme: summation density (or the continuity equation,
//! eq. 7) with fixed or adaptive h, the energy equation (8) or its
//! own-pressure form, momentum (9) with the Monaghan viscosity (11–12), and
//! the time-step criteria of eqs. 23–24.

mod density;
mod force;
pub mod switch;

pub use force::{ForceParams, PairFactor};

use super::{ConductivitySwitch, Formulation, ViscositySwitch};
use super::{
    DensityPass, Neighbourhood, Rates, Scheme, SchemeConfig, SmoothingRule, TimestepCriteria,
};
use crate::eos::IdealGas;
use crate::hydro::NeighbourRole;
use crate::kernel::{with_kernel, Kernel, KernelKind};
use crate::math::Vector;
use crate::parallel::Exec;
use crate::particles::{ColumnSpec, Particles};
use crate::search::{CellList, Geometry, PairList};

/// In an adaptive solve h may grow by [`growth`] within one set of pair
/// lists; a particle that wants more makes the engine rebuild them from the
/// h it reached (rare: h changes little in one stage).
const GROWTH_VOLUME: f64 = 1.1;

/// The growth of h that one set of pair lists allows: their search volume is
/// [`GROWTH_VOLUME`] times that of the kernel's support in any dimension
/// (1.1, 1.049, 1.032 in 1D, 2D, 3D), since the entries of every pass over
/// the lists grow as growth^D.
fn growth(dim: usize) -> f64 {
    GROWTH_VOLUME.powf(1.0 / dim as f64)
}

/// `dispatch!(mac; []; [b1, b2, …])` expands to `mac!(c1, c2, …)` with
/// each `c` the literal `true` or `false` that the run-time bool `b` has:
/// one arm per combination, written once. `dispatch!(mac; [l…]; [b…], [t…])`
/// puts the fixed literals `l` first and `t` last.
macro_rules! dispatch {
    ($mac:ident; [$($done:literal),*]; [] $(, [$($tail:literal),*])?) => {
        $mac!($($done),* $($(, $tail)*)?)
    };
    ($mac:ident; [$($done:literal),*]; [$head:expr $(, $rest:expr)*] $(, [$($tail:literal),*])?) => {
        if $head {
            dispatch!($mac; [$($done,)* true]; [$($rest),*] $(, [$($tail),*])?)
        } else {
            dispatch!($mac; [$($done,)* false]; [$($rest),*] $(, [$($tail),*])?)
        }
    };
}

/// The seed scheme in D dimensions, with its scratch (kept between stages:
/// no allocation once warm).
pub struct Seed<const D: usize> {
    config: SchemeConfig,
    eta: f64,
    /// The kernel for D ([`SchemeConfig::kernel_for`]).
    kernel: KernelKind,
    /// The grad-h terms in D ([`SchemeConfig::grad_h_for`]).
    grad_h: bool,
    /// Fixed h, the same for every particle: the force pass skips the pair
    /// mean of h and ∇W.
    uniform_h: bool,
    factors: Vec<PairFactor<D>>,
    /// max_j |μ_ij| per row from the last force pass (eq. 24).
    max_mu: Vec<f64>,
    /// The extra columns the options need (α of a viscosity switch).
    columns: Vec<ColumnSpec>,
    /// The last step's Δt (for the Cullen–Dehnen switch's d(∇·v)/dt).
    last_dt: f64,
    /// The first density pass's sums, taken in the walk of the pair lists
    /// of generation `walk_generation` (see [`PairList::generation`]).
    walk: Vec<density::WalkSums>,
    walk_generation: u64,
    /// With the compatible energy update: κ_ij of the last force pass, in
    /// the layout of the pair lists of generation `kappa_generation`.
    kappa: Vec<f64>,
    kappa_generation: u64,
    /// Pressure–energy SPH ([`Formulation::PressureEnergy`]).
    pressure_energy: bool,
    /// γ of the gas (from [`Scheme::prepare`]).
    gamma: f64,
}

impl<const D: usize> Seed<D> {
    pub fn new(config: SchemeConfig) -> Self {
        let mut columns = Vec::new();
        if config.viscosity.switch != ViscositySwitch::None {
            columns.push(switch::column(config.viscosity.alpha));
        }
        if config.viscosity.switch == ViscositySwitch::CullenDehnen {
            columns.push(switch::div_column());
        }
        if config.conductivity_switch != ConductivitySwitch::None {
            columns.push(switch::conductivity_column());
        }
        let grad_h = config.grad_h_for(D);
        if grad_h {
            columns.push(density::omega_column());
        }
        Seed {
            eta: config.eta_for(D),
            kernel: config.kernel_for(D),
            grad_h,
            uniform_h: false,
            factors: Vec::new(),
            max_mu: Vec::new(),
            columns,
            last_dt: 0.0,
            walk: Vec::new(),
            walk_generation: 0,
            kappa: Vec::new(),
            kappa_generation: 0,
            pressure_energy: config.formulation == Formulation::PressureEnergy,
            gamma: 0.0,
            config,
        }
    }

    fn switch_with<K: Kernel>(
        &self,
        exec: Exec,
        p: &mut Particles<D>,
        pairs: &PairList,
        g: &Geometry<D>,
        dt: f64,
    ) {
        switch::advance::<K, D>(
            exec,
            &self.config,
            p,
            &self.factors,
            pairs,
            g,
            dt,
            self.last_dt,
        );
    }

    fn density_with<K: Kernel>(&self, n: &Neighbourhood<D>, p: &mut Particles<D>) -> DensityPass {
        if !self.sums_density() {
            return DensityPass::default();
        }
        // Generation 0: lists never built.
        let taken = self.walk_generation != 0 && self.walk_generation == n.pairs.generation();
        let walk = taken.then_some(&self.walk[..]);
        if !self.adapts_smoothing() {
            return density::summation_density::<K, D>(n.exec, p, n.pairs, n.geometry, walk);
        }
        let grad_h = self.grad_h;
        density::adaptive_density::<K, D>(
            n.exec,
            p,
            n.pairs,
            n.geometry,
            walk,
            self.eta,
            growth(D),
            grad_h,
        )
    }

    fn build_pairs_with<K: Kernel>(
        &mut self,
        exec: Exec,
        cells: &CellList<D>,
        p: &Particles<D>,
        pairs: &mut PairList,
        reach: f64,
    ) -> crate::Result<()> {
        let walk = &mut self.walk;
        if self.config.smoothing == SmoothingRule::Adaptive {
            density::build_pairs_with_sums::<K, D, true>(exec, cells, p, pairs, reach, walk)?;
        } else {
            density::build_pairs_with_sums::<K, D, false>(exec, cells, p, pairs, reach, walk)?;
        }
        self.walk_generation = pairs.generation();
        Ok(())
    }

    fn forces_with<K: Kernel>(
        &mut self,
        n: &Neighbourhood<D>,
        p: &Particles<D>,
        roles: Option<&[NeighbourRole<D>]>,
        out: &mut [Rates<D>],
    ) {
        let grad_h = self.grad_h;
        let omega = p.column(density::OMEGA).filter(|_| grad_h);
        let gm1 = self.gamma - 1.0;
        let pe = self.pressure_energy.then_some(gm1);
        force::pair_factors::<K, D>(n.exec, p, omega, pe, &mut self.factors);
        self.max_mu.resize(p.len(), 0.0);
        let (exec, f, kind, pairs, g) = (n.exec, &self.factors, &p.kind, n.pairs, n.geometry);
        let params = ForceParams {
            viscosity: self.config.viscosity,
            energy: self.config.energy,
            conductivity: self.config.conductivity,
            conductivity_signal: self.config.conductivity_signal,
            pressure: &p.pressure,
            internal_energy: &p.internal_energy,
            alpha: p.column(switch::ALPHA).unwrap_or(&[]),
            alpha_u: p.column(switch::ALPHA_U).unwrap_or(&[]),
            gamma_minus_one: gm1,
        };
        let mu = &mut self.max_mu;
        let kappa = if self.config.compatible() {
            self.kappa.resize(p.len() * pairs.stride(), 0.0);
            self.kappa_generation = pairs.generation();
            Some(&mut self.kappa[..])
        } else {
            None
        };
        let boundary = roles.is_some();
        let roles = roles.unwrap_or(&[]);
        let conduction = self.config.conductivity > 0.0;
        let switch = !params.alpha.is_empty();
        // One monomorphised loop per combination: what a run does not use
        // costs nothing in the pair loop. `dispatch!` turns the run-time
        // flags, in order, into the const parameters of `force::rates`.
        macro_rules! pass {
            ($($flag:literal),*) => {
                force::rates::<K, D, $($flag),*>(exec, f, kind, roles, pairs, g, &params, out, mu, kappa)
            };
        }
        // Uniform h, the grad-h terms and pressure–energy SPH exclude each
        // other (grad-h needs adaptive h; pressure–energy has neither): four
        // arms, not eight.
        match (self.uniform_h, grad_h, self.pressure_energy) {
            (true, _, _) => dispatch!(pass; [true]; [boundary, conduction, switch], [false, false]),
            (false, true, _) => {
                dispatch!(pass; [false]; [boundary, conduction, switch], [true, false])
            }
            (false, false, false) => {
                dispatch!(pass; [false]; [boundary, conduction, switch], [false, false])
            }
            (false, false, true) => {
                dispatch!(pass; [false]; [boundary, conduction, switch], [false, true])
            }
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

    fn kernel(&self) -> KernelKind {
        self.kernel
    }

    fn columns(&self) -> &[ColumnSpec] {
        &self.columns
    }

    /// With a viscosity switch: α over Δt from ∇·v (and ∇×v) at the start
    /// of the step.
    fn after_timestep(&mut self, n: &Neighbourhood<D>, p: &mut Particles<D>, dt: f64) {
        if self.columns.is_empty() {
            return;
        }
        with_kernel!(self.kernel, K => self.switch_with::<K>(n.exec, p, n.pairs, n.geometry, dt));
        self.last_dt = dt;
    }

    /// Pairs within support · max(h_i, h_j), with room for h to grow by
    /// [`growth`] in an adaptive summation solve.
    fn search_reach(&self) -> f64 {
        let growth = if self.adapts_smoothing() && self.sums_density() {
            growth(D)
        } else {
            1.0
        };
        self.support() * growth
    }

    fn prepare(&mut self, p: &Particles<D>, eos: &IdealGas) {
        let h0 = p.smoothing_length[0];
        self.uniform_h = self.config.smoothing == SmoothingRule::Fixed
            && !self.pressure_energy
            && p.smoothing_length.iter().all(|&h| h == h0);
        self.gamma = eos.gamma;
    }

    /// With pressure–energy SPH: P̄ and its sound speed for the gas.
    fn after_equation_of_state(&mut self, n: &Neighbourhood<D>, p: &mut Particles<D>) {
        if !self.pressure_energy {
            return;
        }
        let gamma = self.gamma;
        with_kernel!(self.kernel, K => density::smoothed_pressure::<K, D>(n.exec, p, n.pairs, n.geometry, gamma))
    }

    /// With continuity density and adaptive h: h = η (m/ρ)^(1/D) from the
    /// integrated ρ.
    fn before_search(&self, exec: Exec, p: &mut Particles<D>) {
        let continuity_adaptive = self.adapts_smoothing() && !self.sums_density();
        if !continuity_adaptive {
            return;
        }
        let eta = self.eta;
        let (mass, density) = (&p.mass, &p.density);
        let inv_d = 1.0 / D as f64;
        exec.for_each(&mut p.smoothing_length, |i, h| {
            *h = eta * (mass[i] / density[i]).powf(inv_d)
        });
    }

    /// With summation density, the first density pass's sums are taken in
    /// the walk that builds the lists.
    fn build_pairs(
        &mut self,
        exec: Exec,
        cells: &CellList<D>,
        p: &Particles<D>,
        pairs: &mut PairList,
        reach: f64,
    ) -> crate::Result<()> {
        if !self.sums_density() {
            return pairs.build(exec, cells, &p.position, &p.smoothing_length, reach);
        }
        with_kernel!(self.kernel, K => self.build_pairs_with::<K>(exec, cells, p, pairs, reach))
    }

    /// The pair factors and max_j |μ_ij| per row, the walk's sums with
    /// summation density, κ_ij per slot with the compatible energy update.
    fn buffers<'a>(
        &'a mut self,
        rows: usize,
        stride: usize,
        r: &mut crate::memory::Reservation<'a>,
    ) {
        let (sums, compatible) = (self.sums_density(), self.config.compatible());
        r.add(&mut self.factors, rows);
        r.add(&mut self.max_mu, rows);
        if sums {
            r.add(&mut self.walk, rows);
        }
        if compatible {
            r.add(&mut self.kappa, rows.saturating_mul(stride));
        }
    }

    fn density(&self, n: &Neighbourhood<D>, p: &mut Particles<D>) -> DensityPass {
        with_kernel!(self.kernel, K => self.density_with::<K>(n, p))
    }

    fn forces(
        &mut self,
        n: &Neighbourhood<D>,
        p: &Particles<D>,
        roles: Option<&[NeighbourRole<D>]>,
        out: &mut [Rates<D>],
    ) {
        with_kernel!(self.kernel, K => self.forces_with::<K>(n, p, roles, out))
    }

    fn work_rates(
        &self,
        n: &Neighbourhood<D>,
        p: &Particles<D>,
        roles: Option<&[NeighbourRole<D>]>,
        u: &[Vector<D>],
        a: &[Vector<D>],
        out: &mut [[f64; 2]],
    ) {
        assert!(
            self.config.compatible() && self.kappa_generation == n.pairs.generation(),
            "work_rates needs the pair coefficients of a force pass over these lists"
        );
        let (f, kind, k) = (&self.factors, &p.kind, &self.kappa);
        let (e, pairs, g) = (n.exec, n.pairs, n.geometry);
        match roles {
            Some(r) => force::work_rates::<D, true>(e, f, kind, r, pairs, g, k, [u, a], out),
            None => force::work_rates::<D, false>(e, f, kind, &[], pairs, g, k, [u, a], out),
        }
    }

    /// Δt1 = (h/|a|)^½ over the gas (eq. 23; boundary rows do not move) and
    /// Δt2 = h / (c + 1.2(α c + β max_j|μ_ij|)) over every row (eq. 24);
    /// with a viscosity switch α and β are their maxima. With an energy
    /// limiter, C_u E/(−dE/dt) over the gas. The h of eqs. 23–24 is the
    /// seed's cubic spline's, half the kernel's support: for a kernel of
    /// support S h it is (S/2) h (the quintic spline's 1.5 h), so that the
    /// Courant number measures the step against the same length, the
    /// support, whatever the kernel.
    /// max_j |μ_ij| of the last force pass (the next Δt), its packed rows
    /// (the viscosity switch's next update reads them), the last Δt (the
    /// Cullen–Dehnen switch), whether h is uniform (the force pass's arm)
    /// and γ.
    fn state(&self) -> Vec<(&'static str, Vec<f64>)> {
        let factors = self.factors.iter().flat_map(|f| {
            let scalars = [
                f.mass,
                f.density,
                f.smoothing_length,
                f.sound_speed,
                f.inv_h,
                f.grad_norm,
                f.pressure_term,
            ];
            f.position
                .iter()
                .chain(f.velocity.iter())
                .copied()
                .chain(scalars)
        });
        vec![
            ("max_mu", self.max_mu.clone()),
            ("factors", factors.collect()),
            ("last_dt", vec![self.last_dt]),
            ("uniform_h", vec![self.uniform_h as u8 as f64]),
            ("gamma", vec![self.gamma]),
        ]
    }

    fn set_state(&mut self, name: &str, values: &[f64]) -> std::result::Result<(), String> {
        let one = || match values {
            [v] => Ok(*v),
            _ => Err(format!("`{name}` has {} values, expected 1", values.len())),
        };
        match name {
            "max_mu" => self.max_mu = values.to_vec(),
            "factors" => {
                let width = 2 * D + 7;
                if !values.len().is_multiple_of(width) {
                    return Err(format!(
                        "`factors` has {} values, not rows of {width}",
                        values.len()
                    ));
                }
                self.factors = values
                    .chunks_exact(width)
                    .map(|r| PairFactor {
                        position: Vector::<D>::from_fn(|a, _| r[a]),
                        velocity: Vector::<D>::from_fn(|a, _| r[D + a]),
                        mass: r[2 * D],
                        density: r[2 * D + 1],
                        smoothing_length: r[2 * D + 2],
                        sound_speed: r[2 * D + 3],
                        inv_h: r[2 * D + 4],
                        grad_norm: r[2 * D + 5],
                        pressure_term: r[2 * D + 6],
                    })
                    .collect();
            }
            "last_dt" => self.last_dt = one()?,
            "uniform_h" => self.uniform_h = one()? != 0.0,
            "gamma" => self.gamma = one()?,
            _ => return Err(format!("the scheme keeps no state called `{name}`")),
        }
        Ok(())
    }

    fn timestep(
        &self,
        exec: Exec,
        p: &Particles<D>,
        rates: &[Rates<D>],
        owned: Option<&[f64]>,
    ) -> TimestepCriteria {
        let (alpha, beta) = (self.config.viscosity.alpha, self.config.viscosity.beta);
        let length = 0.5 * self.kernel.support();
        let max_mu = &self.max_mu;
        let (dt_force, dt_courant, max_mu, max_signal_speed) = exec.map_reduce(
            p.len(),
            (f64::INFINITY, f64::INFINITY, 0.0, 0.0),
            |i| {
                if owned.is_some_and(|o| o[i] == 0.0) {
                    return (f64::INFINITY, f64::INFINITY, 0.0, 0.0);
                }
                let h = length * p.smoothing_length[i];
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
        let c_u = self.config.energy_limiter;
        let dt_energy = if c_u > 0.0 {
            exec.map_reduce(
                p.len(),
                f64::INFINITY,
                |i| {
                    let loss = -rates[i].energy_rate;
                    let copy = owned.is_some_and(|o| o[i] == 0.0);
                    if p.kind[i].evolves() && loss > 0.0 && !copy {
                        c_u * p.internal_energy[i] / loss
                    } else {
                        f64::INFINITY
                    }
                },
                f64::min,
            )
        } else {
            f64::INFINITY
        };
        TimestepCriteria {
            dt_force,
            dt_courant,
            max_mu,
            max_signal_speed,
            dt_energy,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::IdealGas;
    use crate::kernel::KernelKind;
    use crate::math::Vector;
    use crate::particles::{Kind, NewParticle};
    use crate::search::{CellList, Geometry, PairList};

    /// A uniform periodic 1D lattice of `n` particles in [0, 1), ρ = 1,
    /// E = 2.5, moving with `velocity(x)`, h = 2 Δx, with its pair lists.
    fn lattice(n: usize, velocity: impl Fn(f64) -> f64) -> (Particles<1>, PairList, Geometry<1>) {
        let dx = 1.0 / n as f64;
        let mut p = Particles::<1>::default();
        for k in 0..n {
            let x = (k as f64 + 0.5) * dx;
            p.push(
                k as u64,
                NewParticle {
                    kind: Kind::Gas,
                    position: Vector::<1>::new(x),
                    velocity: Vector::<1>::new(velocity(x)),
                    mass: dx,
                    density: 0.5,
                    internal_energy: 2.5,
                    smoothing_length: 2.0 * dx,
                },
            );
        }
        let (lo, hi) = (Vector::<1>::new(0.0), Vector::<1>::new(1.0));
        let mut cells = CellList::new();
        cells
            .rebuild(&p.position, &lo, &hi, [true], 4.0 * dx)
            .unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let mut pairs = PairList::default();
        pairs
            .build(
                Exec::new(&pool, n),
                &cells,
                &p.position,
                &p.smoothing_length,
                2.0,
            )
            .unwrap();
        (p, pairs, Geometry::new(&lo, &hi, [true]))
    }

    /// The cubic spline without the 1D default's grad-h terms: the kernel
    /// and the pair terms these tests' figures are worked out for.
    pub(super) fn cubic() -> SchemeConfig {
        SchemeConfig {
            kernel: Some(KernelKind::CubicSpline),
            grad_h: Some(false),
            ..SchemeConfig::default()
        }
    }

    pub(super) fn fixed_h() -> SchemeConfig {
        SchemeConfig {
            smoothing: SmoothingRule::Fixed,
            ..cubic()
        }
    }

    fn with_pressure(p: &mut Particles<1>) {
        let gas = IdealGas::new(1.4).unwrap();
        for i in 0..p.len() {
            p.pressure[i] = gas.pressure(p.density[i], p.internal_energy[i]);
            p.sound_speed[i] = gas.sound_speed(p.density[i], p.pressure[i]);
        }
    }

    /// A contact in pressure equilibrium on the uniform lattice: the right
    /// half has twice the mass per particle and half the energy (ρ 1 | 2,
    /// p 1 | 1). The summed ρ is smooth across it and u jumps, so the
    /// density–energy form's p = (γ − 1) ρ u has a blip and pushes; the
    /// pressure–energy form's P̄ = (γ − 1) Σ m_j u_j W is exactly 1
    /// everywhere (m u is the same for every particle) and nothing moves.
    #[test]
    fn pressure_energy_sph_keeps_a_contact_in_equilibrium() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (mut p, pairs, geometry) = lattice(64, |_| 0.0);
        for i in 0..p.len() {
            if p.position[i][0] > 0.5 {
                p.mass[i] *= 2.0;
                p.internal_energy[i] *= 0.5;
            }
        }
        let n = Neighbourhood {
            exec: Exec::new(&pool, p.len()),
            pairs: &pairs,
            geometry: &geometry,
        };
        let gas = IdealGas { gamma: 1.4 };
        let mut max_push = [0.0f64; 2];
        for (k, formulation) in [Formulation::DensityEnergy, Formulation::PressureEnergy]
            .into_iter()
            .enumerate()
        {
            let mut q = p.clone();
            let mut scheme = Seed::<1>::new(SchemeConfig {
                formulation,
                ..fixed_h()
            });
            scheme.prepare(&q, &gas);
            scheme.density(&n, &mut q);
            with_pressure(&mut q);
            scheme.after_equation_of_state(&n, &mut q);
            if formulation == Formulation::PressureEnergy {
                for &pr in &q.pressure {
                    assert!((pr - 1.0).abs() < 1e-12, "P̄ = {pr}");
                }
            }
            let mut rates = vec![Rates::<1>::default(); q.len()];
            scheme.forces(&n, &q, None, &mut rates);
            max_push[k] = rates
                .iter()
                .map(|r| r.acceleration[0].abs())
                .fold(0.0, f64::max);
        }
        println!("largest |dv/dt|: {max_push:?}");
        // measured: 7.14 (density–energy) and 1.2e-14
        assert!(max_push[0] > 5.0, "{max_push:?}");
        assert!(max_push[1] < 1e-10, "{max_push:?}");
    }

    #[test]
    fn a_uniform_lattice_has_its_density_and_no_forces() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (mut p, pairs, geometry) = lattice(64, |_| 0.3);
        let mut scheme = Seed::<1>::new(fixed_h());
        scheme.prepare(&p, &IdealGas { gamma: 1.4 });
        assert!(scheme.uniform_h);
        let n = Neighbourhood {
            exec: Exec::new(&pool, p.len()),
            pairs: &pairs,
            geometry: &geometry,
        };
        assert!(!scheme.density(&n, &mut p).needs_wider_lists);
        for &rho in &p.density {
            assert!((rho - 1.0).abs() < 1e-12, "ρ = {rho}");
        }
        with_pressure(&mut p);
        let mut rates = vec![Rates::<1>::default(); p.len()];
        scheme.forces(&n, &p, None, &mut rates);
        for r in &rates {
            assert!(r.acceleration[0].abs() < 1e-10, "{r:?}");
            assert!(
                r.energy_rate.abs() < 1e-12 && r.density_rate.abs() < 1e-12,
                "{r:?}"
            );
        }
        let c = scheme.timestep(Exec::new(&pool, p.len()), &p, &rates, None);
        assert_eq!(c.max_mu, 0.0, "a uniform flow has no approaching pairs");
        let h = 2.0 / 64.0;
        assert!((c.dt_courant - h / (2.2 * p.sound_speed[0])).abs() < 1e-15);
        assert!(c.dt_force > 1e3, "no force, no force limit");
    }

    /// The step's length is half the support: the quintic spline's Δt1 and
    /// Δt2 at the same h are those of the cubic spline at 1.5 h.
    #[test]
    fn the_time_step_takes_half_the_kernels_support() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (mut p, _, _) = lattice(64, |_| 0.3);
        with_pressure(&mut p);
        let mut rates = vec![Rates::<1>::default(); p.len()];
        rates[5].acceleration[0] = 2.0;
        let criteria = |kernel: KernelKind| {
            let mut scheme = Seed::<1>::new(SchemeConfig {
                kernel: Some(kernel),
                ..fixed_h()
            });
            scheme.max_mu = vec![0.0; p.len()];
            scheme.timestep(Exec::new(&pool, p.len()), &p, &rates, None)
        };
        let (cubic, quintic) = (
            criteria(KernelKind::CubicSpline),
            criteria(KernelKind::QuinticSpline),
        );
        let h = 2.0 / 64.0;
        assert!((cubic.dt_courant - h / (2.2 * p.sound_speed[0])).abs() < 1e-15);
        assert!((cubic.dt_force - (h / 2.0f64).sqrt()).abs() < 1e-15);
        assert!((quintic.dt_courant / cubic.dt_courant - 1.5).abs() < 1e-14);
        assert!((quintic.dt_force / cubic.dt_force - 1.5f64.sqrt()).abs() < 1e-14);
        let wendland = criteria(KernelKind::WendlandC4);
        assert_eq!(wendland.dt_courant, cubic.dt_courant);
    }

    #[test]
    fn compression_heats_and_the_pair_sums_conserve_momentum_and_energy() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        // Converging flow v = −(x − ½): every pair approaches.
        let (mut p, pairs, geometry) = lattice(64, |x| -(x - 0.5));
        let mut scheme = Seed::<1>::new(fixed_h());
        scheme.prepare(&p, &IdealGas { gamma: 1.4 });
        let n = Neighbourhood {
            exec: Exec::new(&pool, p.len()),
            pairs: &pairs,
            geometry: &geometry,
        };
        scheme.density(&n, &mut p);
        with_pressure(&mut p);
        let mut rates = vec![Rates::<1>::default(); p.len()];
        scheme.forces(&n, &p, None, &mut rates);
        // Away from the periodic seam the flow is compressed: E and ρ rise.
        for i in 16..48 {
            assert!(rates[i].energy_rate > 0.0, "row {i}: {:?}", rates[i]);
            assert!(rates[i].density_rate > 0.0, "row {i}: {:?}", rates[i]);
        }
        // Momentum and energy are exchanged in pairs: the sums vanish.
        let m = p.mass[0];
        let dp: f64 = rates.iter().map(|r| m * r.acceleration[0]).sum();
        let de: f64 = (0..p.len())
            .map(|i| m * (rates[i].energy_rate + p.velocity[i][0] * rates[i].acceleration[0]))
            .sum();
        assert!(dp.abs() < 1e-12, "dP/dt = {dp}");
        assert!(de.abs() < 1e-12, "dE/dt = {de}");
        let c = scheme.timestep(Exec::new(&pool, p.len()), &p, &rates, None);
        assert!(c.max_mu > 0.0);
    }
}

#[cfg(test)]
mod force_tests {
    use super::tests::{cubic, fixed_h};
    use super::*;
    use crate::eos::IdealGas;
    use crate::math::Vector;
    use crate::particles::{Kind, NewParticle};
    use crate::search::{CellList, Geometry, PairList};

    /// A periodic 1D lattice at rest, hot (E = 2) in [0.25, 0.75), cold (E = 1)
    /// elsewhere, ρ = 1, h = 2 Δx: the energy and pressure jump together.
    fn two_temperatures(conductivity: f64) -> (Particles<1>, Vec<Rates<1>>) {
        let n = 64;
        let dx = 1.0 / n as f64;
        let mut p = Particles::<1>::default();
        for k in 0..n {
            let x = (k as f64 + 0.5) * dx;
            p.push(
                k as u64,
                NewParticle {
                    kind: Kind::Gas,
                    position: Vector::<1>::new(x),
                    velocity: Vector::<1>::zeros(),
                    mass: dx,
                    density: 1.0,
                    internal_energy: if (0.25..0.75).contains(&x) { 2.0 } else { 1.0 },
                    smoothing_length: 2.0 * dx,
                },
            );
        }
        let gas = IdealGas::new(1.4).unwrap();
        for i in 0..n {
            p.pressure[i] = gas.pressure(p.density[i], p.internal_energy[i]);
            p.sound_speed[i] = gas.sound_speed(p.density[i], p.pressure[i]);
        }
        let (lo, hi) = (Vector::<1>::new(0.0), Vector::<1>::new(1.0));
        let mut cells = CellList::new();
        cells
            .rebuild(&p.position, &lo, &hi, [true], 4.0 * dx)
            .unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let exec = Exec::new(&pool, n);
        let mut pairs = PairList::default();
        pairs
            .build(exec, &cells, &p.position, &p.smoothing_length, 2.0)
            .unwrap();
        let geometry = Geometry::new(&lo, &hi, [true]);
        let mut scheme = Seed::<1>::new(SchemeConfig {
            conductivity,
            ..fixed_h()
        });
        scheme.prepare(&p, &IdealGas { gamma: 1.4 });
        let nb = Neighbourhood {
            exec,
            pairs: &pairs,
            geometry: &geometry,
        };
        let mut rates = vec![Rates::<1>::default(); n];
        scheme.forces(&nb, &p, None, &mut rates);
        (p, rates)
    }

    #[test]
    fn heat_flows_down_a_pressure_jump_and_the_energy_is_kept() {
        let (p, off) = two_temperatures(0.0);
        let (_, on) = two_temperatures(1.0);
        let m = p.mass[0];
        // At rest nothing heats without conduction; with it the hot side
        // next to the jump cools and the cold side warms, by the same total.
        assert!(off.iter().all(|r| r.energy_rate == 0.0));
        let edge_hot = 16; // x = 0.2578…, first hot row
        assert!(on[edge_hot].energy_rate < 0.0, "{:?}", on[edge_hot]);
        assert!(on[edge_hot - 1].energy_rate > 0.0, "{:?}", on[edge_hot - 1]);
        assert_eq!(on[32].energy_rate, 0.0, "far from the jump");
        let total: f64 = on.iter().map(|r| m * r.energy_rate).sum();
        assert!(total.abs() < 1e-12, "Σ m dE/dt = {total}");
        // The momentum equation is not touched.
        for (a, b) in off.iter().zip(&on) {
            assert_eq!(a.acceleration, b.acceleration);
        }
    }

    /// A periodic 1D row of `n` particles in [0, 1), moved off the lattice
    /// by up to ±15 % of the spacing and moving with v = 0.3 sin 2πx, with
    /// E varying along x (p from γ 1.4), the adaptive-h density solved by
    /// `scheme`, and its rates.
    fn disordered(scheme: &mut Seed<1>, n: usize) -> (Particles<1>, Vec<Rates<1>>) {
        let dx = 1.0 / n as f64;
        let mut p = Particles::<1>::default();
        for k in 0..n {
            let jitter = 0.3 * (((k * 7) % 11) as f64 / 10.0 - 0.5);
            let x = (k as f64 + 0.5 + jitter) * dx;
            p.push(
                k as u64,
                NewParticle {
                    kind: Kind::Gas,
                    position: Vector::<1>::new(x),
                    velocity: Vector::<1>::new(0.3 * (std::f64::consts::TAU * x).sin()),
                    mass: dx,
                    density: 1.0,
                    internal_energy: 2.0 + (std::f64::consts::TAU * x).cos(),
                    smoothing_length: 2.0 * dx,
                },
            );
        }
        for c in scheme.columns() {
            p.add_column(*c);
        }
        let (lo, hi) = (Vector::<1>::new(0.0), Vector::<1>::new(1.0));
        let mut cells = CellList::new();
        cells
            .rebuild(&p.position, &lo, &hi, [true], 8.0 * dx)
            .unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let exec = Exec::new(&pool, n);
        let mut pairs = PairList::default();
        // Room for h to grow to 1.5 times its start: one pass suffices.
        pairs
            .build(exec, &cells, &p.position, &p.smoothing_length, 3.0)
            .unwrap();
        let geometry = Geometry::new(&lo, &hi, [true]);
        let nb = Neighbourhood {
            exec,
            pairs: &pairs,
            geometry: &geometry,
        };
        scheme.prepare(&p, &IdealGas { gamma: 1.4 });
        while scheme.density(&nb, &mut p).needs_wider_lists {}
        let gas = IdealGas::new(1.4).unwrap();
        for i in 0..n {
            p.pressure[i] = gas.pressure(p.density[i], p.internal_energy[i]);
            p.sound_speed[i] = gas.sound_speed(p.density[i], p.pressure[i]);
        }
        let mut rates = vec![Rates::<1>::default(); n];
        scheme.forces(&nb, &p, None, &mut rates);
        (p, rates)
    }

    #[test]
    fn grad_h_omega_is_the_h_derivative_of_the_density_and_the_sums_conserve() {
        let n = 64;
        let mut grad_h = Seed::<1>::new(SchemeConfig {
            grad_h: Some(true),
            ..cubic()
        });
        let (p, rates) = disordered(&mut grad_h, n);
        let (_, mean_kernel) = disordered(&mut Seed::<1>::new(cubic()), n);
        // Ω_i = 1 + (h/(D ρ)) ∂ρ/∂h, ∂ρ/∂h by central differences of the
        // brute-force sum over every particle and its periodic images.
        let omega = p.column(density::OMEGA).unwrap();
        let rho_at = |i: usize, h: f64| -> f64 {
            let mut rho = 0.0;
            for j in 0..n {
                for shift in [-1.0, 0.0, 1.0] {
                    let r = (p.position[i][0] - p.position[j][0] - shift).abs();
                    rho += p.mass[j] * crate::kernel::CubicSpline::w::<1>(r, h);
                }
            }
            rho
        };
        let mut spread = 0.0f64;
        for i in 0..n {
            let h = p.smoothing_length[i];
            let eps = 1e-5 * h;
            let drho_dh = (rho_at(i, h + eps) - rho_at(i, h - eps)) / (2.0 * eps);
            let want = 1.0 + h / p.density[i] * drho_dh;
            assert!(
                (omega[i] - want).abs() < 1e-6,
                "Ω_{i} = {} against {want}",
                omega[i]
            );
            spread = spread.max((omega[i] - 1.0).abs());
        }
        assert!(
            spread > 0.01,
            "the disorder must make Ω differ from 1 ({spread})"
        );
        // Momentum and energy are kept by the pair sums: Σ m a = 0 and
        // Σ m (v·a + dE/dt) = 0 to round-off.
        let m = p.mass[0];
        let scale: f64 = rates.iter().map(|r| m * r.acceleration[0].abs()).sum();
        let momentum: f64 = rates.iter().map(|r| m * r.acceleration[0]).sum();
        assert!(
            momentum.abs() < 1e-13 * scale,
            "Σ m a = {momentum:e} ({scale:e})"
        );
        let (mut power, mut power_scale) = (0.0, 0.0);
        for (i, r) in rates.iter().enumerate() {
            let kinetic = m * p.velocity[i][0] * r.acceleration[0];
            power += kinetic + m * r.energy_rate;
            power_scale += kinetic.abs();
        }
        assert!(
            power.abs() < 1e-13 * power_scale,
            "dE_total/dt = {power:e} ({power_scale:e})"
        );
        // And the terms change the forces (by more than round-off).
        let change = rates
            .iter()
            .zip(&mean_kernel)
            .map(|(a, b)| (a.acceleration[0] - b.acceleration[0]).abs())
            .fold(0.0, f64::max);
        assert!(
            change > 1e-3 * scale / n as f64,
            "grad-h changed a by {change:e}"
        );
    }
}
