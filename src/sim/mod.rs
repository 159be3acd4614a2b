//! `Sim<D>`: owns the particles, the neighbour search, the scheme, the
//! boundaries, scratch buffers and a thread pool. The step reads as the
//! paper, one file a part, in order:
//!
//! - `setup`: the box, the gas, the scheme and boundaries; particles
//!   added; boundary particles created and the initial state derived once;
//! - `derive`: what follows from positions, density and energy — the cell
//!   list and pair lists, density and h (the scheme's density pass), the
//!   equation of state (eq. 10), the boundaries after density;
//! - `integrate`: rates at state n → Δt → predicted state → rates again →
//!   average (RK2, eqs. 13–21) → boundaries act after the step;
//! - `leapfrog`: the kick–drift–kick alternative, one force evaluation a step;
//! - [`timestep`]: Δt of eqs. 22–24 and what limited it.

mod checkpoint;
mod derive;
mod integrate;
mod leapfrog;
mod memory;
mod parts;
mod relax;
mod setup;
mod share;
pub mod timestep;
mod timings;

pub use checkpoint::Resumed;
pub use relax::Relaxation;
pub use share::HostGas;
pub(crate) use share::Share;
pub use timestep::TimestepLimiter;
pub use timings::{Stage, Timings};

use crate::boundary::{Boundaries, BoundarySet, Reflections};
use crate::diagnostics::{Snapshot, Totals};
use crate::domain::Domain;
use crate::eos::IdealGas;
use crate::hydro::{NeighbourRole, Rates, Scheme, SchemeConfig};
use crate::math::Vector;
use crate::parallel::Exec;
use crate::particles::{Particles, PermuteScratch};
use crate::potential::ExternalAcceleration;
use crate::search::{CellList, Geometry, PairList};
use crate::Result;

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

/// A simulation in D dimensions.
pub struct Sim<const D: usize> {
    /// The gas law (eq. 10).
    eos: IdealGas,
    scheme: Box<dyn Scheme<D>>,
    boundaries: BoundarySet<D>,
    particles: Particles<D>,
    /// Rows `0..gas` are gas, the rest boundary particles.
    gas: usize,
    time: f64,
    steps: u64,
    next_id: u64,
    /// The derived fields describe the current particles.
    prepared: bool,
    /// Boundary particles have been created (once, by `prepare`).
    boundary_ready: bool,
    cells: CellList<D>,
    /// Scratch for the choice of the cell edge.
    cell_scratch: Vec<f64>,
    pairs: PairList,
    /// h by row when the lists were last built (a checkpoint rebuilds them
    /// from it: the density pass moves h after the build).
    list_h: Vec<f64>,
    geometry: Geometry<D>,
    /// Rates of the current stage, and of the first stage (RK2).
    rates: Vec<Rates<D>>,
    k1: Vec<Rates<D>>,
    /// How each row takes part in the force pass (boundary particles present).
    roles: Vec<NeighbourRole<D>>,
    /// The state at the start of the step (RK2 needs it; a failed step
    /// restores it, rows and all).
    saved: Particles<D>,
    saved_gas: usize,
    /// On a part of a distributed run: its own gas rows (the first rows).
    owned_gas: usize,
    permute: PermuteScratch<D>,
    order: Vec<u32>,
    pool: rayon::ThreadPool,
    created: u64,
    removed: u64,
    /// Wall reflections since the start (count, deepest).
    reflections: Reflections,
    /// Body force on the gas and its output buffer (kept: no allocation per step).
    external: Option<Box<dyn ExternalAcceleration<D>>>,
    external_out: Vec<Vector<D>>,
    /// Resumed from a checkpoint that had an external acceleration which
    /// the host has not given again yet: stepping is refused until it does.
    external_expected: bool,
    /// Where the time has gone since the simulation was built.
    timings: Timings,
    /// `rates` hold the rates of the current rows at the current state (the
    /// leapfrog keeps them from one step to the next).
    rates_valid: bool,
    /// The leapfrog's compatible energy update (kept: no allocation per step).
    kick: leapfrog::KickScratch<D>,
    /// The rows and pair-list slots a row that every per-row buffer was
    /// last given room for ([`Sim::reserve_rows`]).
    reserved: (usize, usize),
    /// The other parts of a distributed run, when this is one
    /// ([`crate::partition`]).
    partition: Option<Box<dyn crate::partition::Partition<D>>>,
    /// What the boundary particles are made from of the whole gas, for a
    /// part of a distributed run that holds only some of it
    /// ([`crate::Scene::build_part`]).
    whole_gas: Option<crate::boundary::WholeGas>,
}

impl<const D: usize> Sim<D> {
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
        self.scheme.config()
    }
    pub fn boundaries(&self) -> &Boundaries<D> {
        &self.boundaries.kinds
    }
    pub fn domain(&self) -> &Domain<D> {
        &self.boundaries.domain
    }
    /// All particles, gas and boundary. Rows are reordered by the engine from
    /// time to time; `id` is stable. Rows `0..gas_count()` are gas, the rest
    /// boundary particles.
    pub fn particles(&self) -> &Particles<D> {
        &self.particles
    }
    /// The gas particles this simulation holds as its own: all of them on
    /// one process; on a part of a distributed run its own, rows
    /// `0..gas_count()` (copies of other parts' gas follow them).
    pub fn gas_count(&self) -> usize {
        if self.partition.is_some() {
            self.owned_gas
        } else {
            self.gas
        }
    }
    /// Boundary particles: walls and flow buffers.
    pub fn wall_count(&self) -> usize {
        self.particles.len() - self.gas
    }
    /// Gas particles found beyond a wall plane after a step and reflected
    /// back, since the start, and the deepest of them (see
    /// [`crate::boundary::walls::reflect_at_walls`]).
    pub fn wall_reflections(&self) -> Reflections {
        self.reflections
    }
    /// Particles created and removed by the boundaries since the start.
    pub fn created_removed(&self) -> (u64, u64) {
        (self.created, self.removed)
    }

    /// Wall seconds per stage and work counts since the simulation was built.
    pub fn timings(&self) -> Timings {
        self.timings
    }

    /// Gas particles' data, in id order, with the scheme's output columns
    /// (of a part of a distributed run: the gas it owns).
    pub fn snapshot(&self) -> Snapshot {
        if self.partition.is_some() {
            return Snapshot::from_particles(&self.owned_rows().0, self.time);
        }
        Snapshot::from_particles(&self.particles, self.time)
    }

    /// Conserved totals: the energy stored in the boundaries (the Monaghan
    /// wall repulsion) counts as wall energy, the gas's energy in an external
    /// potential (if it has one) as potential energy.
    /// Of a part of a distributed run: the totals of what it owns.
    pub fn totals(&self) -> Totals {
        if self.partition.is_some() {
            let (p, gas) = self.owned_rows();
            return self.totals_of(&p, gas);
        }
        self.totals_of(&self.particles, self.gas)
    }

    /// [`Sim::totals`] of `p`, whose rows `0..gas` are gas.
    fn totals_of(&self, p: &Particles<D>, gas: usize) -> Totals {
        let mut t = Totals::of(p);
        if let Some(external) = &self.external {
            t.potential_energy = external
                .potential_energy(&p.position[..gas], &p.mass[..gas])
                .unwrap_or(0.0);
        }
        if let Some(stored) = self.boundaries.energy(p, gas) {
            t.wall_energy += stored;
        }
        t
    }

    fn exec(&self) -> Exec<'_> {
        Exec::new(&self.pool, self.particles.len())
    }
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
    /// See [`Sim::timings`].
    fn timings(&self) -> Timings;
    /// See [`Sim::checkpoint`].
    fn checkpoint(&mut self, host: &str) -> Result<crate::io::checkpoint::CheckpointFile>;
    /// The scheme's configuration as TOML ([`SchemeConfig::to_toml`]).
    fn scheme_toml(&self) -> String;
    /// What a snapshot file of this simulation holds besides the particles:
    /// its box and γ, with `provenance`.
    fn snapshot_info(&self, provenance: crate::io::Provenance) -> crate::io::SnapshotInfo;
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
    fn timings(&self) -> Timings {
        Sim::timings(self)
    }
    fn checkpoint(&mut self, host: &str) -> Result<crate::io::checkpoint::CheckpointFile> {
        Sim::checkpoint(self, host)
    }
    fn scheme_toml(&self) -> String {
        self.scheme().to_toml()
    }
    fn snapshot_info(&self, provenance: crate::io::Provenance) -> crate::io::SnapshotInfo {
        let domain = self.domain();
        crate::io::SnapshotInfo {
            lo: domain.lo.iter().copied().collect(),
            hi: domain.hi.iter().copied().collect(),
            gamma: self.gamma(),
            provenance,
        }
    }
}
