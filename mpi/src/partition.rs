//! [`MpiPartition`]: a [`sphgas::partition::Partition`] over an MPI
//! communicator, so that a [`sphgas::Sim`] on every rank steps as one
//! simulation of the whole gas.
//!
//! The regions are those of a [`Decomposition`] of the initial gas; a
//! particle belongs to the rank whose region holds it
//! ([`Decomposition::locate`]). When the load drifts — the largest rank's
//! gas over the mean beyond the partition's limit
//! ([`MpiPartition::with_rebalance`]) — an exchange first bisects the
//! current gas again, all ranks together without gathering it
//! ([`Decomposition::bisect_collective`], so every rank gets the same
//! regions), and the migration of step 2 moves the particles to their new
//! owners. A rank starts from its own part of the scene
//! ([`sphgas::Scene::build_part`]; through the C API,
//! [`sphgas::Sim::add_hosted_gas`]); the first exchange keeps each rank's own particles and every
//! boundary particle (walls are fixed and few: each rank keeps them all,
//! and owns those in its region). At every exchange:
//!
//! 1. every rank's largest h (gas and walls) and its own gas count are
//!    gathered: H, and the imbalance (which may rebalance, above);
//! 2. owned gas outside the region goes to its owner, with the state saved
//!    at the start of the step, the first stage's rates and the half-kick
//!    energy (one all-to-all of counts, one of records);
//! 3. every rank sends each other rank copies of its own particles within
//!    `depth` bands of width w = reach · H of that rank's region, where
//!    reach is the scheme's pair reach in units of h (growth of h within a
//!    list set included). A band-k copy is needed by the sums of band k − 1:
//!    the owned particles' rates need band 1's state and derived fields,
//!    band 1's derived fields (summation density) band 2's positions, the
//!    compatible energy update band 1's rates, and so on
//!    ([`sphgas::Sim::halo_depth`]).
//!    Copies of the outermost band are [`Kind::Halo`] rows (state as sent,
//!    not derived here: their own neighbourhoods are cut off); the inner
//!    ones are gas rows that this rank derives as their owner does.
//!
//! Every call starts with a reduction of the ranks' status, so a rank that
//! failed ([`MpiPartition::abandon`]) stops every other at its next call
//! with its message, never a hang.

use crate::offsets_into;
use mpi::collective::SystemOperation;
use mpi::datatype::{Partition as Split, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;
use sphgas::decomposition::{Decomposition, RankBox};
use sphgas::hydro::{Rates, TimestepCriteria};
use sphgas::io::checkpoint::{Decoder, Encoder};
use sphgas::particles::{Kind, Particles};
use sphgas::partition::{Partition, Rows, OWNED};
use sphgas::search::Geometry;
use sphgas::{Error, ErrorKind, Result, Sim, Vector};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// What the exchanges have moved, for the summary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExchangeStats {
    pub exchanges: u64,
    /// Owned gas particles that moved to another rank.
    pub migrated: u64,
    /// Copies received, summed over exchanges.
    pub copies: u64,
    /// Wall seconds in the exchanges and reductions (waiting included).
    pub seconds: f64,
    /// Times the regions were bisected again.
    pub rebalances: u64,
    /// The largest rank's own gas over the mean, at the last exchange
    /// (before it rebalanced, if it did) and the largest of all exchanges.
    pub imbalance: f64,
    pub imbalance_max: f64,
}

/// The default limit of [`MpiPartition::with_rebalance`]: the largest
/// rank's gas 10 % above the mean.
pub const REBALANCE_AT: f64 = 1.1;

/// A rank's side of a distributed run.
pub struct MpiPartition<const D: usize> {
    comm: Comm,
    rank: usize,
    size: usize,
    decomposition: Decomposition<D>,
    /// Every rank's region (outer sides at infinity where nothing wraps).
    regions: Vec<RankBox<D>>,
    /// The box the regions tile, and its periodic axes.
    domain: RankBox<D>,
    wrapping: [bool; D],
    geometry: Geometry<D>,
    /// Bisect again when the largest rank's gas exceeds this many times
    /// the mean (never when `None`).
    rebalance: Option<f64>,
    /// The pair lists' reach in units of max(h_i, h_j), and the kernel's
    /// support: h may grow by reach/support within one exchange.
    reach: f64,
    support: f64,
    depth: usize,
    /// The first exchange: every rank holds its own gas (its part of the
    /// scene, [`sphgas::Scene::build_part`], or the whole gas, gathered
    /// through the C API) and no copies.
    first: bool,
    /// The largest h of the last exchange (H).
    widest_h: f64,
    /// A failure has been agreed: every call fails with it.
    failed: Option<Error>,
    /// Reused buffers: records to send by rank, counts, received records,
    /// the rows being rebuilt.
    send: Vec<Vec<f64>>,
    flat: Vec<f64>,
    recv: Vec<f64>,
    stage: Vec<f64>,
    drift: Vec<f64>,
    keep: Vec<usize>,
    counts: Vec<Count>,
    incoming: Vec<Count>,
    /// Every rank's (largest h, own gas count).
    loads: Vec<f64>,
    send_at: Vec<Count>,
    recv_at: Vec<Count>,
    /// Shared with whoever asked ([`MpiPartition::stats`]): the partition
    /// itself moves into the simulation.
    stats: Arc<Mutex<ExchangeStats>>,
}

/// The communicator, moved with the simulation that holds it. The engine
/// calls a partition only from the thread that steps the simulation (its
/// worker threads never do), so MPI sees one thread at a time; a host that
/// steps from another thread than the one that initialised MPI must ask for
/// at least `MPI_THREAD_SERIALIZED`.
struct Comm(SimpleCommunicator);

// SAFETY: see `Comm`: the handle is used by one thread at a time, never
// concurrently; MPI handles are not tied to the thread that made them.
unsafe impl Send for Comm {}

impl<const D: usize> MpiPartition<D> {
    /// The partition of `comm`'s ranks over `decomposition` (one region a
    /// rank) of `domain` (periodic along `wrapping`), for pairs within
    /// `reach` · max(h_i, h_j) of a kernel of support `support`, `depth`
    /// bands deep ([`sphgas::Sim::halo_depth`]); rebalanced at
    /// [`REBALANCE_AT`].
    pub fn new(
        comm: &SimpleCommunicator,
        decomposition: Decomposition<D>,
        domain: RankBox<D>,
        wrapping: [bool; D],
        reach: f64,
        support: f64,
        depth: usize,
    ) -> Result<Self> {
        let args = (decomposition, domain, wrapping, reach, support, depth);
        Self::on(comm.duplicate(), args)
    }

    /// [`MpiPartition::new`] on `comm` itself (not collective).
    fn on(
        comm: SimpleCommunicator,
        (decomposition, domain, wrapping, reach, support, depth): (
            Decomposition<D>,
            RankBox<D>,
            [bool; D],
            f64,
            f64,
            usize,
        ),
    ) -> Result<Self> {
        let geometry = Geometry::new(&domain.lo, &domain.hi, wrapping);
        let size = comm.size() as usize;
        if decomposition.ranks() != size {
            return Err(Error::InvalidArgument {
                name: "decomposition".into(),
                reason: format!("{} regions for {size} ranks", decomposition.ranks()),
            });
        }
        if !(reach >= support && support > 0.0 && depth >= 1) {
            return Err(Error::InvalidArgument {
                name: "reach".into(),
                reason: format!("reach {reach}, support {support}, depth {depth}"),
            });
        }
        let regions = (0..size)
            .map(|r| decomposition.region(r, wrapping))
            .collect();
        Ok(MpiPartition {
            rank: comm.rank() as usize,
            comm: Comm(comm),
            size,
            decomposition,
            regions,
            domain,
            wrapping,
            geometry,
            rebalance: Some(REBALANCE_AT),
            reach,
            support,
            depth,
            first: true,
            widest_h: 0.0,
            failed: None,
            send: vec![Vec::new(); size],
            flat: Vec::new(),
            recv: Vec::new(),
            stage: Vec::new(),
            drift: Vec::new(),
            keep: Vec::new(),
            counts: Vec::new(),
            incoming: Vec::new(),
            loads: Vec::new(),
            send_at: Vec::new(),
            recv_at: Vec::new(),
            stats: Arc::default(),
        })
    }

    /// The partition of a part built by [`sphgas::Scene::build_part`] or
    /// [`Sim::add_hosted_gas`] (the rank's own gas of `decomposition`, before its first
    /// derivation), for the pair reach, kernel support and halo depth of
    /// `sim`'s scheme.
    pub fn for_part(
        comm: &SimpleCommunicator,
        sim: &Sim<D>,
        decomposition: Decomposition<D>,
    ) -> Result<Self> {
        let domain = RankBox {
            lo: sim.domain().lo,
            hi: sim.domain().hi,
        };
        MpiPartition::new(
            comm,
            decomposition,
            domain,
            sim.boundaries().wrapping(),
            sim.search_reach(),
            sim.support(),
            sim.halo_depth(),
        )
    }

    /// Rebalance when the largest rank's own gas exceeds `limit` times the
    /// mean (`None`: keep the first regions for the whole run). The limit
    /// is above 1.
    pub fn with_rebalance(mut self, limit: Option<f64>) -> Result<Self> {
        if let Some(l) = limit {
            if !(l.is_finite() && l > 1.0) {
                return Err(Error::InvalidArgument {
                    name: "rebalance".into(),
                    reason: format!(
                        "{l}: the limit on the largest rank's gas over the mean is above 1"
                    ),
                });
            }
        }
        self.rebalance = limit;
        Ok(self)
    }

    /// The partition of a part resumed from its checkpoint
    /// ([`sphgas::Sim::from_part_checkpoint`]): the regions, the rebalance
    /// limit and the counts [`Partition::save`] wrote, on the same ranks
    /// (refused on another number of ranks or another rank's file).
    /// `comm` is the partition's own communicator (a duplicate of the
    /// run's, made by every rank before it reads its file): nothing here
    /// is collective, so a rank that fails does not leave the others
    /// waiting.
    pub fn resume(comm: SimpleCommunicator, sim: &Sim<D>, bytes: &[u8]) -> Result<Self> {
        let bad = |reason: String| Error::Checkpoint {
            file: "checkpoint".into(),
            reason,
        };
        let mut d = Decoder::new(bytes);
        let saved = (|| -> std::result::Result<_, String> {
            d.section("mpi partition")?;
            let (size, rank) = (d.u64()? as usize, d.u64()? as usize);
            let limit = d.option_f64()?;
            let counts = d.u64s()?;
            let reals = d.f64s()?;
            let decomposition = Decomposition::decode_regions(&mut d, size)?;
            d.finish()?;
            Ok((size, rank, limit, counts, reals, decomposition))
        })();
        let (size, rank, limit, counts, reals, decomposition) = saved.map_err(bad)?;
        if size != comm.size() as usize || rank != comm.rank() as usize {
            return Err(bad(format!(
                "it is rank {rank}'s part of a run on {size} ranks; this is rank {} of {}",
                comm.rank(),
                comm.size()
            )));
        }
        if counts.len() != 4 || reals.len() != 3 {
            return Err(bad("the partition's counters are incomplete".into()));
        }
        let domain = RankBox {
            lo: sim.domain().lo,
            hi: sim.domain().hi,
        };
        let wrapping = sim.boundaries().wrapping();
        let (reach, support, depth) = (sim.search_reach(), sim.support(), sim.halo_depth());
        let args = (decomposition, domain, wrapping, reach, support, depth);
        let mut part = MpiPartition::on(comm, args)?.with_rebalance(limit)?;
        part.first = false;
        part.count(|s| {
            *s = ExchangeStats {
                exchanges: counts[0],
                migrated: counts[1],
                copies: counts[2],
                rebalances: counts[3],
                seconds: reals[0],
                imbalance: reals[1],
                imbalance_max: reals[2],
            }
        });
        Ok(part)
    }

    /// What the exchanges have done so far, readable after the partition
    /// has moved into its simulation.
    pub fn stats(&self) -> Arc<Mutex<ExchangeStats>> {
        Arc::clone(&self.stats)
    }

    fn count(&self, f: impl FnOnce(&mut ExchangeStats)) {
        if let Ok(mut s) = self.stats.lock() {
            f(&mut s);
        }
    }

    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The ranks' status: `Err` with the failed rank's error if one has
    /// called [`Partition::abandon`] (or this one did).
    fn check(&mut self) -> Result<()> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        self.agree(None)
    }

    /// [`agree`] over this partition's communicator; a failure is kept.
    fn agree(&mut self, mine: Option<&Error>) -> Result<()> {
        let agreed = agree(&self.comm.0, mine);
        if let Err(e) = &agreed {
            self.failed = Some(e.clone());
        }
        agreed
    }

    /// The band of a copy of a particle at `x` for rank `r`: 1 within w of
    /// its region, 2 within 2w, …; `None` beyond the last.
    fn band(&self, x: &Vector<D>, r: usize, width: f64) -> Option<usize> {
        let d = self.regions[r].distance(x, &self.geometry);
        let band = (d / width).floor() as usize + 1;
        (band <= self.depth).then_some(band)
    }

    /// Send `self.send[r]` to every rank r (an all-to-all of counts, then
    /// of the values); the received values, grouped by source rank in
    /// increasing rank, land in `self.recv`.
    fn all_to_all(&mut self) {
        let comm = &self.comm.0;
        self.counts.clear();
        self.counts
            .extend(self.send.iter().map(|s| s.len() as Count));
        self.incoming.clear();
        self.incoming.resize(self.size, 0);
        comm.all_to_all_into(&self.counts[..], &mut self.incoming[..]);
        offsets_into(&self.counts, &mut self.send_at);
        offsets_into(&self.incoming, &mut self.recv_at);
        self.flat.clear();
        for s in &self.send {
            self.flat.extend_from_slice(s);
        }
        let total: Count = self.incoming.iter().sum();
        self.recv.clear();
        self.recv.resize(total as usize, 0.0);
        let out = Split::new(&self.flat[..], &self.counts[..], &self.send_at[..]);
        let mut into = PartitionMut::new(&mut self.recv[..], &self.incoming[..], &self.recv_at[..]);
        comm.all_to_all_varcount_into(&out, &mut into);
    }
}

/// One reduction of the ranks' status; `mine` is this rank's failure.
/// The lowest failed rank's message is broadcast; every rank then returns
/// the same [`Error::Part`] (the failed rank its own error). Collective.
pub fn agree<C: Communicator>(comm: &C, mine: Option<&Error>) -> Result<()> {
    let (rank, size) = (comm.rank(), comm.size());
    let me = if mine.is_some() { rank } else { size };
    let mut first = 0i32;
    comm.all_reduce_into(&me, &mut first, SystemOperation::min());
    if first >= size {
        return Ok(());
    }
    let root = comm.process_at_rank(first);
    let (mut bytes, mut head) = (Vec::new(), [0u64; 2]);
    if first == rank {
        let e = mine.expect("the failed rank has its error");
        bytes = e.to_string().into_bytes();
        head = [bytes.len() as u64, e.kind().code()];
    }
    root.broadcast_into(&mut head[..]);
    bytes.resize(head[0] as usize, 0);
    root.broadcast_into(&mut bytes[..]);
    Err(match mine {
        Some(e) if first == rank => e.clone(),
        _ => Error::Part {
            part: first as usize,
            message: String::from_utf8_lossy(&bytes).into_owned(),
            kind: ErrorKind::from_code(head[1]).expect("a kind the failed rank coded"),
        },
    })
}

/// The layout of a record: a particle row, its saved row, its rates and
/// its half-kick energy.
#[derive(Clone, Copy)]
struct Record {
    row: usize,
    owned_at: usize,
}

impl Record {
    fn of<const D: usize>(p: &Particles<D>) -> Result<Self> {
        let k = p
            .extra
            .iter()
            .position(|c| c.spec.name == OWNED)
            .ok_or_else(|| Error::NotReady("the particles have no `owned` column".into()))?;
        Ok(Record {
            row: p.packed_len(),
            owned_at: 2 + 2 * D + 6 + k,
        })
    }
    fn len<const D: usize>(&self) -> usize {
        2 * self.row + Rates::<D>::PACKED_LEN + 1
    }
}

/// Append row `i`'s record to `out`, marked owned or not, of kind `kind`
/// if given.
fn pack<const D: usize>(
    rows: &Rows<'_, D>,
    layout: Record,
    i: usize,
    owned: bool,
    kind: Option<Kind>,
    out: &mut Vec<f64>,
) {
    let start = out.len();
    rows.particles.pack_row(i, out);
    out[start + layout.owned_at] = owned as u8 as f64;
    if let Some(k) = kind {
        out[start + 1] = k as u8 as f64;
    }
    if rows.saved.len() == rows.particles.len() {
        rows.saved.pack_row(i, out);
    } else {
        out.extend_from_within(start..start + layout.row);
    }
    rows.rates[i].pack(out);
    out.push(rows.half_energy.get(i).copied().unwrap_or(0.0));
}

impl<const D: usize> Partition<D> for MpiPartition<D> {
    fn exchange(&mut self, rows: Rows<'_, D>) -> Result<()> {
        self.check()?;
        let clock = Instant::now();
        let result = self.exchange_rows(rows);
        let seconds = clock.elapsed().as_secs_f64();
        self.count(|s| {
            s.seconds += seconds;
            s.exchanges += 1;
        });
        result
    }

    fn after_density(&mut self, p: &Particles<D>, gas: usize) -> Result<()> {
        // Copies within the halo were derived from complete neighbourhoods
        // as long as h stayed within the reach the bands were cut for.
        let limit = self.widest_h * self.reach / self.support;
        match (0..gas).find(|&i| p.smoothing_length[i] > limit * (1.0 + 1e-12)) {
            None => Ok(()),
            Some(i) => Err(Error::NotReady(format!(
                "particle {}'s h grew to {} in one evaluation, beyond the {limit} that \
                 rank {}'s halo was cut for",
                p.id[i], p.smoothing_length[i], self.rank
            ))),
        }
    }

    fn timestep(
        &mut self,
        c: TimestepCriteria,
        boundary: Option<f64>,
    ) -> Result<(TimestepCriteria, Option<f64>)> {
        self.check()?;
        let clock = Instant::now();
        let comm = &self.comm.0;
        let small = [
            c.dt_force,
            c.dt_courant,
            c.dt_energy,
            boundary.unwrap_or(f64::INFINITY),
        ];
        let large = [c.max_mu, c.max_signal_speed];
        let (mut s, mut l) = ([0.0f64; 4], [0.0f64; 2]);
        comm.all_reduce_into(&small[..], &mut s[..], SystemOperation::min());
        comm.all_reduce_into(&large[..], &mut l[..], SystemOperation::max());
        let seconds = clock.elapsed().as_secs_f64();
        self.count(|s| s.seconds += seconds);
        let criteria = TimestepCriteria {
            dt_force: s[0],
            dt_courant: s[1],
            dt_energy: s[2],
            max_mu: l[0],
            max_signal_speed: l[1],
        };
        Ok((criteria, boundary.map(|_| s[3])))
    }

    fn any(&mut self, flag: bool) -> Result<bool> {
        self.check()?;
        let mut any = 0i32;
        self.comm
            .0
            .all_reduce_into(&(flag as i32), &mut any, SystemOperation::max());
        Ok(any != 0)
    }

    fn save(&self) -> Vec<u8> {
        let s = self.stats.lock().map(|s| *s).unwrap_or_default();
        let mut e = Encoder::default();
        e.section("mpi partition");
        e.u64(self.size as u64);
        e.u64(self.rank as u64);
        e.option_f64(self.rebalance);
        e.u64s(&[s.exchanges, s.migrated, s.copies, s.rebalances]);
        e.f64s(&[s.seconds, s.imbalance, s.imbalance_max]);
        self.decomposition.encode_regions(&mut e);
        e.bytes
    }

    fn abandon(&mut self, error: &Error) {
        if self.failed.is_none() {
            let _ = self.agree(Some(error));
        }
    }
}

impl<const D: usize> MpiPartition<D> {
    /// New regions from every rank's own gas (rows `0..gas` that `mine`
    /// says are owned), bisected together without gathering them
    /// ([`Decomposition::bisect_collective`]: reductions of counts and
    /// coordinates, so every rank gets the same regions). Collective.
    fn bisect_again(
        &mut self,
        p: &Particles<D>,
        gas: usize,
        mine: &dyn Fn(usize) -> bool,
    ) -> Result<()> {
        let own: Vec<Vector<D>> = (0..gas)
            .filter(|&i| mine(i))
            .map(|i| p.position[i])
            .collect();
        let mut reduce = Reduction(&self.comm.0);
        self.decomposition =
            Decomposition::bisect_collective(&own, &self.domain, self.size, &mut reduce)?;
        self.regions = (0..self.size)
            .map(|r| self.decomposition.region(r, self.wrapping))
            .collect();
        self.count(|s| s.rebalances += 1);
        Ok(())
    }

    fn exchange_rows(&mut self, rows: Rows<'_, D>) -> Result<()> {
        let layout = Record::of(rows.particles)?;
        let width = layout.len::<D>();
        let p = &*rows.particles;
        let n = p.len();
        let gas = *rows.gas;
        let owned = p.column(OWNED).expect("checked by Record::of");
        let mine = |i: usize| owned[i] != 0.0;
        // Rows that have one owner: gas and the flow sides' drifting buffer
        // particles (walls are fixed: every rank keeps them all).
        let travels = |i: usize| i < gas || p.kind[i].drifts();
        // 1. H over every rank's own gas and the walls; every rank's own
        //    gas count, and the regions bisected again if they drifted
        //    apart (not on the first exchange: the regions were just made).
        let local_h = (0..n)
            .filter(|&i| (i < gas && mine(i)) || (i >= gas && p.kind[i] != Kind::Halo))
            .map(|i| p.smoothing_length[i])
            .fold(0.0f64, f64::max);
        let own_gas = (0..gas).filter(|&i| mine(i)).count();
        self.loads.clear();
        self.loads.resize(2 * self.size, 0.0);
        self.comm
            .0
            .all_gather_into(&[local_h, own_gas as f64][..], &mut self.loads[..]);
        let widest = self.loads.iter().step_by(2).fold(0.0f64, |m, &h| m.max(h));
        self.widest_h = widest;
        let band_width = self.reach * widest;
        if !self.first {
            let counts = self.loads.iter().skip(1).step_by(2);
            let (largest, total) = counts.fold((0.0f64, 0.0), |(m, t), &c| (m.max(c), t + c));
            let imbalance = if total > 0.0 {
                largest * self.size as f64 / total
            } else {
                1.0
            };
            self.count(|s| {
                s.imbalance = imbalance;
                s.imbalance_max = s.imbalance_max.max(imbalance);
            });
            if self.rebalance.is_some_and(|limit| imbalance > limit) {
                self.bisect_again(p, gas, &mine)?;
            }
        }
        // 2. Own rows to their owner (on the first exchange every rank has
        //    its own gas, and perhaps others': each keeps its own, none is
        //    sent). Copies are dropped: they come again in step 3.
        self.keep.clear();
        let mut migrated = 0u64;
        for s in &mut self.send {
            s.clear();
        }
        for i in (0..n).filter(|&i| travels(i) && mine(i)) {
            let owner = self.decomposition.locate(&p.position[i]);
            if owner == self.rank {
                self.keep.push(i);
            } else if !self.first {
                pack(&rows, layout, i, true, None, &mut self.send[owner]);
                migrated += (i < gas) as u64;
            }
        }
        self.all_to_all();
        // The rank's own rows, as records, kept then arrived: gas in
        // `stage`, drifting boundary rows in `drift`.
        let gas_code = Kind::Gas as u8 as f64;
        let halo_code = Kind::Halo as u8 as f64;
        self.stage.clear();
        self.drift.clear();
        for &i in &self.keep {
            let out = if i < gas {
                &mut self.stage
            } else {
                &mut self.drift
            };
            pack(&rows, layout, i, true, None, out);
        }
        for record in self.recv.chunks_exact(width) {
            let out = if record[1] == gas_code {
                &mut self.stage
            } else {
                &mut self.drift
            };
            out.extend_from_slice(record);
        }
        let (own_gas, own_drift) = (self.stage.len() / width, self.drift.len() / width);
        // 3. Copies of the rank's own particles for every other rank; gas
        //    in the outermost band as `Kind::Halo` (drifting rows are never
        //    derived: they keep their kind).
        for s in &mut self.send {
            s.clear();
        }
        let own = self.stage[..own_gas * width]
            .chunks_exact(width)
            .chain(self.drift[..own_drift * width].chunks_exact(width));
        for record in own {
            let x = Vector::<D>::from_fn(|a, _| record[2 + a]);
            for r in (0..self.size).filter(|&r| r != self.rank) {
                if let Some(band) = self.band(&x, r, band_width) {
                    let out = &mut self.send[r];
                    let start = out.len();
                    out.extend_from_slice(record);
                    out[start + layout.owned_at] = 0.0;
                    if band == self.depth && record[1] == gas_code {
                        out[start + 1] = halo_code;
                        out[start + layout.row + 1] = halo_code;
                    }
                }
            }
        }
        self.all_to_all();
        let copies = self.recv.len() / width;
        self.count(|s| {
            s.copies += copies as u64;
            s.migrated += migrated;
        });
        // The rows: own gas, gas copies; the walls; drifting rows, own then
        // copies; the outer band's copies.
        for record in self.recv.chunks_exact(width) {
            if record[1] == gas_code {
                self.stage.extend_from_slice(record);
            } else if record[1] != halo_code {
                self.drift.extend_from_slice(record);
            }
        }
        let gas_rows = self.stage.len() / width;
        for i in (gas..n).filter(|&i| p.kind[i].is_wall()) {
            let here = self.decomposition.locate(&p.position[i]) == self.rank;
            pack(&rows, layout, i, here, None, &mut self.stage);
        }
        self.stage.extend_from_slice(&self.drift);
        for record in self.recv.chunks_exact(width) {
            if record[1] == halo_code {
                self.stage.extend_from_slice(record);
            }
        }
        // Rebuild every buffer kept by row from the records.
        let with_saved = rows.saved.len() == n && n > 0;
        let with_half = rows.half_energy.len() == n && n > 0;
        let total = self.stage.len() / width;
        rows.particles.truncate(0);
        rows.particles.try_reserve(total)?;
        if with_saved {
            rows.saved.truncate(0);
            rows.saved.try_reserve(total)?;
        }
        rows.rates.clear();
        rows.half_energy.clear();
        for record in self.stage.chunks_exact(width) {
            rows.particles.push_packed(&record[..layout.row])?;
            if with_saved {
                rows.saved
                    .push_packed(&record[layout.row..2 * layout.row])?;
            }
            rows.rates.push(Rates::unpack(&record[2 * layout.row..]));
            if with_half {
                rows.half_energy.push(record[width - 1]);
            }
        }
        *rows.gas = gas_rows;
        self.first = false;
        Ok(())
    }
}

/// The reductions of a collective bisection over a communicator.
pub(crate) struct Reduction<'a>(pub(crate) &'a SimpleCommunicator);

impl sphgas::decomposition::Reduce for Reduction<'_> {
    fn sum(&mut self, values: &mut [f64]) -> Result<()> {
        let mine = values.to_vec();
        self.0
            .all_reduce_into(&mine[..], values, SystemOperation::sum());
        Ok(())
    }

    fn min(&mut self, values: &mut [f64]) -> Result<()> {
        let mine = values.to_vec();
        self.0
            .all_reduce_into(&mine[..], values, SystemOperation::min());
        Ok(())
    }
}
