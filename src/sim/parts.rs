//! The step's calls to a [`Partition`] when the simulation is one part of
//! a distributed run ([`crate::partition`]); without one, each is a
//! branch that does nothing.

use super::Sim;
use crate::hydro::{Rates, TimestepCriteria};
use crate::particles::Particles;
use crate::partition::{owned_column, Partition, Rows, OWNED};
use crate::{Error, Result};

impl<const D: usize> Sim<D> {
    /// Make this simulation one part of a distributed run: from now on the
    /// step calls `partition` where the parts trade (see
    /// [`crate::partition`]). Only before the state is first derived (the
    /// first exchange decides which rows this part keeps).
    pub fn set_partition(&mut self, partition: Box<dyn Partition<D>>) -> Result<()> {
        if self.boundary_ready || self.steps > 0 {
            return Err(Error::NotReady(
                "a partition is set before the state is first derived".into(),
            ));
        }
        self.particles.try_add_column(owned_column())?;
        self.partition = Some(partition);
        Ok(())
    }

    /// [`Sim::add_gas`] for a particle another part of a distributed run
    /// owns, which this part holds only to make its boundary particles as
    /// the whole simulation makes them ([`crate::Scene::build_part`]): its
    /// [`OWNED`] is 0, so the first exchange drops it.
    pub(crate) fn add_gas_copy(
        &mut self,
        position: crate::Vector<D>,
        velocity: crate::Vector<D>,
        mass: f64,
        density: f64,
        internal_energy: f64,
    ) -> Result<u64> {
        let k = self.particles.try_add_column(owned_column())?;
        let id = self.add_gas(position, velocity, mass, density, internal_energy)?;
        self.particles.extra[k].values[self.gas - 1] = 0.0;
        Ok(id)
    }

    /// The reach of the pair lists in units of max(h_i, h_j) (the kernel's
    /// support, times the growth of h one set of lists allows): how far a
    /// part's sums reach into the others'.
    pub fn search_reach(&self) -> f64 {
        self.scheme.search_reach()
    }

    /// The kernel's support in units of h.
    pub fn support(&self) -> f64 {
        self.scheme.support()
    }

    /// How many bands of copies, each `search_reach` · H wide (H the
    /// largest h), a part's own particles' sums depend on: 1 for the rates
    /// of the owned particles from their neighbours' state, one more when
    /// the density is summed (a neighbour's ρ and h from its own
    /// neighbours' positions), when the compatible energy update reads the
    /// neighbours' rates, when Morris walls take their state from the gas
    /// beside them, and when a switch, conductivity or pressure–energy sums
    /// over neighbours in a pass of its own.
    pub fn halo_depth(&self) -> usize {
        let c = self.scheme.config();
        let extra_pass = c.viscosity.switch != crate::ViscositySwitch::None
            || c.conductivity > 0.0
            || c.formulation != crate::Formulation::DensityEnergy;
        1 + self.scheme.sums_density() as usize
            + c.compatible() as usize
            + self.boundaries.kinds.any(crate::BoundaryKind::MorrisWall) as usize
            + extra_pass as usize
    }

    /// Whether the simulation is one part of a distributed run.
    pub fn is_partitioned(&self) -> bool {
        self.partition.is_some()
    }

    /// The [`OWNED`] column when the simulation is a part, else `None`.
    pub(super) fn owned(&self) -> Option<&[f64]> {
        self.partition.as_ref()?;
        self.particles.column(OWNED)
    }

    /// Rows to their owners and copies in ([`Partition::exchange`]), before
    /// the state is derived from moved positions. The buffers kept by row
    /// go with the rows; the current rates' buffer is sized to them.
    pub(super) fn exchange(&mut self) -> Result<()> {
        let Some(mut part) = self.partition.take() else {
            return Ok(());
        };
        let n = self.particles.len();
        let half_energy = self.kick.half_energy_mut();
        if half_energy.len() != n {
            half_energy.clear();
        }
        if self.saved.len() != n {
            self.saved.truncate(0);
        }
        self.k1.resize(n, Rates::default());
        let traded = part.exchange(Rows {
            particles: &mut self.particles,
            saved: &mut self.saved,
            rates: &mut self.k1,
            half_energy,
            gas: &mut self.gas,
            time: self.time,
        });
        self.partition = Some(part);
        traded?;
        self.saved_gas = self.gas;
        self.count_owned_gas()?;
        self.rates.resize(self.particles.len(), Rates::default());
        Ok(())
    }

    /// The own gas rows after an exchange, which must be the first ones
    /// (the order [`Sim::gas_count`] and the C API's arrays rely on).
    pub(super) fn count_owned_gas(&mut self) -> Result<()> {
        let Some(owned) = self.particles.column(OWNED) else {
            return Ok(());
        };
        let own = owned[..self.gas].iter().take_while(|&&o| o != 0.0).count();
        if owned[own..self.gas].iter().any(|&o| o != 0.0) {
            return Err(Error::NotReady(
                "the partition left owned gas rows after copies".into(),
            ));
        }
        self.owned_gas = own;
        Ok(())
    }

    /// After the density pass: the partition checks the copies' state.
    pub(super) fn after_density_pass(&mut self) -> Result<()> {
        match self.partition.as_mut() {
            None => Ok(()),
            Some(part) => part.after_density(&self.particles, self.gas),
        }
    }

    /// `flag` over all parts (this simulation's alone when it is not one).
    pub(super) fn any_part(&mut self, flag: bool) -> Result<bool> {
        match self.partition.as_mut() {
            None => Ok(flag),
            Some(part) => part.any(flag),
        }
    }

    /// The time-step criteria over all parts.
    pub(super) fn reduce_timestep(
        &mut self,
        criteria: TimestepCriteria,
        boundary: Option<f64>,
    ) -> Result<(TimestepCriteria, Option<f64>)> {
        match self.partition.as_mut() {
            None => Ok((criteria, boundary)),
            Some(part) => part.timestep(criteria, boundary),
        }
    }

    /// A failed step or preparation: tell the other parts.
    pub(super) fn abandon(&mut self, error: &Error) {
        if let Some(part) = self.partition.as_mut() {
            part.abandon(error);
        }
    }

    /// The rows this part owns as particles of their own (gas first, then
    /// the boundary rows it owns): what its totals and snapshots read.
    pub(super) fn owned_rows(&self) -> (Particles<D>, usize) {
        let p = &self.particles;
        let owned = p.column(OWNED).unwrap_or(&[]);
        let mine = |i: usize| owned.get(i).is_none_or(|&o| o != 0.0);
        let mut out = Particles::<D>::default();
        for c in &p.extra {
            out.add_column(c.spec);
        }
        let mut row = Vec::with_capacity(p.packed_len());
        let mut gas = 0;
        for gas_rows in [true, false] {
            for i in (0..p.len()).filter(|&i| p.kind[i].is_gas() == gas_rows && mine(i)) {
                row.clear();
                p.pack_row(i, &mut row);
                out.push_packed(&row)
                    .expect("a row packed from the same columns");
                gas += gas_rows as usize;
            }
        }
        (out, gas)
    }
}
