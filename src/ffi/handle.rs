//! `SphgasSim`: the handle behind the C API's opaque pointer.
//!
//! The C API configures a simulation one call at a time, while the engine's
//! `Sim::new` takes domain, boundaries and scheme up front. So a handle keeps
//! a pending configuration (and the gas particles added so far) and builds
//! the engine simulation, through the same `Sim::new` + `add_gas` path as a
//! scene, when it is first needed: `sphgas_prepare`, the first step. From
//! then on the configuration is frozen; particles, threads and the external
//! acceleration can still change. The dimension is chosen at run time, so
//! the engine's `Sim<D>` sits in a three-way enum (after rav1e's C API).

use super::status::{Failure, FfiResult};
use super::types::*;
use crate::boundary::{Boundaries, BoundaryKind, InflowState, Repulsion};
use crate::domain::{Domain, Side};
use crate::eos::IdealGas;
use crate::hydro::{
    ConductivitySignal, DensityMethod, EnergyEquation, Integrator, SchemeConfig, SmoothingRule,
    ViscositySwitch,
};
use crate::io::checkpoint::CheckpointFile;
use crate::math::{Vector, AXIS_NAMES};
use crate::partition::Distribute;
use crate::potential::{
    CentralPull, ExternalAcceleration, Potential, PotentialComponent, QuasiIsothermalHalo,
};
use crate::sim::HostGas;
use crate::sim::{Sim, StepInfo, TimestepLimiter};
use crate::{Error, Scene};
use std::ffi::c_void;

/// An opaque simulation handle: created by sphgas_create() or
/// sphgas_create_from_scene(), freed by sphgas_destroy().
pub struct SphgasSim {
    pub(crate) inner: AnySim,
    /// Set when a call panicked: the state may be half-updated.
    pub(crate) poisoned: Option<String>,
}

/// A simulation of the dimension chosen at run time.
pub(crate) enum AnySim {
    D1(Box<Inner<1>>),
    D2(Box<Inner<2>>),
    D3(Box<Inner<3>>),
}

/// `dispatch!(any, inner => expr)`: `expr` with `inner: &(mut) Inner<D>`.
macro_rules! dispatch {
    ($any:expr, $inner:ident => $body:expr) => {
        match $any {
            AnySim::D1($inner) => $body,
            AnySim::D2($inner) => $body,
            AnySim::D3($inner) => $body,
        }
    };
}
pub(crate) use dispatch;

impl SphgasSim {
    pub(crate) fn new(dimension: u32) -> FfiResult<Self> {
        let inner = match dimension {
            1 => AnySim::D1(Box::new(Inner::new())),
            2 => AnySim::D2(Box::new(Inner::new())),
            3 => AnySim::D3(Box::new(Inner::new())),
            d => {
                return Err(Failure::arg(format!(
                    "dimension must be 1, 2 or 3, got {d}"
                )))
            }
        };
        Ok(SphgasSim {
            inner,
            poisoned: None,
        })
    }

    pub(crate) fn from_scene(scene: &Scene) -> FfiResult<Self> {
        let inner = match scene.dimension {
            1 => AnySim::D1(Box::new(Inner::from_scene(scene)?)),
            2 => AnySim::D2(Box::new(Inner::from_scene(scene)?)),
            3 => AnySim::D3(Box::new(Inner::from_scene(scene)?)),
            d => {
                return Err(Error::scene("dimension", format!("must be 1, 2 or 3, got {d}")).into())
            }
        };
        Ok(SphgasSim {
            inner,
            poisoned: None,
        })
    }

    /// The simulation saved in the checkpoint file at `path` (see
    /// [`Inner::resumed`]).
    pub(crate) fn restore(path: &std::path::Path) -> FfiResult<Self> {
        let file = CheckpointFile::read(path)?;
        let resumed = |e: Error| -> Failure { e.in_checkpoint_file(path).into() };
        let inner = match file.dimension {
            1 => AnySim::D1(Box::new(Inner::resumed(&file).map_err(resumed)?)),
            2 => AnySim::D2(Box::new(Inner::resumed(&file).map_err(resumed)?)),
            _ => AnySim::D3(Box::new(Inner::resumed(&file).map_err(resumed)?)),
        };
        Ok(SphgasSim {
            inner,
            poisoned: None,
        })
    }

    /// A handle of a simulation resumed from a part checkpoint of a
    /// distributed run ([`Sim::from_part_checkpoint_awaiting_external`];
    /// the crate `sphgas-mpi`): as [`SphgasSim::restore`]'s.
    pub fn resumed_part(part: ResumedPart) -> Self {
        let inner = match part {
            ResumedPart::D1(sim) => AnySim::D1(Box::new(Inner::of_resumed(*sim))),
            ResumedPart::D2(sim) => AnySim::D2(Box::new(Inner::of_resumed(*sim))),
            ResumedPart::D3(sim) => AnySim::D3(Box::new(Inner::of_resumed(*sim))),
        };
        SphgasSim {
            inner,
            poisoned: None,
        }
    }

    /// An empty simulation of dimension `D` (as sphgas_create()'s) that is
    /// one part of a distributed run: when it is built, `distribute` gathers
    /// every part's particles and gives it its partition
    /// ([`crate::partition::Distribute`]; the crate `sphgas-mpi`).
    pub fn distributed(distribute: AnyDistribute) -> Self {
        let inner = match distribute {
            AnyDistribute::D1(d) => AnySim::D1(Box::new(Inner::<1>::new().with(d))),
            AnyDistribute::D2(d) => AnySim::D2(Box::new(Inner::<2>::new().with(d))),
            AnyDistribute::D3(d) => AnySim::D3(Box::new(Inner::<3>::new().with(d))),
        };
        SphgasSim {
            inner,
            poisoned: None,
        }
    }

    pub(crate) fn dimension(&self) -> usize {
        match self.inner {
            AnySim::D1(_) => 1,
            AnySim::D2(_) => 2,
            AnySim::D3(_) => 3,
        }
    }
}

/// A resumed part of a distributed run, of the dimension its file holds.
pub enum ResumedPart {
    D1(Box<Sim<1>>),
    D2(Box<Sim<2>>),
    D3(Box<Sim<3>>),
}

/// A [`Distribute`] of the dimension chosen at run time.
pub enum AnyDistribute {
    D1(Box<dyn Distribute<1>>),
    D2(Box<dyn Distribute<2>>),
    D3(Box<dyn Distribute<3>>),
}

/// Gas particles added before the simulation is built, column-wise like the
/// engine's (so that views of them look the same).
#[derive(Default)]
pub(crate) struct PendingGas<const D: usize> {
    position: Vec<Vector<D>>,
    velocity: Vec<Vector<D>>,
    mass: Vec<f64>,
    density: Vec<f64>,
    internal_energy: Vec<f64>,
}

impl<const D: usize> PendingGas<D> {
    /// Room for `additional` more particles in every column, or
    /// [`Error::OutOfMemory`] and nothing changed.
    fn reserve(&mut self, additional: usize) -> crate::Result<()> {
        let rows = self.mass.len().saturating_add(additional);
        let mut r = crate::memory::Reservation::new();
        r.add(&mut self.position, rows);
        r.add(&mut self.velocity, rows);
        r.add(&mut self.mass, rows);
        r.add(&mut self.density, rows);
        r.add(&mut self.internal_energy, rows);
        r.commit("the particles added before the first step", rows)
    }
}

/// A host's acceleration callback as an engine body force.
#[derive(Clone, Copy)]
pub(crate) struct HostAcceleration {
    f: unsafe extern "C" fn(*mut c_void, usize, u32, *const f64, *mut f64),
    user_data: *mut c_void,
}

// SAFETY: the C API's thread rule: a handle (and so its callback and
// user_data) is used by one thread at a time; the engine calls the callback
// on the thread that steps, never from its worker pool.
unsafe impl Send for HostAcceleration {}

impl HostAcceleration {
    pub(crate) fn new(f: SphgasAccelerationFn, user_data: *mut c_void) -> Option<Self> {
        f.map(|f| HostAcceleration { f, user_data })
    }
}

impl<const D: usize> ExternalAcceleration<D> for HostAcceleration {
    fn accelerations(&mut self, _time: f64, position: &[Vector<D>], out: &mut [Vector<D>]) {
        if position.is_empty() {
            return;
        }
        let n = position.len();
        let x = as_doubles(position).as_ptr();
        let a = as_doubles_mut(out).as_mut_ptr();
        // SAFETY: the host's function, given `n * D` readable doubles at `x`
        // and `n * D` writable ones at `a`, valid for the call.
        unsafe { (self.f)(self.user_data, n, D as u32, x, a) }
    }
}

// `Vector<D>` is nalgebra's `SVector<f64, D>`: a `repr(C)` `[[f64; D]; 1]`,
// so a slice of them is `len * D` contiguous doubles.
const _: () = {
    assert!(std::mem::size_of::<Vector<3>>() == 3 * std::mem::size_of::<f64>());
    assert!(std::mem::align_of::<Vector<3>>() == std::mem::align_of::<f64>());
    assert!(std::mem::size_of::<Vector<1>>() == std::mem::size_of::<f64>());
};

/// Vectors viewed as interleaved doubles, `[n][D]`.
pub(crate) fn as_doubles<const D: usize>(v: &[Vector<D>]) -> &[f64] {
    // SAFETY: see the layout assertions above; same lifetime as `v`.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<f64>(), v.len() * D) }
}

fn as_doubles_mut<const D: usize>(v: &mut [Vector<D>]) -> &mut [f64] {
    // SAFETY: as for `as_doubles`, with the unique borrow of `v`.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<f64>(), v.len() * D) }
}

/// The data of sphgas_add_particles(), already checked for NULL and length.
pub(crate) struct NewGas<'a> {
    pub n: usize,
    pub position: &'a [f64],
    pub velocity: Option<&'a [f64]>,
    pub mass: &'a [f64],
    pub density: &'a [f64],
    pub internal_energy: &'a [f64],
}

/// The body force of a simulation built by calls.
#[derive(Clone)]
pub(crate) enum External<const D: usize> {
    Host(HostAcceleration),
    /// The halo of sphgas_set_halo, or a scene's potentials.
    Potential(Potential<D>),
}

impl<const D: usize> External<D> {
    fn boxed(self) -> Box<dyn ExternalAcceleration<D>> {
        match self {
            External::Host(h) => Box::new(h),
            External::Potential(p) => Box::new(p),
        }
    }
}

pub(crate) struct Inner<const D: usize> {
    gas: IdealGas,
    domain: Option<Domain<D>>,
    boundaries: Boundaries<D>,
    scheme: SchemeConfig,
    threads: usize,
    external: Option<External<D>>,
    pending: PendingGas<D>,
    /// The engine simulation, once built.
    sim: Option<Sim<D>>,
    /// Whether the derived fields (pressure, h, c) describe the current
    /// particles: false after particles were added to a built simulation.
    prepared: bool,
    /// One part of a distributed run: how it becomes one when built.
    distribute: Option<Box<dyn Distribute<D>>>,
}

/// An engine refusal of an argument in the C API's words: the argument's
/// path (`viscosity.alpha`, `courant`) as a phrase, then the reason
/// ("viscosity alpha must be finite and >= 0, got -1").
fn in_words(e: Error) -> Failure {
    match e {
        Error::InvalidArgument { name, reason } => {
            let words = match name.as_str() {
                "courant" => "the Courant number".to_string(),
                "smoothing_length" => "the smoothing length".to_string(),
                "domain" => "domain".to_string(),
                other => other.replace('.', " "),
            };
            Failure::arg(format!("{words} {reason}"))
        }
        e => e.into(),
    }
}

fn finite_positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

impl<const D: usize> Inner<D> {
    fn new() -> Self {
        Inner {
            gas: IdealGas { gamma: 1.4 },
            domain: None,
            boundaries: Boundaries::default(),
            scheme: SchemeConfig::default(),
            threads: 0,
            external: None,
            pending: PendingGas::default(),
            sim: None,
            prepared: false,
            distribute: None,
        }
    }

    fn with(mut self, distribute: Box<dyn Distribute<D>>) -> Self {
        self.distribute = Some(distribute);
        self
    }

    /// The scene's configuration and particles as a pending configuration:
    /// built by the scene's own code (`Scene::build_sim`), then taken apart,
    /// so that a host may still change it before the first step and both
    /// routes end in the same `Sim::new` + `add_gas` calls.
    fn from_scene(scene: &Scene) -> FfiResult<Self> {
        let sim = scene.build_sim::<D>()?;
        let p = sim.particles();
        let n = sim.gas_count();
        let mut pending = PendingGas::default();
        pending.reserve(n)?;
        pending.position.extend_from_slice(&p.position[..n]);
        pending.velocity.extend_from_slice(&p.velocity[..n]);
        pending.mass.extend_from_slice(&p.mass[..n]);
        pending.density.extend_from_slice(&p.density[..n]);
        pending
            .internal_energy
            .extend_from_slice(&p.internal_energy[..n]);
        Ok(Inner {
            gas: IdealGas { gamma: sim.gamma() },
            domain: Some(*sim.domain()),
            boundaries: *sim.boundaries(),
            scheme: *sim.scheme(),
            threads: 0,
            external: scene.potential::<D>()?.map(External::Potential),
            pending,
            sim: None,
            prepared: false,
            distribute: None,
        })
    }

    /// A simulation resumed from a checkpoint: built and prepared (its
    /// configuration frozen), the body force to be set again by the host
    /// if it had one (stepping is refused until then).
    fn resumed(file: &CheckpointFile) -> crate::Result<Self> {
        let sim = Sim::<D>::from_checkpoint_awaiting_external(file)?.sim;
        Ok(Self::of_resumed(sim))
    }

    /// The handle's side of a resumed simulation.
    fn of_resumed(sim: Sim<D>) -> Self {
        Inner {
            gas: IdealGas { gamma: sim.gamma() },
            domain: Some(*sim.domain()),
            boundaries: *sim.boundaries(),
            scheme: *sim.scheme(),
            threads: 0,
            external: None,
            pending: PendingGas::default(),
            sim: Some(sim),
            prepared: true,
            distribute: None,
        }
    }

    /// Relax the gas (prepared first) towards `target` ([`Sim::relax`]).
    pub(crate) fn relax(
        &mut self,
        target: &dyn Fn(&[f64]) -> f64,
        iterations: usize,
    ) -> FfiResult<crate::Relaxation> {
        let sim = self.prepare()?;
        sim.relax(&|x: &Vector<D>| target(x.as_slice()), iterations)
            .map_err(in_words)
    }

    /// Write the checkpoint of the simulation (prepared first) to `path`.
    /// Of a part of a distributed run: its part checkpoint.
    pub(crate) fn save_checkpoint(&mut self, path: &std::path::Path) -> FfiResult<()> {
        let sim = self.prepare()?;
        let host = "written through the C API";
        if sim.is_partitioned() {
            sim.part_checkpoint(host)?.write(path)?;
        } else {
            sim.save_checkpoint(path, host)?;
        }
        Ok(())
    }

    /// Write the gas particles (prepared first) to `path` in `format`.
    pub(crate) fn write_snapshot(
        &mut self,
        path: &std::path::Path,
        format: crate::io::Format,
    ) -> FfiResult<()> {
        let sim = self.prepare()?;
        let provenance = crate::io::Provenance {
            scene: String::new(),
            scheme: sim.scheme().to_toml(),
            revision: format!("libsphgas {}", env!("CARGO_PKG_VERSION")),
        };
        let info = crate::Simulation::snapshot_info(&*sim, provenance);
        crate::io::write_snapshot_file(path, format, &sim.snapshot(), &info)?;
        Ok(())
    }

    /// Refuse a configuration change once the engine simulation exists.
    fn configurable(&self, what: &str) -> FfiResult<()> {
        if self.sim.is_some() {
            return Err(Failure::arg(format!(
                "cannot change the {what} after the simulation was prepared \
                 (by sphgas_prepare or the first step)"
            )));
        }
        Ok(())
    }

    pub(crate) fn set_domain(&mut self, lo: &[f64], hi: &[f64]) -> FfiResult<()> {
        self.configurable("domain")?;
        self.domain = Some(Domain::from_slices(lo, hi).map_err(in_words)?);
        Ok(())
    }

    pub(crate) fn domain(&self) -> Option<Domain<D>> {
        match &self.sim {
            Some(sim) => Some(*sim.domain()),
            None => self.domain,
        }
    }

    pub(crate) fn set_gamma(&mut self, gamma: f64) -> FfiResult<()> {
        self.configurable("adiabatic index")?;
        self.gas = IdealGas::new(gamma).map_err(in_words)?;
        Ok(())
    }

    /// Change the scheme with `change` if the result is valid.
    fn scheme_change(
        &mut self,
        what: &str,
        change: impl FnOnce(&mut SchemeConfig),
    ) -> FfiResult<()> {
        self.configurable(what)?;
        let mut scheme = self.scheme;
        change(&mut scheme);
        scheme.validate().map_err(in_words)?;
        self.scheme = scheme;
        Ok(())
    }

    pub(crate) fn set_viscosity(&mut self, alpha: f64, beta: f64, epsilon: f64) -> FfiResult<()> {
        self.scheme_change("viscosity", |s| {
            s.viscosity.alpha = alpha;
            s.viscosity.beta = beta;
            s.viscosity.epsilon = epsilon;
        })
    }

    pub(crate) fn set_courant(&mut self, k: f64) -> FfiResult<()> {
        self.scheme_change("Courant number", |s| s.courant = Some(k))
    }

    pub(crate) fn set_smoothing_length(&mut self, h: f64) -> FfiResult<()> {
        self.scheme_change("smoothing length", |s| {
            s.smoothing = SmoothingRule::Fixed;
            s.smoothing_length = Some(h);
        })
    }

    pub(crate) fn set_adaptive_smoothing(&mut self, eta: f64) -> FfiResult<()> {
        self.scheme_change("smoothing length", |s| {
            s.smoothing = SmoothingRule::Adaptive;
            s.eta = Some(eta);
            s.smoothing_length = None;
        })
    }

    pub(crate) fn set_density_method(&mut self, method: SphgasDensityMethod) -> FfiResult<()> {
        let method = match method {
            SPHGAS_DENSITY_SUMMATION => DensityMethod::Summation,
            SPHGAS_DENSITY_CONTINUITY => DensityMethod::Continuity,
            m => return Err(Failure::arg(format!("unknown density method {m}"))),
        };
        self.scheme_change("density method", |s| s.density = method)
    }

    pub(crate) fn set_energy_equation(&mut self, form: SphgasEnergyEquation) -> FfiResult<()> {
        let form = match form {
            SPHGAS_ENERGY_ASYMMETRIC => EnergyEquation::Asymmetric,
            SPHGAS_ENERGY_SYMMETRIC => EnergyEquation::Symmetric,
            f => return Err(Failure::arg(format!("unknown energy equation {f}"))),
        };
        self.scheme_change("energy equation", |s| s.energy = form)
    }

    pub(crate) fn set_integrator(&mut self, integrator: SphgasIntegrator) -> FfiResult<()> {
        let integrator = match integrator {
            SPHGAS_INTEGRATOR_RK2 => Integrator::Rk2,
            SPHGAS_INTEGRATOR_KDK => Integrator::Kdk,
            k => return Err(Failure::arg(format!("unknown integrator {k}"))),
        };
        self.scheme_change("integrator", |s| s.integrator = integrator)
    }

    pub(crate) fn set_viscosity_switch(
        &mut self,
        switch: SphgasViscositySwitch,
        alpha_min: f64,
        sigma: f64,
        balsara: u32,
    ) -> FfiResult<()> {
        let switch = match switch {
            SPHGAS_VISCOSITY_SWITCH_NONE => ViscositySwitch::None,
            SPHGAS_VISCOSITY_SWITCH_MORRIS_MONAGHAN => ViscositySwitch::MorrisMonaghan,
            SPHGAS_VISCOSITY_SWITCH_CULLEN_DEHNEN => ViscositySwitch::CullenDehnen,
            SPHGAS_VISCOSITY_SWITCH_BALSARA => ViscositySwitch::Balsara,
            w => return Err(Failure::arg(format!("unknown viscosity switch {w}"))),
        };
        let balsara = match balsara {
            0 => false,
            1 => true,
            b => return Err(Failure::arg(format!("balsara must be 0 or 1, got {b}"))),
        };
        self.scheme_change("viscosity switch", |s| {
            s.viscosity.switch = switch;
            s.viscosity.alpha_min = alpha_min;
            s.viscosity.sigma = sigma;
            s.viscosity.balsara = balsara;
        })
    }

    pub(crate) fn set_conductivity(
        &mut self,
        alpha_u: f64,
        signal: SphgasConductivitySignal,
    ) -> FfiResult<()> {
        let signal = match signal {
            SPHGAS_CONDUCTIVITY_PRESSURE => ConductivitySignal::Pressure,
            SPHGAS_CONDUCTIVITY_VELOCITY => ConductivitySignal::Velocity,
            v => return Err(Failure::arg(format!("unknown conductivity signal {v}"))),
        };
        self.scheme_change("conductivity", |s| {
            s.conductivity = alpha_u;
            s.conductivity_signal = signal;
        })
    }

    /// Scheme keys as a scene's `[scheme]` lines; what is refused is an
    /// invalid argument (not a scene), with the key named.
    pub(crate) fn set_scheme_options(&mut self, lines: &str) -> FfiResult<()> {
        self.configurable("scheme options")?;
        let scheme = crate::problem::scene::override_scheme(&self.scheme, lines)
            .map_err(|e| Failure::new(SPHGAS_ERROR_INVALID_ARGUMENT, e.to_string()))?;
        self.scheme = scheme;
        Ok(())
    }

    pub(crate) fn set_seed_scheme(&mut self) -> FfiResult<()> {
        self.scheme_change("scheme", |s| *s = SchemeConfig::seed())
    }

    pub(crate) fn set_boundary(
        &mut self,
        axis: u32,
        side: SphgasSide,
        kind: SphgasBoundaryKind,
        params: Option<&SphgasBoundaryParams>,
    ) -> FfiResult<()> {
        let a = axis as usize;
        if a >= D {
            return Err(Failure::arg(format!(
                "axis {axis} is not below the dimension {D}"
            )));
        }
        let side = match side {
            SPHGAS_SIDE_LOW => Side::Low,
            SPHGAS_SIDE_HIGH => Side::High,
            s => return Err(Failure::arg(format!("unknown side {s}"))),
        };
        let kind = match kind {
            SPHGAS_BOUNDARY_FREE => BoundaryKind::Free,
            SPHGAS_BOUNDARY_PERIODIC => BoundaryKind::Periodic,
            SPHGAS_BOUNDARY_MONAGHAN_WALL => BoundaryKind::MonaghanWall,
            SPHGAS_BOUNDARY_MORRIS_WALL => BoundaryKind::MorrisWall,
            SPHGAS_BOUNDARY_INFLOW => BoundaryKind::Inflow,
            SPHGAS_BOUNDARY_OUTFLOW => BoundaryKind::Outflow,
            SPHGAS_BOUNDARY_RECYCLE => BoundaryKind::Recycle,
            k => return Err(Failure::arg(format!("unknown boundary kind {k}"))),
        };
        let axis_params = params.map(|p| axis_params::<D>(p, a)).transpose()?;
        self.configurable("boundary")?;
        self.boundaries.set(a, side, kind);
        if let Some((inflow, repulsion)) = axis_params {
            self.boundaries.inflow[a] = inflow;
            self.boundaries.repulsion[a] = repulsion;
        }
        Ok(())
    }

    /// Check every particle, then add them all (a refused call adds none).
    pub(crate) fn add_particles(&mut self, gas: &NewGas) -> FfiResult<()> {
        let vector = |s: &[f64], i: usize| Vector::<D>::from_fn(|a, _| s[i * D + a]);
        for i in 0..gas.n {
            let bad = |what: &str, v: f64| {
                Failure::arg(format!("particle {i} of this call: {what}, got {v}"))
            };
            for a in 0..D {
                let x = gas.position[i * D + a];
                if !x.is_finite() {
                    return Err(bad("position must be finite", x));
                }
                if let Some(v) = gas.velocity {
                    if !v[i * D + a].is_finite() {
                        return Err(bad("velocity must be finite", v[i * D + a]));
                    }
                }
            }
            for (what, v) in [
                ("mass must be finite and > 0", gas.mass[i]),
                ("density must be finite and > 0", gas.density[i]),
                (
                    "internal energy must be finite and > 0",
                    gas.internal_energy[i],
                ),
            ] {
                if !finite_positive(v) {
                    return Err(bad(what, v));
                }
            }
        }
        let velocity = |i: usize| gas.velocity.map_or(Vector::<D>::zeros(), |v| vector(v, i));
        match &mut self.sim {
            Some(_) if self.distribute.is_some() => {
                return Err(Failure::not_ready(
                    "a distributed simulation takes its particles before its first step \
                     (ids are given across the ranks then)",
                ))
            }
            Some(sim) => {
                // Room first, in every buffer the particles will need: an
                // error adds none (and `add_gas` below cannot fail for memory).
                sim.reserve(gas.n)?;
                for i in 0..gas.n {
                    sim.add_gas(
                        vector(gas.position, i),
                        velocity(i),
                        gas.mass[i],
                        gas.density[i],
                        gas.internal_energy[i],
                    )?;
                }
                if gas.n > 0 {
                    self.prepared = false;
                }
            }
            None => {
                let p = &mut self.pending;
                p.reserve(gas.n)?;
                for i in 0..gas.n {
                    p.position.push(vector(gas.position, i));
                    p.velocity.push(velocity(i));
                    p.mass.push(gas.mass[i]);
                    p.density.push(gas.density[i]);
                    p.internal_energy.push(gas.internal_energy[i]);
                }
            }
        }
        Ok(())
    }

    /// Replace the body force (a host callback or the halo; None: none).
    pub(crate) fn set_external(&mut self, external: Option<External<D>>) {
        if let Some(sim) = &mut self.sim {
            sim.set_external_acceleration(external.clone().map(External::boxed));
        }
        self.external = external;
    }

    /// Switch on the quasi-isothermal halo centred at `centre` (D values).
    pub(crate) fn set_halo(&mut self, params: [f64; 4], centre: &[f64]) -> FfiResult<()> {
        let [g, rho0, a, k] = params;
        // The enclosed-mass table (k ≠ 1) reaches well beyond the box.
        let r_max = match self.domain {
            Some(d) => QuasiIsothermalHalo::table_radius(d.lo.as_slice(), d.hi.as_slice(), a),
            None => {
                return Err(Failure::not_ready(
                    "the domain is not set: call sphgas_set_domain before sphgas_set_halo",
                ))
            }
        };
        let halo = QuasiIsothermalHalo::new(g, rho0, a, k, r_max)?;
        if !centre.iter().all(|c| c.is_finite()) {
            return Err(Failure::arg("centre must be finite"));
        }
        let centre = Vector::<D>::from_fn(|i, _| centre[i]);
        self.set_external(Some(External::Potential(Potential {
            components: vec![PotentialComponent::Halo(CentralPull { mass: halo, centre })],
        })));
        Ok(())
    }

    pub(crate) fn set_threads(&mut self, threads: u32) -> FfiResult<()> {
        const MAX_THREADS: u32 = 1024;
        if threads > MAX_THREADS {
            return Err(Failure::arg(format!(
                "threads must be at most {MAX_THREADS}, got {threads}"
            )));
        }
        if let Some(sim) = &mut self.sim {
            sim.set_threads(threads as usize)?;
        }
        self.threads = threads as usize;
        Ok(())
    }

    /// The engine simulation from the configuration: `Sim::new`, then
    /// `add_gas` per particle in the order added, then `prepare`. One part
    /// of a distributed run takes its rows of every part's particles
    /// ([`Sim::add_hosted_gas`]: the ids of every part's particles in part
    /// order) and is given its partition before `prepare`.
    fn build(&mut self) -> FfiResult<Sim<D>> {
        let local = self.configured();
        let Some(distribute) = self.distribute.as_mut() else {
            let mut sim = local?;
            let p = &self.pending;
            sim.reserve(p.mass.len())?;
            for i in 0..p.mass.len() {
                sim.add_gas(
                    p.position[i],
                    p.velocity[i],
                    p.mass[i],
                    p.density[i],
                    p.internal_energy[i],
                )?;
            }
            return self.finish(sim);
        };
        let failed = local
            .as_ref()
            .err()
            .map(|f| Error::NotReady(f.message.clone()));
        let agreed = distribute.agree(failed.as_ref());
        let mut sim = local?;
        agreed?;
        let p = &self.pending;
        let mine = HostGas {
            position: &p.position,
            velocity: &p.velocity,
            mass: &p.mass,
            density: &p.density,
            internal_energy: &p.internal_energy,
        };
        let split = sim.add_hosted_gas(mine, distribute.as_mut())?;
        let part = distribute.partition(&sim, split)?;
        sim.set_partition(part)?;
        self.finish(sim)
    }

    /// `Sim::new` from the configuration, with the threads asked for.
    fn configured(&self) -> FfiResult<Sim<D>> {
        let Some(domain) = self.domain else {
            return Err(Failure::not_ready(
                "the domain is not set: call sphgas_set_domain before the first step",
            ));
        };
        let mut sim =
            Sim::<D>::new(self.gas, domain, self.boundaries, self.scheme).map_err(|e| match e {
                Error::InvalidArgument { name, reason } => Failure::new(
                    SPHGAS_ERROR_INVALID_SCENE,
                    format!("inconsistent configuration: `{name}`: {reason}"),
                ),
                e => e.into(),
            })?;
        if self.threads != 0 {
            sim.set_threads(self.threads)?;
        }
        Ok(sim)
    }

    /// The body force, then `prepare`.
    fn finish(&self, mut sim: Sim<D>) -> FfiResult<Sim<D>> {
        if let Some(e) = &self.external {
            sim.set_external_acceleration(Some(e.clone().boxed()));
        }
        sim.prepare()?;
        Ok(sim)
    }

    /// Build the simulation if needed and bring the derived fields up to date.
    /// A failed build leaves the handle as it was (still configurable).
    pub(crate) fn prepare(&mut self) -> FfiResult<&mut Sim<D>> {
        if self.sim.is_none() {
            let sim = self.build()?;
            self.sim = Some(sim);
            self.pending = PendingGas::default();
            self.prepared = true;
        }
        let sim = self.sim.as_mut().expect("built above");
        if !self.prepared {
            sim.prepare()?;
            self.prepared = true;
        }
        Ok(sim)
    }

    pub(crate) fn step(&mut self) -> FfiResult<SphgasStepInfo> {
        let sim = self.prepare()?;
        let info = sim.step()?;
        Ok(step_info(
            sim,
            &info,
            info.created as u64,
            info.removed as u64,
        ))
    }

    pub(crate) fn advance_to(&mut self, t_end: f64) -> FfiResult<SphgasStepInfo> {
        if !t_end.is_finite() {
            return Err(Failure::arg(format!("t_end must be finite, got {t_end}")));
        }
        let sim = self.prepare()?;
        let (mut created, mut removed) = (0u64, 0u64);
        let mut last = None;
        while sim.time() < t_end {
            let info = sim.step_until(t_end)?;
            created += info.created as u64;
            removed += info.removed as u64;
            last = Some(info);
        }
        Ok(match last {
            Some(info) => step_info(sim, &info, created, removed),
            None => {
                let (total_created, total_removed) = sim.created_removed();
                SphgasStepInfo {
                    time: sim.time(),
                    step: sim.steps(),
                    particle_count: sim.gas_count() as u64,
                    total_created,
                    total_removed,
                    limiter: SPHGAS_LIMITER_NONE,
                    ..Default::default()
                }
            }
        })
    }

    pub(crate) fn particle_count(&self) -> usize {
        match &self.sim {
            Some(sim) => sim.gas_count(),
            None => self.pending.mass.len(),
        }
    }

    pub(crate) fn time(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, |s| s.time())
    }

    pub(crate) fn steps(&self) -> u64 {
        self.sim.as_ref().map_or(0, |s| s.steps())
    }

    /// The gas rows of a field, borrowed: `n * D` interleaved doubles for
    /// vectors, `n` for scalars.
    pub(crate) fn field(&self, field: SphgasField) -> FfiResult<&[f64]> {
        let derived = matches!(
            field,
            SPHGAS_FIELD_PRESSURE | SPHGAS_FIELD_SMOOTHING_LENGTH | SPHGAS_FIELD_SOUND_SPEED
        );
        if field > SPHGAS_FIELD_SOUND_SPEED {
            return Err(Failure::arg(format!("unknown field {field}")));
        }
        if derived && !self.prepared {
            return Err(Failure::not_ready(if self.sim.is_none() {
                "pressure, smoothing length and sound speed are computed by sphgas_prepare \
                 or the first step"
            } else {
                "particles were added since the last step: call sphgas_prepare to compute \
                 pressure, smoothing length and sound speed"
            }));
        }
        let Some(sim) = &self.sim else {
            let p = &self.pending;
            return Ok(match field {
                SPHGAS_FIELD_POSITION => as_doubles(&p.position),
                SPHGAS_FIELD_VELOCITY => as_doubles(&p.velocity),
                SPHGAS_FIELD_DENSITY => &p.density,
                SPHGAS_FIELD_INTERNAL_ENERGY => &p.internal_energy,
                SPHGAS_FIELD_MASS => &p.mass,
                _ => unreachable!("derived fields refused above"),
            });
        };
        let p = sim.particles();
        let n = sim.gas_count();
        Ok(match field {
            SPHGAS_FIELD_POSITION => as_doubles(&p.position[..n]),
            SPHGAS_FIELD_VELOCITY => as_doubles(&p.velocity[..n]),
            SPHGAS_FIELD_DENSITY => &p.density[..n],
            SPHGAS_FIELD_PRESSURE => &p.pressure[..n],
            SPHGAS_FIELD_INTERNAL_ENERGY => &p.internal_energy[..n],
            SPHGAS_FIELD_MASS => &p.mass[..n],
            SPHGAS_FIELD_SMOOTHING_LENGTH => &p.smoothing_length[..n],
            _ => &p.sound_speed[..n],
        })
    }

    /// Ids of the gas rows, in the order of the fields.
    pub(crate) fn ids(&self, out: &mut [u64]) {
        match &self.sim {
            Some(sim) => out.copy_from_slice(&sim.particles().id[..sim.gas_count()]),
            None => out
                .iter_mut()
                .enumerate()
                .for_each(|(i, id)| *id = i as u64),
        }
    }

    pub(crate) fn totals(&self) -> SphgasTotals {
        let mut t = SphgasTotals::default();
        match &self.sim {
            Some(sim) => {
                let s = sim.totals();
                t.mass = s.mass;
                t.momentum = s.momentum;
                t.kinetic_energy = s.kinetic_energy;
                t.internal_energy = s.internal_energy;
                t.wall_energy = s.wall_energy;
                t.potential_energy = s.potential_energy;
            }
            None => {
                let p = &self.pending;
                for i in 0..p.mass.len() {
                    let m = p.mass[i];
                    t.mass += m;
                    for a in 0..D {
                        t.momentum[a] += m * p.velocity[i][a];
                    }
                    t.kinetic_energy += 0.5 * m * p.velocity[i].norm_squared();
                    t.internal_energy += m * p.internal_energy[i];
                }
                if let Some(External::Potential(potential)) = &self.external {
                    t.potential_energy = potential
                        .potential_energy(&p.position, &p.mass)
                        .unwrap_or(0.0);
                }
            }
        }
        t.energy = t.kinetic_energy + t.internal_energy + t.wall_energy + t.potential_energy;
        t
    }
}

/// The axis's inflow state and repulsion from a host's parameters.
fn axis_params<const D: usize>(
    p: &SphgasBoundaryParams,
    axis: usize,
) -> FfiResult<(Option<InflowState<D>>, Repulsion)> {
    let name = AXIS_NAMES[axis];
    let inflow = if p.inflow_density == 0.0 {
        None
    } else {
        if !finite_positive(p.inflow_density) || !finite_positive(p.inflow_pressure) {
            return Err(Failure::arg(format!(
                "boundary {name}: inflow density and pressure must be finite and > 0 \
                 (density 0 for no inflow state), got {} and {}",
                p.inflow_density, p.inflow_pressure
            )));
        }
        if !p.inflow_velocity[..D].iter().all(|v| v.is_finite()) {
            return Err(Failure::arg(format!(
                "boundary {name}: inflow velocity must be finite"
            )));
        }
        Some(InflowState {
            density: p.inflow_density,
            pressure: p.inflow_pressure,
            velocity: Vector::<D>::from_fn(|a, _| p.inflow_velocity[a]),
        })
    };
    let optional = |what: &str, v: f64| -> FfiResult<Option<f64>> {
        if v == 0.0 {
            Ok(None)
        } else if finite_positive(v) {
            Ok(Some(v))
        } else {
            Err(Failure::arg(format!(
                "boundary {name}: repulsion {what} must be finite and > 0 (0 = derived), got {v}"
            )))
        }
    };
    let default = Repulsion::default();
    let repulsion = Repulsion {
        strength: optional("strength", p.repulsion_strength)?,
        range: optional("range", p.repulsion_range)?,
        p1: if p.repulsion_p1 == 0 {
            default.p1
        } else {
            p.repulsion_p1
        },
        p2: if p.repulsion_p2 == 0 {
            default.p2
        } else {
            p.repulsion_p2
        },
    };
    if repulsion.p1 <= repulsion.p2 {
        return Err(Failure::arg(format!(
            "boundary {name}: repulsion exponents need p1 > p2, got {} and {}",
            repulsion.p1, repulsion.p2
        )));
    }
    Ok((inflow, repulsion))
}

fn step_info<const D: usize>(
    sim: &Sim<D>,
    info: &StepInfo,
    created: u64,
    removed: u64,
) -> SphgasStepInfo {
    let (total_created, total_removed) = sim.created_removed();
    SphgasStepInfo {
        time: info.time,
        dt: info.dt,
        dt_force: info.dt_force,
        dt_courant: info.dt_courant,
        max_mu: info.max_mu,
        max_signal_speed: info.max_signal_speed,
        step: info.step,
        particle_count: info.particle_count as u64,
        created,
        removed,
        total_created,
        total_removed,
        limiter: match info.limiter {
            TimestepLimiter::Force => SPHGAS_LIMITER_FORCE,
            TimestepLimiter::Courant => SPHGAS_LIMITER_COURANT,
            TimestepLimiter::Output => SPHGAS_LIMITER_OUTPUT,
            TimestepLimiter::Wall => SPHGAS_LIMITER_WALL,
            TimestepLimiter::Energy => SPHGAS_LIMITER_ENERGY,
        },
        reserved: 0,
    }
}
