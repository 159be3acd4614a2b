//! Building a simulation: the box, the gas, the scheme and the boundaries
//! (validated here, once), the gas particles, and `prepare` — boundary
//! particles created and the initial state derived before the first step.

use super::{Sim, Timings};
use crate::boundary::{Boundaries, BoundarySet, Reflections};
use crate::domain::Domain;
use crate::eos::IdealGas;
use crate::hydro::{self, Rates, SchemeConfig};
use crate::math::Vector;
use crate::particles::{Kind, NewParticle, Particles, PermuteScratch};
use crate::potential::ExternalAcceleration;
use crate::search::{CellList, Geometry, PairList};
use crate::{Error, Result};

impl<const D: usize> Sim<D> {
    /// A simulation of `gas` in the box `domain` with the given boundaries
    /// and scheme. Refuses contradictory boundaries (argument `boundary.<axis>…`)
    /// and scheme values (argument `scheme.<field>`).
    pub fn new(
        gas: IdealGas,
        domain: Domain<D>,
        boundaries: Boundaries<D>,
        scheme: SchemeConfig,
    ) -> Result<Self> {
        Sim::with_threads(gas, domain, boundaries, scheme, 0)
    }

    /// [`Sim::new`] with `threads` worker threads (0: one per core).
    pub(crate) fn with_threads(
        gas: IdealGas,
        domain: Domain<D>,
        boundaries: Boundaries<D>,
        scheme: SchemeConfig,
        threads: usize,
    ) -> Result<Self> {
        boundaries.validate().map_err(|e| e.prefixed("boundary"))?;
        scheme.validate().map_err(|e| e.prefixed("scheme"))?;
        let scheme = hydro::build::<D>(scheme);
        Ok(Sim {
            boundaries: BoundarySet::new(boundaries, domain, gas, scheme.as_ref()),
            geometry: Geometry::new(&domain.lo, &domain.hi, boundaries.wrapping()),
            eos: gas,
            scheme,
            particles: Particles::default(),
            gas: 0,
            time: 0.0,
            steps: 0,
            next_id: 0,
            prepared: false,
            boundary_ready: false,
            cells: CellList::new(),
            cell_scratch: Vec::new(),
            pairs: PairList::default(),
            list_h: Vec::new(),
            rates: Vec::new(),
            k1: Vec::new(),
            roles: Vec::new(),
            saved: Particles::default(),
            saved_gas: 0,
            owned_gas: 0,
            permute: PermuteScratch::default(),
            order: Vec::new(),
            pool: build_pool(threads)?,
            created: 0,
            removed: 0,
            reflections: Reflections::default(),
            external: None,
            external_out: Vec::new(),
            external_expected: false,
            timings: Timings::default(),
            rates_valid: false,
            reserved: (0, 0),
            kick: Default::default(),
            partition: None,
            whole_gas: None,
        })
    }

    /// Add a gas particle with specific internal energy `internal_energy`.
    /// Its smoothing length is the scheme's (η (m/ρ)^(1/D), or the given h).
    /// Returns its id. The columns grow fallibly ([`Error::OutOfMemory`]);
    /// to add many particles, [`Sim::reserve`] room for them first.
    pub fn add_gas(
        &mut self,
        position: Vector<D>,
        velocity: Vector<D>,
        mass: f64,
        density: f64,
        internal_energy: f64,
    ) -> Result<u64> {
        let id = self.next_gas_id(&position, &velocity, mass, density, internal_energy)?;
        self.particles.try_push(
            id,
            NewParticle {
                kind: Kind::Gas,
                position,
                velocity,
                mass,
                density,
                internal_energy,
                smoothing_length: self.scheme.smoothing_length(mass, density),
            },
        )?;
        self.next_id += 1;
        // Keep gas rows first: the new row goes where the boundary rows start.
        let last = self.particles.len() - 1;
        self.particles.swap(self.gas, last);
        self.gas += 1;
        self.prepared = false;
        Ok(id)
    }

    /// What [`Sim::add_gas`] checks and the id it would give, without the
    /// particle: a particle of the whole scene that another part of a
    /// distributed run holds ([`crate::Scene::build_part`]) takes its id
    /// here, so that every particle keeps the id of the whole simulation.
    pub(crate) fn pass_over_gas(
        &mut self,
        position: Vector<D>,
        velocity: Vector<D>,
        mass: f64,
        density: f64,
        internal_energy: f64,
    ) -> Result<u64> {
        let id = self.next_gas_id(&position, &velocity, mass, density, internal_energy)?;
        self.next_id += 1;
        Ok(id)
    }

    /// [`Sim::pass_over_gas`] for `count` particles checked elsewhere (by
    /// the part that holds them).
    pub(crate) fn pass_over_ids(&mut self, count: u64) -> Result<()> {
        let next = self.next_id.saturating_add(count);
        gas_ids_up_to(next)?;
        self.next_id = next;
        Ok(())
    }

    /// The floors of what boundary creation reads of the gas (for a part
    /// that holds only some of the whole gas).
    pub(crate) fn set_whole_gas(&mut self, whole: crate::boundary::WholeGas) {
        self.whole_gas = Some(whole);
    }

    /// The checks of [`Sim::add_gas`]; the id the particle gets.
    fn next_gas_id(
        &self,
        position: &Vector<D>,
        velocity: &Vector<D>,
        mass: f64,
        density: f64,
        internal_energy: f64,
    ) -> Result<u64> {
        if !position
            .iter()
            .chain(velocity.iter())
            .all(|v| v.is_finite())
        {
            return Err(Error::arg("position/velocity", "must be finite"));
        }
        for (name, value) in [
            ("mass", mass),
            ("density", density),
            ("internal_energy", internal_energy),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::arg(name, format!("must be positive, got {value}")));
            }
        }
        let id = self.next_id;
        gas_ids_up_to(id + 1)?;
        Ok(id)
    }

    /// Use `threads` worker threads (0: one per core). Results do not depend on it.
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        self.pool = build_pool(threads)?;
        Ok(())
    }

    /// Add a body force on the gas (`None` removes it); see [`ExternalAcceleration`].
    /// A simulation resumed by [`Sim::from_checkpoint_awaiting_external`]
    /// takes its body force back without re-evaluating the saved rates.
    pub fn set_external_acceleration(
        &mut self,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
    ) {
        let resumed = self.external_expected && external.is_some();
        self.external_expected = false;
        self.external = external;
        if !resumed {
            self.rates_valid = false;
        }
    }

    /// Create boundary particles, add the scheme's columns, and compute
    /// density, h, pressure and sound speed of the initial state. Called by
    /// the first step; call it yourself to read a consistent initial state.
    pub fn prepare(&mut self) -> Result<()> {
        if self.prepared {
            return Ok(());
        }
        if self.gas == 0 {
            return Err(Error::NotReady(
                "the simulation has no gas particles".into(),
            ));
        }
        let clock = std::time::Instant::now();
        let prepared = self.prepare_now();
        self.timings.total += clock.elapsed().as_secs_f64();
        if let Err(e) = &prepared {
            self.abandon(e);
        }
        prepared
    }

    /// The work of [`Sim::prepare`]. Memory that is not there
    /// ([`Error::OutOfMemory`]) leaves no boundary particles behind.
    fn prepare_now(&mut self) -> Result<()> {
        let (rows, next_id) = (self.particles.len(), self.next_id);
        if let Err(e) = self.create_rows() {
            if !self.boundary_ready {
                self.particles.truncate(rows);
                self.next_id = next_id;
            }
            return Err(e);
        }
        self.boundary_ready = true;
        self.scheme.prepare(&self.particles, &self.eos);
        let n = self.particles.len();
        self.rates.resize(n, Rates::default());
        self.k1.resize(n, Rates::default());
        self.boundaries.wrap(&mut self.particles.position);
        self.exchange()?;
        self.derive()?;
        self.reorder()?;
        self.rates_valid = false;
        self.prepared = true;
        Ok(())
    }
}

impl<const D: usize> Sim<D> {
    /// The boundary particles (once), the scheme's columns, and room in
    /// every per-row buffer for the rows there are.
    fn create_rows(&mut self) -> Result<()> {
        if !self.boundary_ready {
            let (p, whole) = (&mut self.particles, self.whole_gas.as_ref());
            self.boundaries
                .create(p, self.scheme.as_ref(), &mut self.next_id, whole)?;
        }
        for &spec in self.scheme.columns() {
            self.particles.try_add_column(spec)?;
        }
        self.reserve_rows(self.particles.len(), 0)
    }
}

fn build_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("sphgas-{i}"))
        .build()
        .map_err(|e| Error::arg("threads", e.to_string()))
}

/// Whether gas ids below `end` (one past the last) are free of the ids the
/// flow sides give the particles they create.
fn gas_ids_up_to(end: u64) -> Result<()> {
    if end > crate::boundary::flow::ID_GENERATION {
        return Err(Error::arg(
            "particles",
            "2^40 ids given: the ids of particles the flow sides create start there",
        ));
    }
    Ok(())
}
