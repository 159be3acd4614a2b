//! A simulation as one part of a larger one: a rank of a distributed run
//! (the crate `sphgas-mpi`). The engine stays what it is on one process;
//! a [`Partition`] set on a [`crate::Sim`] is called where the parts must
//! trade, and costs nothing when there is none:
//!
//! - before every derivation of the state from moved positions (the
//!   initial one, and once per force evaluation: after RK2's predictor and
//!   corrector, after the leapfrog's drift), [`Partition::exchange`] gives
//!   the particles that left this part's region to their new owners and
//!   brings in copies of the other parts' particles that this part's sums
//!   reach — rows with everything the step keeps by row (the state saved at
//!   the start of the step, the first stage's rates, the leapfrog's half-kick
//!   energy), so that a copy takes part in the sums exactly as its original;
//!   and again before another density round for wider lists (h that outgrew
//!   the lists outgrew the copies' bands too);
//! - the time step's criteria and every decision one part takes that
//!   changes the whole step (another density round for wider lists, a
//!   boundary that changed rows) are reduced over the parts.
//!
//! Rows this part owns have 1 in the column [`OWNED`], copies 0. Copies are
//! gas rows (the part derives their state as their owner does, from the
//! copies further out) or, at the outer edge of the halo, [`Kind::Halo`]
//! rows with the state their owner sent. The time step, the totals and
//! snapshots read only the owned rows.
//!
//! [`Kind::Halo`]: crate::particles::Kind::Halo

use crate::hydro::{Rates, TimestepCriteria};
use crate::particles::{ColumnSpec, Particles};
use crate::Result;

/// The name of the column that marks the rows a part owns (1) and the
/// copies of other parts' particles (0). Not written into snapshots.
pub const OWNED: &str = "owned";

/// The [`OWNED`] column: a particle is its part's own until an exchange
/// says otherwise.
pub fn owned_column() -> ColumnSpec {
    ColumnSpec {
        name: OWNED,
        initial: 1.0,
        output: false,
    }
}

/// The rows of a part at an exchange, with what the step keeps by row.
/// The exchange may remove, add and reorder rows, each buffer with the
/// particles: row i of `saved`, `rates` and `half_energy` (when they are
/// not empty) belongs to row i of `particles`. Rows `0..gas` are gas.
pub struct Rows<'a, const D: usize> {
    pub particles: &'a mut Particles<D>,
    /// The state at the start of the step (empty before the first step).
    pub saved: &'a mut Particles<D>,
    /// The rates of the step's first evaluation: RK2's k1 at the start of
    /// the step, the leapfrog's a_n.
    pub rates: &'a mut Vec<Rates<D>>,
    /// E after the leapfrog's opening half kick with the compatible energy
    /// update (empty otherwise).
    pub half_energy: &'a mut Vec<f64>,
    pub gas: &'a mut usize,
    /// The time of the state.
    pub time: f64,
}

/// How a part trades with the others (see the module doc). Every method
/// is collective: every part calls it at the same point of the same step.
/// A part that fails between two calls calls [`Partition::abandon`]; every
/// other part's next call then returns [`crate::Error::Part`] with the
/// failed part's message, so that all stop, none waits for ever.
pub trait Partition<const D: usize>: Send {
    /// Rows to owners, copies in (see [`Rows`]): the own gas rows first (in
    /// any order), then the gas copies, then the boundary rows; copies'
    /// [`OWNED`] is 0.
    fn exchange(&mut self, rows: Rows<'_, D>) -> Result<()>;
    /// After the density pass of an evaluation: the part checks that the
    /// copies it derived are its owners' (for instance that h did not
    /// outgrow the halo).
    fn after_density(&mut self, particles: &Particles<D>, gas: usize) -> Result<()>;
    /// The criteria over all parts: the smallest Δts, the largest μ and
    /// signal speed; `boundary` the smallest of the boundaries' own limits.
    fn timestep(
        &mut self,
        criteria: TimestepCriteria,
        boundary: Option<f64>,
    ) -> Result<(TimestepCriteria, Option<f64>)>;
    /// Whether any part's `flag` is set.
    fn any(&mut self, flag: bool) -> Result<bool>;
    /// What the partition needs to go on after a restart, stored in the
    /// part's checkpoint ([`crate::Sim::part_checkpoint`]) and given back
    /// to whoever makes the partition again
    /// ([`crate::Sim::from_part_checkpoint`]). Local, not collective.
    fn save(&self) -> Vec<u8>;
    /// This part failed with `error` between two collective calls: tell
    /// the others (at their next call). Nothing when the failure was
    /// another part's, told by this partition.
    fn abandon(&mut self, error: &crate::Error);
}

/// How a simulation configured through the C API becomes one part of a
/// distributed run (the crate `sphgas-mpi`'s `sphgas_mpi_create`): the
/// collective operations [`crate::Sim::add_hosted_gas`] takes the hosts'
/// gas to the parts with, and the partition it then steps with. The
/// handle calls them when it builds the simulation (`sphgas_prepare` or
/// the first step), on every part at once; every method is collective.
pub trait Distribute<const D: usize>: Send {
    /// This part's number, from 0.
    fn rank(&self) -> usize;
    /// How many parts the run has.
    fn ranks(&self) -> usize;
    /// Whether any part failed: `Ok` on every part when none did; else
    /// the lowest failed part gets its own error back and every other an
    /// [`crate::Error::Part`] with its message.
    fn agree(&mut self, mine: Option<&crate::Error>) -> Result<()>;
    /// Sums and minima over the parts (those of the collective bisection).
    fn reduce(&mut self) -> &mut dyn crate::decomposition::Reduce;
    /// All to all: `send` holds, one after the other, `counts[k]` values
    /// for each part k; returns what every part sent this one, in part
    /// order, one after the other.
    fn exchange(&mut self, send: &[f64], counts: &[usize]) -> Result<Vec<f64>>;
    /// The partition of `sim`, this part's rows of the gas
    /// ([`crate::Sim::add_hosted_gas`]; its boundary particles not made
    /// yet), over the regions `decomposition`.
    fn partition(
        &mut self,
        sim: &crate::Sim<D>,
        decomposition: crate::decomposition::Decomposition<D>,
    ) -> Result<Box<dyn Partition<D>>>;
}
