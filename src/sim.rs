//! `Sim<D>`: owns the particles, the cell list, scratch buffers and a thread
//! pool, and advances the state with the seed's scheme. `step` reads as the
//! paper: rates at state n → Δt (eqs. 22–24) → predicted state → rates again
//! → average (RK2, eqs. 13–21) → boundaries act.

use crate::boundary::{
    add_wall_repulsion, apply_flow_boundaries, create_inflow_buffers, create_monaghan_walls,
    create_morris_walls, create_outflow_buffers, reflect_at_walls, update_morris_walls,
    wall_potential_energy, wall_timestep, Boundaries, BoundaryEvents, BoundaryKind, FlowSetup,
    Reflections, WallForce,
};
use crate::config::{DensityMethod, SchemeConfig, SmoothingRule};
use crate::diagnostics::{Snapshot, Totals};
use crate::eos::IdealGas;
use crate::kernel::{CubicSpline, Kernel, KernelKind, WendlandC2};
use crate::math::{Vector, AXIS_NAMES};
use crate::neighbours::CellList;
use crate::pairs::{Geometry, PairList};
use crate::parallel::Exec;
use crate::particles::{Kind, NewParticle, Particles, PermuteScratch};
use crate::potential::ExternalAcceleration;
use crate::scheme::{self, NeighbourRole, PairFactor, Rates};
use crate::{Error, Result};

/// Which criterion of eqs. 22–24 limited a time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimestepLimiter {
    /// Δt1 = min (h/|a|)^½ (eq. 23).
    Force,
    /// Δt2 = min h / (c + 1.2αc + 1.2β max|μ|) (eq. 24).
    Courant,
    /// Δt3 = |df/dr|^(−½) of the Monaghan wall force
    /// (see [`crate::boundary::wall_timestep`]).
    Wall,
    /// Shortened to land exactly on a requested time.
    Output,
}

impl TimestepLimiter {
    /// Every limiter, in the order of [`TimestepLimiter::index`].
    pub const ALL: [TimestepLimiter; 4] = [
        TimestepLimiter::Force,
        TimestepLimiter::Courant,
        TimestepLimiter::Wall,
        TimestepLimiter::Output,
    ];
    /// Position in [`TimestepLimiter::ALL`], for counting.
    pub fn index(self) -> usize {
        match self {
            TimestepLimiter::Force => 0,
            TimestepLimiter::Courant => 1,
            TimestepLimiter::Wall => 2,
            TimestepLimiter::Output => 3,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            TimestepLimiter::Force => "force",
            TimestepLimiter::Courant => "courant",
            TimestepLimiter::Wall => "wall",
            TimestepLimiter::Output => "output",
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Time after the step.
    pub time: f64,
    pub dt: f64,
    /// Steps taken so far (this one included).
    pub step: u64,
    pub limiter: TimestepLimiter,
    /// Gas particles after the step.
    pub particle_count: usize,
    pub created: usize,
    pub removed: usize,
    /// max_ij |μ_ij| at the start of the step.
    pub max_mu: f64,
    /// Largest c_i + 1.2(α c_i + β max_j|μ_ij|), the signal speed of eq. 24.
    pub max_signal_speed: f64,
    /// Δt1 and Δt2 before the Courant factor.
    pub dt_force: f64,
    pub dt_courant: f64,
}

/// How often (in steps) the particle arrays are reordered by cell.
const REORDER_EVERY: u64 = 16;

/// A simulation in D dimensions.
pub struct Sim<const D: usize> {
    scheme: SchemeConfig,
    eta: f64,
    eos: IdealGas,
    lo: Vector<D>,
    hi: Vector<D>,
    boundaries: Boundaries<D>,
    particles: Particles<D>,
    time: f64,
    steps: u64,
    next_id: u64,
    prepared: bool,
    uniform_h: bool,
    cells: CellList<D>,
    /// Scratch for the choice of the cell edge (see [`rebuild`]).
    cell_scratch: Vec<f64>,
    pairs: PairList,
    geometry: Geometry<D>,
    factors: Vec<PairFactor<D>>,
    rates: Vec<Rates<D>>,
    k1: Vec<Rates<D>>,
    /// The state at the start of the step (RK2 needs it; a failed step
    /// restores it, rows and all).
    saved: Particles<D>,
    created: u64,
    removed: u64,
    permute: PermuteScratch<D>,
    order: Vec<u32>,
    pool: rayon::ThreadPool,
    threads: usize,
    /// Rows `0..gas` are gas, the rest boundary particles.
    gas: usize,
    saved_gas: usize,
    /// Boundary particles have been created (once, by `prepare`).
    boundary_ready: bool,
    /// The repulsion of each Monaghan wall side, defaults resolved.
    wall_forces: Option<[[WallForce; 2]; D]>,
    flow: FlowSetup<D>,
    /// Per row, how it takes part as a neighbour (see [`scheme::rates`]);
    /// filled only when the box has boundary particles.
    roles: Vec<NeighbourRole<D>>,
    /// Wall reflections since the start (count, deepest).
    reflections: Reflections,
    /// Body force on the gas and its output buffer (kept: no allocation per step).
    external: Option<Box<dyn ExternalAcceleration<D>>>,
    external_out: Vec<Vector<D>>,
}

impl<const D: usize> Sim<D> {
    /// A simulation of an ideal gas with adiabatic index `gamma` in the box
    /// [lo, hi] with the given boundaries and scheme.
    pub fn new(
        gamma: f64,
        lo: Vector<D>,
        hi: Vector<D>,
        boundaries: Boundaries<D>,
        scheme: SchemeConfig,
    ) -> Result<Self> {
        if !(gamma.is_finite() && gamma > 1.0) {
            return Err(Error::scene(
                "gas.gamma",
                format!("must be > 1, got {gamma}"),
            ));
        }
        for a in 0..D {
            if !(lo[a].is_finite() && hi[a].is_finite() && hi[a] > lo[a]) {
                return Err(Error::scene(
                    "domain",
                    format!(
                        "axis {}: need finite lo < hi, got [{}, {}]",
                        AXIS_NAMES[a], lo[a], hi[a]
                    ),
                ));
            }
        }
        boundaries.validate()?;
        scheme.validate("scheme")?;
        Ok(Sim {
            eta: scheme.eta_for(D),
            scheme,
            eos: IdealGas { gamma },
            lo,
            hi,
            boundaries,
            particles: Particles::default(),
            time: 0.0,
            steps: 0,
            next_id: 0,
            prepared: false,
            uniform_h: false,
            cells: CellList::new(),
            cell_scratch: Vec::new(),
            pairs: PairList::default(),
            geometry: Geometry::new(&lo, &hi, boundaries.wrapping()),
            factors: Vec::new(),
            rates: Vec::new(),
            k1: Vec::new(),
            saved: Particles::default(),
            created: 0,
            removed: 0,
            permute: PermuteScratch::default(),
            order: Vec::new(),
            pool: build_pool(0)?,
            threads: 0,
            gas: 0,
            saved_gas: 0,
            boundary_ready: false,
            wall_forces: None,
            flow: FlowSetup {
                gamma,
                eta: scheme.eta_for(D),
                support: scheme.kernel.support(),
                fixed_smoothing: scheme.smoothing == SmoothingRule::Fixed,
                inflow_depth: [0.0; D],
            },
            roles: Vec::new(),
            reflections: Reflections::default(),
            external: None,
            external_out: Vec::new(),
        })
    }

    /// Add a gas particle with specific internal energy `internal_energy`.
    /// Its smoothing length is η (m/ρ)^(1/D). Returns its id.
    pub fn add_gas(
        &mut self,
        position: Vector<D>,
        velocity: Vector<D>,
        mass: f64,
        density: f64,
        internal_energy: f64,
    ) -> Result<u64> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !position
            .iter()
            .chain(velocity.iter())
            .all(|v| v.is_finite())
        {
            return Err(Error::arg("position/velocity", "must be finite"));
        }
        if !pos(mass) {
            return Err(Error::arg("mass", format!("must be positive, got {mass}")));
        }
        if !pos(density) {
            return Err(Error::arg(
                "density",
                format!("must be positive, got {density}"),
            ));
        }
        if !pos(internal_energy) {
            return Err(Error::arg(
                "internal_energy",
                format!("must be positive, got {internal_energy}"),
            ));
        }
        let id = self.next_id;
        self.next_id += 1;
        let gas = self.gas;
        self.particles.push(
            id,
            NewParticle {
                kind: Kind::Gas,
                position,
                velocity,
                mass,
                density,
                internal_energy,
                smoothing_length: self
                    .scheme
                    .smoothing_length
                    .unwrap_or_else(|| self.eta * (mass / density).powf(1.0 / D as f64)),
            },
        );
        // Keep gas rows first: the new row goes where the boundary rows start.
        let last = self.particles.len() - 1;
        self.particles.swap(gas, last);
        self.gas += 1;
        self.prepared = false;
        Ok(id)
    }

    /// Use `threads` worker threads (0: one per core). Results do not depend on it.
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        self.pool = build_pool(threads)?;
        self.threads = threads;
        Ok(())
    }

    /// Add a body force on the gas (`None` removes it); see [`ExternalAcceleration`].
    pub fn set_external_acceleration(
        &mut self,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
    ) {
        self.external = external;
    }

    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn steps(&self) -> u64 {
        self.steps
    }
    pub fn gamma(&self) -> f64 {
        self.eos.gamma
    }
    pub fn scheme(&self) -> &SchemeConfig {
        &self.scheme
    }
    pub fn boundaries(&self) -> &Boundaries<D> {
        &self.boundaries
    }
    pub fn domain(&self) -> (Vector<D>, Vector<D>) {
        (self.lo, self.hi)
    }
    /// All particles, gas and wall. Rows are reordered by the engine from
    /// time to time; `id` is stable. Rows `0..gas_count()` are gas, the rest
    /// wall particles.
    pub fn particles(&self) -> &Particles<D> {
        &self.particles
    }
    pub fn gas_count(&self) -> usize {
        self.gas
    }
    /// Boundary particles: walls and flow buffers.
    pub fn wall_count(&self) -> usize {
        self.particles.len() - self.gas
    }
    /// Gas particles found beyond a wall plane after a step and reflected
    /// back, since the start, and the deepest of them (see
    /// [`crate::boundary::reflect_at_walls`]).
    pub fn wall_reflections(&self) -> Reflections {
        self.reflections
    }
    /// Particles created and removed by the boundaries since the start.
    pub fn created_removed(&self) -> (u64, u64) {
        (self.created, self.removed)
    }

    /// Create the boundary particles the sides need: Morris and Monaghan
    /// walls, inflow and outflow buffers.
    fn create_boundary_particles(&mut self) -> Result<()> {
        if self.boundaries.any(BoundaryKind::MorrisWall) {
            let h_max = self.max_smoothing_length();
            // Gas sees wall particles within the kernel support; with summation
            // density those need a full support of wall particles behind them.
            let mut depth = match self.scheme.density {
                DensityMethod::Summation => 2.0,
                DensityMethod::Continuity => 1.0,
            } * self.scheme.kernel.support()
                * h_max;
            if self.scheme.smoothing == SmoothingRule::Adaptive {
                depth *= 1.25; // room for h to grow next to the wall
            }
            let (lo, hi) = (self.lo, self.hi);
            create_morris_walls(
                &mut self.particles,
                &self.boundaries,
                &lo,
                &hi,
                depth,
                &mut self.next_id,
            );
        }
        if self.boundaries.any(BoundaryKind::MonaghanWall) {
            let (lo, hi) = (self.lo, self.hi);
            self.wall_forces = Some(create_monaghan_walls(
                &mut self.particles,
                &self.boundaries,
                &lo,
                &hi,
                self.eos.gamma,
                &mut self.next_id,
            ));
        }
        if self.boundaries.any(BoundaryKind::Inflow) {
            // Gas next to the side needs a full kernel support of buffer
            // upstream, with room for h to grow.
            let reach = 1.25 * self.flow.support * self.max_smoothing_length();
            let (lo, hi) = (self.lo, self.hi);
            self.flow.inflow_depth = create_inflow_buffers(
                &mut self.particles,
                &self.boundaries,
                &lo,
                &hi,
                reach,
                &self.flow,
                &mut self.next_id,
            )?;
        }
        if self.boundaries.any(BoundaryKind::Outflow) {
            // The gas next to the side needs its neighbours downstream from
            // the start, as later from the gas that has left.
            let reach = 1.25 * self.flow.support * self.max_smoothing_length();
            let (lo, hi) = (self.lo, self.hi);
            create_outflow_buffers(
                &mut self.particles,
                &self.boundaries,
                &lo,
                &hi,
                reach,
                &self.flow,
                &mut self.next_id,
            );
        }
        Ok(())
    }

    /// Create boundary particles, set smoothing lengths and compute density,
    /// pressure and sound speed of the initial state. Called by the first step;
    /// call it yourself to read a consistent initial state.
    pub fn prepare(&mut self) -> Result<()> {
        if self.prepared {
            return Ok(());
        }
        if self.gas_count() == 0 {
            return Err(Error::NotReady(
                "the simulation has no gas particles".into(),
            ));
        }
        if !self.boundary_ready {
            self.create_boundary_particles()?;
            self.boundary_ready = true;
        }
        let h0 = self.particles.smoothing_length[0];
        self.uniform_h = self.scheme.smoothing == SmoothingRule::Fixed
            && self.particles.smoothing_length.iter().all(|&h| h == h0);
        let n = self.particles.len();
        self.rates.resize(n, Rates::default());
        self.k1.resize(n, Rates::default());
        self.boundaries
            .wrap(&mut self.particles.position, &self.lo, &self.hi);
        self.derive()?;
        self.reorder()?;
        self.prepared = true;
        Ok(())
    }

    fn max_smoothing_length(&self) -> f64 {
        self.particles
            .smoothing_length
            .iter()
            .fold(0.0f64, |a, &h| a.max(h))
    }

    /// Rebuild the cell list and the pair lists with the reach of the last ones.
    fn rebuild_cells(&mut self) -> Result<()> {
        let reach = self.pairs.reach();
        self.rebuild_lists(reach)
    }

    /// The cell list and, from it, the pair lists within `reach`·max(h_i, h_j).
    fn rebuild_lists(&mut self, reach: f64) -> Result<()> {
        rebuild(
            &mut self.cells,
            &self.particles,
            &self.lo,
            &self.hi,
            &self.boundaries,
            reach,
            &mut self.cell_scratch,
        )?;
        let exec = Exec::new(&self.pool, self.particles.len());
        let p = &self.particles;
        self.pairs
            .build(exec, &self.cells, &p.position, &p.smoothing_length, reach);
        Ok(())
    }

    /// Reorder the particle arrays by cell so that neighbours are close in
    /// memory (gas rows first, then boundary rows, each by cell), then rebuild
    /// the cell list for the new order.
    fn reorder(&mut self) -> Result<()> {
        let mut order = std::mem::take(&mut self.order);
        order.clear();
        let kind = &self.particles.kind;
        let by_cell = self.cells.order();
        order.extend(by_cell.iter().filter(|&&i| kind[i as usize].is_gas()));
        order.extend(by_cell.iter().filter(|&&i| !kind[i as usize].is_gas()));
        self.particles.permute(&order, &mut self.permute);
        self.order = order;
        self.rebuild_cells()
    }

    /// Everything that follows from positions, density and energy: the cell
    /// list, density (summation) and smoothing length, pressure and sound speed.
    /// Refuses a non-finite or non-positive density or energy.
    fn derive(&mut self) -> Result<()> {
        match self.scheme.kernel {
            KernelKind::CubicSpline => self.derive_with::<CubicSpline>(),
            KernelKind::WendlandC2 => self.derive_with::<WendlandC2>(),
        }
    }

    fn exec(&self) -> Exec<'_> {
        Exec::new(&self.pool, self.particles.len())
    }

    fn derive_with<K: Kernel>(&mut self) -> Result<()> {
        let adaptive = self.scheme.smoothing == SmoothingRule::Adaptive;
        let eta = self.eta;
        let exec = Exec::new(&self.pool, self.particles.len());
        let summation = self.scheme.density == DensityMethod::Summation;
        self.check_state(exec, !summation)?;
        if adaptive && !summation {
            let p = &mut self.particles;
            let (mass, density) = (&p.mass, &p.density);
            let inv_d = 1.0 / D as f64;
            exec.for_each(&mut p.smoothing_length, |i, h| {
                *h = eta * (mass[i] / density[i]).powf(inv_d)
            });
        }
        // Pair lists hold the pairs within 2·max(h_i, h_j), with room for h
        // to grow by GROWTH in an adaptive solve; a particle that wants more
        // makes the solve repeat with lists for the h it reached (rare: h
        // changes little in one stage).
        const GROWTH: f64 = 1.1;
        const MAX_ROUNDS: u32 = 4;
        let mut rounds = 0;
        let reach = K::SUPPORT * if adaptive && summation { GROWTH } else { 1.0 };
        loop {
            self.rebuild_lists(reach)?;
            let exec = Exec::new(&self.pool, self.particles.len());
            if !summation {
                break;
            }
            if !adaptive {
                scheme::summation_density::<K, D>(
                    exec,
                    &mut self.particles,
                    &self.pairs,
                    &self.geometry,
                );
                break;
            }
            let pass = scheme::adaptive_density::<K, D>(
                exec,
                &mut self.particles,
                &self.pairs,
                &self.geometry,
                eta,
                GROWTH,
            );
            // A particle alone at a free edge has no consistent h: it grows
            // by GROWTH per round; after a few rounds accept what it has.
            rounds += 1;
            if !pass.needs_wider_lists || rounds >= MAX_ROUNDS {
                break;
            }
        }
        let exec = Exec::new(&self.pool, self.particles.len());
        if summation {
            self.check_state(exec, true)?;
        }
        equation_of_state(exec, &self.eos, &mut self.particles, 0);
        if self.boundaries.any(BoundaryKind::MorrisWall) {
            update_morris_walls::<K, D>(
                &mut self.particles,
                self.gas,
                &self.pairs,
                &self.geometry,
                self.eos.gamma,
            );
            equation_of_state(exec, &self.eos, &mut self.particles, self.gas);
        }
        Ok(())
    }

    /// The first particle (lowest row) with a non-finite or non-positive
    /// density or energy, or a non-finite position.
    fn check_state(&self, exec: Exec, check_density: bool) -> Result<()> {
        let p = &self.particles;
        let bad = |v: f64| !(v.is_finite() && v > 0.0);
        let bad_density = |v: f64| check_density && bad(v);
        let found = exec.map_reduce(
            p.len(),
            usize::MAX,
            |i| {
                if bad_density(p.density[i])
                    || bad(p.internal_energy[i])
                    || !p.position[i].iter().all(|v| v.is_finite())
                {
                    i
                } else {
                    usize::MAX
                }
            },
            usize::min,
        );
        if found < p.len() {
            let i = found;
            let (quantity, value) = if bad_density(p.density[i]) {
                ("density", p.density[i])
            } else if bad(p.internal_energy[i]) {
                ("internal_energy", p.internal_energy[i])
            } else {
                (
                    "position",
                    p.position[i]
                        .iter()
                        .copied()
                        .find(|v| !v.is_finite())
                        .unwrap_or(f64::NAN),
                )
            };
            return Err(Error::Unstable {
                time: self.time,
                particle: p.id[i],
                quantity,
                value,
            });
        }
        Ok(())
    }

    /// Rates of eqs. 7–9 at the current state (time `time`) into
    /// `self.rates`, plus the external acceleration if there is one; refuses
    /// a non-finite external acceleration.
    fn evaluate_rates(&mut self, time: f64) -> Result<()> {
        match self.scheme.kernel {
            KernelKind::CubicSpline => self.rates_with::<CubicSpline>(),
            KernelKind::WendlandC2 => self.rates_with::<WendlandC2>(),
        }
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
                    particle: self.particles.id[i],
                    quantity: "external_acceleration",
                    value,
                });
            }
            self.rates[i].acceleration += a;
        }
        Ok(())
    }

    fn rates_with<K: Kernel>(&mut self) {
        let exec = Exec::new(&self.pool, self.particles.len());
        scheme::pair_factors::<K, D>(exec, &self.particles, &mut self.factors);
        let boundary = self.gas < self.particles.len();
        if boundary {
            neighbour_roles(&self.particles, &self.lo, &self.hi, &mut self.roles);
        }
        let (f, kind, roles, pairs, g, visc, out) = (
            &self.factors,
            &self.particles.kind,
            &self.roles,
            &self.pairs,
            &self.geometry,
            &self.scheme.viscosity,
            &mut self.rates,
        );
        let energy = self.scheme.energy;
        match (self.uniform_h, boundary) {
            (true, false) => scheme::rates::<K, D, true, false>(
                exec, f, kind, roles, pairs, g, visc, energy, out,
            ),
            (false, false) => scheme::rates::<K, D, false, false>(
                exec, f, kind, roles, pairs, g, visc, energy, out,
            ),
            (true, true) => {
                scheme::rates::<K, D, true, true>(exec, f, kind, roles, pairs, g, visc, energy, out)
            }
            (false, true) => scheme::rates::<K, D, false, true>(
                exec, f, kind, roles, pairs, g, visc, energy, out,
            ),
        }
        if let Some(forces) = &self.wall_forces {
            let exec = Exec::new(&self.pool, self.gas);
            add_wall_repulsion(
                exec,
                &self.particles,
                &self.cells,
                &self.boundaries,
                forces,
                &self.lo,
                &self.hi,
                &mut self.rates[..self.gas],
            );
        }
    }

    /// Δt = K min(Δt1, Δt2) (eqs. 22–24) from the rates at the start of the
    /// step. Returns (Δt, limiter, max|μ|, max signal speed, Δt1, Δt2).
    fn timestep_full(&self) -> (f64, TimestepLimiter, f64, f64, f64, f64) {
        let p = &self.particles;
        let (alpha, beta) = (self.scheme.viscosity.alpha, self.scheme.viscosity.beta);
        let rates = &self.rates;
        let (dt1, dt2, mu, signal) = self.exec().map_reduce(
            p.len(),
            (f64::INFINITY, f64::INFINITY, 0.0, 0.0),
            |i| {
                let h = p.smoothing_length[i];
                let c = p.sound_speed[i];
                let r = &rates[i];
                let a = r.acceleration.norm();
                // Wall particles do not move: only gas limits through Δt1.
                let dt1 = if p.kind[i].is_gas() && a > 0.0 {
                    (h / a).sqrt()
                } else {
                    f64::INFINITY
                };
                let signal = c + 1.2 * (alpha * c + beta * r.max_mu);
                (dt1, h / signal, r.max_mu, signal)
            },
            |a: (f64, f64, f64, f64), b| (a.0.min(b.0), a.1.min(b.1), a.2.max(b.2), a.3.max(b.3)),
        );
        let k = self.scheme.courant;
        let (mut dt, mut limiter) = if dt1 < dt2 {
            (k * dt1, TimestepLimiter::Force)
        } else {
            (k * dt2, TimestepLimiter::Courant)
        };
        if let Some(forces) = &self.wall_forces {
            let dt3 = wall_timestep(
                self.exec(),
                p,
                self.gas,
                &self.cells,
                &self.boundaries,
                forces,
                &self.lo,
                &self.hi,
            );
            if k * dt3 < dt {
                (dt, limiter) = (k * dt3, TimestepLimiter::Wall);
            }
        }
        (dt, limiter, mu, signal, dt1, dt2)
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

    /// One RK2 stage update from the saved state: predictor (`weight` = 1,
    /// rates k1) or corrector (average of k1 and k2, positions with the mean of
    /// the start and predicted velocities), eqs. 13–21.
    fn advance_stage(&mut self, dt: f64, corrector: bool) {
        let continuity = self.scheme.density == DensityMethod::Continuity;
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

    /// One step of the seed's scheme (eqs. 13–24).
    pub fn step(&mut self) -> Result<StepInfo> {
        self.step_until(f64::INFINITY)
    }

    /// One step, shortened if needed so as not to pass `t_limit`.
    pub fn step_until(&mut self, t_limit: f64) -> Result<StepInfo> {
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
        let (mut dt, mut limiter, max_mu, max_signal_speed, dt_force, dt_courant) =
            self.timestep_full();
        if self.time + dt >= t_limit {
            dt = t_limit - self.time;
            limiter = TimestepLimiter::Output;
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::Unstable {
                time: self.time,
                particle: u64::MAX,
                quantity: "time_step",
                value: dt,
            });
        }
        std::mem::swap(&mut self.k1, &mut self.rates);
        self.advance_stage(dt, false);
        self.boundaries
            .wrap(&mut self.particles.position, &self.lo, &self.hi);
        if let Err(e) = self.derive() {
            self.restore();
            return Err(e);
        }
        if let Err(e) = self.evaluate_rates(self.time + dt) {
            self.restore();
            return Err(e);
        }
        self.advance_stage(dt, true);
        let reflected = if self.boundaries.has_walls() {
            reflect_at_walls(
                &mut self.particles,
                self.gas,
                &self.boundaries,
                &self.lo,
                &self.hi,
            )
        } else {
            Reflections::default()
        };
        let events = if self.boundaries.has_events() {
            apply_flow_boundaries(
                &mut self.particles,
                &mut self.gas,
                &self.boundaries,
                &self.lo,
                &self.hi,
                &self.flow,
                &mut self.next_id,
            )
        } else {
            BoundaryEvents::default()
        };
        self.boundaries
            .wrap(&mut self.particles.position, &self.lo, &self.hi);
        if self.gas_count() == 0 {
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
            particle_count: self.gas_count(),
            created: events.created,
            removed: events.removed,
            max_mu,
            max_signal_speed,
            dt_force,
            dt_courant,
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

    /// Gas particles' data, in id order.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot::from_particles(&self.particles, self.time)
    }

    /// Conserved totals: the energy stored in the Monaghan wall repulsion
    /// counts as wall energy, the gas's energy in an external potential (if
    /// it has one) as potential energy.
    pub fn totals(&self) -> Totals {
        let mut t = Totals::of(&self.particles);
        if let Some(external) = &self.external {
            let p = &self.particles;
            let gas = self.gas;
            t.potential_energy = external
                .potential_energy(&p.position[..gas], &p.mass[..gas])
                .unwrap_or(0.0);
        }
        if let Some(forces) = &self.wall_forces {
            t.wall_energy += wall_potential_energy(
                &self.particles,
                self.gas,
                &self.boundaries,
                forces,
                &self.lo,
                &self.hi,
            );
        }
        t
    }
}

/// Pressure and sound speed from density and energy (eq. 10).
/// For rows `first..`.
fn equation_of_state<const D: usize>(
    exec: Exec,
    eos: &IdealGas,
    p: &mut Particles<D>,
    first: usize,
) {
    let (density, energy) = (&p.density[first..], &p.internal_energy[first..]);
    exec.for_each2(
        &mut p.pressure[first..],
        &mut p.sound_speed[first..],
        |i, pr, c| {
            *pr = eos.pressure(density[i], energy[i]);
            *c = eos.sound_speed(density[i], *pr);
        },
    );
}

/// How each row takes part as a neighbour: wall particles (on or outside the
/// box) only with the velocity components normal to their walls; rows of
/// prescribed state give the gas the whole work of the pair.
fn neighbour_roles<const D: usize>(
    p: &Particles<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    out: &mut Vec<NeighbourRole<D>>,
) {
    out.clear();
    out.extend((0..p.len()).map(|i| {
        let kind = p.kind[i];
        let slip = if kind.is_wall() {
            let x = &p.position[i];
            Vector::<D>::from_fn(|a, _| (x[a] <= lo[a] || x[a] >= hi[a]) as u8 as f64)
        } else {
            Vector::<D>::repeat(1.0)
        };
        let work_share = if kind.evolves() { 0.5 } else { 1.0 };
        NeighbourRole { slip, work_share }
    }));
}

/// Rebuild the cell list (a free function so that callers can keep other
/// fields of the simulation borrowed) for searches of radius `reach`·h: the
/// cells are a fraction (see [`cell_split`]) of the search radius of a
/// typical particle (see [`CELL_QUANTILE`]), not of the largest, so that
/// where h varies the small searches, most of them, scan few cells; the
/// large ones scan more, smaller cells. `scratch` is reused. The edge is at
/// most that of cells sized by the largest radius, so on a wrapping axis it
/// stays within half the period whenever that did.
fn rebuild<const D: usize>(
    cells: &mut CellList<D>,
    particles: &Particles<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    boundaries: &Boundaries<D>,
    reach: f64,
    scratch: &mut Vec<f64>,
) -> Result<()> {
    scratch.clear();
    scratch.extend_from_slice(&particles.smoothing_length);
    let typical = if scratch.is_empty() {
        0.0
    } else {
        let k = ((scratch.len() - 1) as f64 * CELL_QUANTILE) as usize;
        *scratch.select_nth_unstable_by(k, f64::total_cmp).1
    };
    cells
        .rebuild(
            &particles.position,
            lo,
            hi,
            boundaries.wrapping(),
            reach * typical / cell_split(D),
        )
        .map_err(|e| Error::NotReady(e.to_string()))
}

/// The quantile of h over the particles that sizes the cells.
const CELL_QUANTILE: f64 = 0.5;

/// Cells per search radius: a query visits 2·split + 1 cells per axis. Cells
/// of half the radius waste fewer candidates in 2D and 3D (measured: 30 %
/// fewer per query in 2D); in 1D the per-cell overhead wins.
fn cell_split(dim: usize) -> f64 {
    match dim {
        1 => SPLIT_1D,
        _ => SPLIT_ND,
    }
}
const SPLIT_1D: f64 = 1.0;
const SPLIT_ND: f64 = 2.0;

fn build_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("sphgas-{i}"))
        .build()
        .map_err(|e| Error::arg("threads", e.to_string()))
}

/// A simulation of any dimension, for hosts that choose it at run time
/// (the runner, the monitor, the C API).
pub trait Simulation: Send {
    fn dimension(&self) -> usize;
    fn time(&self) -> f64;
    fn steps(&self) -> u64;
    fn gas_count(&self) -> usize;
    fn wall_count(&self) -> usize;
    /// See [`Sim::prepare`].
    fn prepare(&mut self) -> Result<()>;
    /// See [`Sim::step_until`].
    fn step_until(&mut self, t_limit: f64) -> Result<StepInfo>;
    fn step(&mut self) -> Result<StepInfo> {
        self.step_until(f64::INFINITY)
    }
    /// See [`Sim::advance_to`].
    fn advance_to(&mut self, t_end: f64) -> Result<Option<StepInfo>>;
    fn snapshot(&self) -> Snapshot;
    fn totals(&self) -> Totals;
    fn set_threads(&mut self, threads: usize) -> Result<()>;
}

impl<const D: usize> Simulation for Sim<D> {
    fn dimension(&self) -> usize {
        D
    }
    fn time(&self) -> f64 {
        Sim::time(self)
    }
    fn steps(&self) -> u64 {
        Sim::steps(self)
    }
    fn gas_count(&self) -> usize {
        Sim::gas_count(self)
    }
    fn wall_count(&self) -> usize {
        Sim::wall_count(self)
    }
    fn prepare(&mut self) -> Result<()> {
        Sim::prepare(self)
    }
    fn step_until(&mut self, t_limit: f64) -> Result<StepInfo> {
        Sim::step_until(self, t_limit)
    }
    fn advance_to(&mut self, t_end: f64) -> Result<Option<StepInfo>> {
        Sim::advance_to(self, t_end)
    }
    fn snapshot(&self) -> Snapshot {
        Sim::snapshot(self)
    }
    fn totals(&self) -> Totals {
        Sim::totals(self)
    }
    fn set_threads(&mut self, threads: usize) -> Result<()> {
        Sim::set_threads(self, threads)
    }
}
