//! Gas schemes. A scheme is a set of hooks the engine calls in a fixed order
//! each stage (after SWIFT's `src/hydro/<Scheme>/`): how it sets h, its
//! density pass, its force pass (the rates the engine integrates), its
//! time-step criteria, and the per-particle columns it owns and writes out.
//! The engine owns the particles, the neighbour lists, the integration and
//! the boundaries; a scheme reads those and writes only its own outputs.
//!
//! [`seed`] is the paper's scheme (eqs. 7–12) with its options (summation
//! or continuity density, fixed or adaptive h, the energy equation's form).
//! A scheme is chosen once, from the configuration ([`build`]); each hook
//! dispatches once per pass to loops monomorphised over the kernel.

pub mod config;
pub mod seed;

pub use config::{
    ConductivitySignal, ConductivitySwitch, DensityMethod, EnergyEquation, Formulation, Integrator,
    SchemeConfig, SmoothingRule, Viscosity, ViscositySwitch,
};

use crate::eos::IdealGas;
use crate::kernel::KernelKind;
use crate::math::Vector;
use crate::parallel::Exec;
use crate::particles::{ColumnSpec, Particles};
use crate::search::{CellList, Geometry, PairList};

/// The names of every per-particle column a scheme may write into a
/// snapshot besides the standard ones: the viscosity switch's α and the
/// conductivity switch's α_u. A reader of snapshots takes them as a
/// scheme's state, not as initial conditions (a run starts its own).
pub const OUTPUT_COLUMNS: [&str; 2] = [seed::switch::ALPHA, seed::switch::ALPHA_U];

/// The time derivatives of one particle that the engine integrates (RK2,
/// eqs. 13–21).
#[derive(Clone, Copy, Debug)]
pub struct Rates<const D: usize> {
    /// dv/dt (eq. 9).
    pub acceleration: Vector<D>,
    /// dρ/dt (eq. 7); integrated only when the scheme integrates density.
    pub density_rate: f64,
    /// dE/dt (eq. 8).
    pub energy_rate: f64,
    /// The part of `energy_rate` that is not the work of the pair forces
    /// (the artificial conductivity's heat flow); what the compatible
    /// energy update adds to the work it computes itself.
    pub heat_rate: f64,
}

impl<const D: usize> Rates<D> {
    /// f64s the rates take in [`Rates::pack`].
    pub const PACKED_LEN: usize = D + 3;

    /// Append the rates to `out` (acceleration, dρ/dt, dE/dt, heat rate).
    pub fn pack(&self, out: &mut Vec<f64>) {
        out.extend(self.acceleration.iter().copied());
        out.extend([self.density_rate, self.energy_rate, self.heat_rate]);
    }

    /// The rates [`Rates::pack`] wrote at the start of `packed`.
    pub fn unpack(packed: &[f64]) -> Self {
        Rates {
            acceleration: Vector::<D>::from_fn(|a, _| packed[a]),
            density_rate: packed[D],
            energy_rate: packed[D + 1],
            heat_rate: packed[D + 2],
        }
    }
}

impl<const D: usize> Default for Rates<D> {
    fn default() -> Self {
        Rates {
            acceleration: Vector::<D>::zeros(),
            density_rate: 0.0,
            energy_rate: 0.0,
            heat_rate: 0.0,
        }
    }
}

/// How a row takes part in the pair sums of a gas particle when the box has
/// boundary particles (set by the boundaries, read by the force pass).
#[derive(Clone, Copy, Debug)]
pub struct NeighbourRole<const D: usize> {
    /// Components of the relative velocity that count: all ones for gas and
    /// flow buffers, the wall normal for a wall particle (both normals in a
    /// corner).
    pub slip: Vector<D>,
    /// Share of the pair's work p·v·∇W that goes to the gas particle's
    /// energy (eq. 8): ½ against gas, 1 against a particle of prescribed state.
    pub work_share: f64,
}

/// Outcome of a density pass.
#[derive(Clone, Copy, Debug, Default)]
pub struct DensityPass {
    /// Some particle's smoothing length wanted to grow beyond what the pair
    /// lists hold: the engine rebuilds them from the h reached and repeats.
    pub needs_wider_lists: bool,
    /// Newton iterations on h summed over the particles of the pass (one
    /// per particle with fixed h).
    pub iterations: u64,
    /// Particles whose density the pass computed.
    pub particles: u64,
}

/// A scheme's time-step criteria from the rates at the start of a step,
/// before the Courant factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimestepCriteria {
    /// Δt1 = min (h/|a|)^½ over the gas (eq. 23).
    pub dt_force: f64,
    /// Δt2 = min h / signal speed (eq. 24).
    pub dt_courant: f64,
    /// max_ij |μ_ij| (eq. 12).
    pub max_mu: f64,
    /// The largest signal speed of eq. 24.
    pub max_signal_speed: f64,
    /// The energy limiter's min C_u E_i/(−dE_i/dt) over the gas that cools
    /// (`SchemeConfig::energy_limiter`; not scaled by the Courant factor);
    /// infinite when it is off.
    pub dt_energy: f64,
}

/// What a pass reads of the engine's state for one stage.
pub struct Neighbourhood<'a, const D: usize> {
    pub exec: Exec<'a>,
    pub pairs: &'a PairList,
    pub geometry: &'a Geometry<D>,
}

/// The hooks of a gas scheme, in the order a stage calls them.
pub trait Scheme<const D: usize>: Send {
    /// The configuration the scheme was built from.
    fn config(&self) -> &SchemeConfig;
    /// The kernel, resolved for the dimension (for boundaries that sum
    /// over neighbours themselves).
    fn kernel(&self) -> KernelKind;
    /// Kernel support in units of h.
    fn support(&self) -> f64 {
        self.kernel().support()
    }
    /// Per-particle columns the scheme owns; the engine adds them to the
    /// particles, carries them through every reordering and writes those
    /// marked for output into snapshots.
    fn columns(&self) -> &[ColumnSpec] {
        &[]
    }
    /// η of h = η (m/ρ)^(1/D).
    fn eta(&self) -> f64;
    /// h of a new particle of mass `mass` and density `density`.
    fn smoothing_length(&self, mass: f64, density: f64) -> f64 {
        self.config()
            .smoothing_length
            .unwrap_or_else(|| self.eta() * (mass / density).powf(1.0 / D as f64))
    }
    /// Whether h follows the density at every evaluation (else it stays fixed).
    fn adapts_smoothing(&self) -> bool {
        self.config().smoothing == SmoothingRule::Adaptive
    }
    /// Whether density is summed over neighbours (else it is integrated).
    fn sums_density(&self) -> bool {
        self.config().density == DensityMethod::Summation
    }
    /// The Courant number K of eq. 22.
    fn courant(&self) -> f64 {
        self.config().courant()
    }
    /// The reach of the pair lists, in units of max(h_i, h_j).
    fn search_reach(&self) -> f64;
    /// Once the boundary particles exist, before the first stage; `eos` is
    /// the gas's equation of state.
    fn prepare(&mut self, particles: &Particles<D>, eos: &IdealGas);
    /// Before the neighbour search of a stage: h from what the state
    /// already holds (continuity density with adaptive h).
    fn before_search(&self, exec: Exec, particles: &mut Particles<D>);
    /// Build `pairs` from `cells` for the state of `particles`, with the
    /// given reach. A scheme whose density pass sums over the neighbours may
    /// take the sums of its first pass in the same walk (the default only
    /// builds). Fails only for memory ([`crate::Error::OutOfMemory`]).
    fn build_pairs(
        &mut self,
        exec: Exec,
        cells: &CellList<D>,
        particles: &Particles<D>,
        pairs: &mut PairList,
        reach: f64,
    ) -> crate::Result<()> {
        pairs.build(
            exec,
            cells,
            &particles.position,
            &particles.smoothing_length,
            reach,
        )
    }
    /// The scheme's per-row scratch, each buffer to grow to room for `rows`
    /// rows with pair lists of `stride` slots a row, into `r` (the engine
    /// grows them before the passes, fallibly: see [`crate::memory`]).
    fn buffers<'a>(
        &'a mut self,
        _rows: usize,
        _stride: usize,
        _r: &mut crate::memory::Reservation<'a>,
    ) {
    }
    /// Density (and h) from the positions; run again with wider lists
    /// while it asks for them.
    fn density(&self, n: &Neighbourhood<D>, particles: &mut Particles<D>) -> DensityPass;
    /// After the equation of state has set p and c of the gas from ρ and u
    /// (positions and lists as for the density pass): a scheme whose
    /// pressure is not the equation of state's of ρ replaces p and c of the
    /// gas rows (pressure–energy SPH). The default leaves them.
    fn after_equation_of_state(&mut self, _n: &Neighbourhood<D>, _particles: &mut Particles<D>) {}
    /// The rates of every row into `out` (zero for rows that do not evolve).
    /// `roles` is set when the box has boundary particles.
    fn forces(
        &mut self,
        n: &Neighbourhood<D>,
        particles: &Particles<D>,
        roles: Option<&[NeighbourRole<D>]>,
        out: &mut [Rates<D>],
    );
    /// Once per step, when Δt is chosen from the rates at the start of the
    /// step (the lists and `particles` are those of that state): update the
    /// scheme's own per-particle state (an evolved viscosity α) over Δt. The
    /// step's second force pass sees the updated values; a failed step puts
    /// back the columns with the rest of the state.
    fn after_timestep(&mut self, _n: &Neighbourhood<D>, _particles: &mut Particles<D>, _dt: f64) {}
    /// With the compatible energy update (`SchemeConfig::compatible_energy`;
    /// the force pass then keeps its pair coefficients): the work rates of
    /// the pair forces of the last force pass on every row for two velocity
    /// fields u and a in place of the pass's velocities, out[i] =
    /// [L(u)_i, L(a)_i] with L(w)_i = Σ_j κ_ij (w_i − w_j)·r_ij, where
    /// κ_ij (v_i − v_j)·r_ij is the pair's term of dE_i/dt. L is linear:
    /// the work at the velocity u + c a of a kick is L(u) + c L(a), for any
    /// c. Rows that do not evolve get zeros. The lists and rows
    /// (`particles`' kinds) are those of the last force pass; `roles` as it
    /// had them.
    fn work_rates(
        &self,
        n: &Neighbourhood<D>,
        particles: &Particles<D>,
        roles: Option<&[NeighbourRole<D>]>,
        u: &[Vector<D>],
        a: &[Vector<D>],
        out: &mut [[f64; 2]],
    );
    /// The time-step criteria from the rates of the last force pass, over
    /// the rows whose `owned` value is not 0 when it is given (a part of a
    /// distributed run: [`crate::partition`]), else over every row.
    fn timestep(
        &self,
        exec: Exec,
        particles: &Particles<D>,
        rates: &[Rates<D>],
        owned: Option<&[f64]>,
    ) -> TimestepCriteria;
    /// What the scheme keeps from one step to the next outside the particle
    /// columns (by row where it is per particle), named, for a checkpoint;
    /// [`Scheme::set_state`] takes each back after [`Scheme::prepare`].
    fn state(&self) -> Vec<(&'static str, Vec<f64>)> {
        Vec::new()
    }
    /// Put back one entry of [`Scheme::state`]; an unknown name or a wrong
    /// length is refused with the reason.
    fn set_state(&mut self, name: &str, _values: &[f64]) -> std::result::Result<(), String> {
        Err(format!("the scheme keeps no state called `{name}`"))
    }
}

/// The scheme a configuration names (validated by the caller).
pub fn build<const D: usize>(config: SchemeConfig) -> Box<dyn Scheme<D>> {
    Box::new(seed::Seed::<D>::new(config))
}
