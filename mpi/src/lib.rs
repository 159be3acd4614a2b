//! sphgas across MPI ranks (issue 15): [`partition::MpiPartition`], the
//! [`sphgas::partition::Partition`] that makes a simulation on every rank
//! step as one (rows to their owners, copies of the neighbours' particles
//! in, the time step and every whole-step decision reduced), the gathering
//! of the ranks' snapshots and totals, and the halo exchange's check
//! against the decomposition's own halo ([`exchange_halos`]).

pub mod checkpoint;
pub mod ffi;
pub mod partition;

use mpi::collective::SystemOperation;
use mpi::datatype::{Partition, PartitionMut};
use mpi::traits::*;
use mpi::Count;
use sphgas::decomposition::{Decomposition, RankBox};
use sphgas::parallel::Exec;
use sphgas::search::{CellList, Geometry, PairList};
use sphgas::{CubicSpline, Kernel, KernelKind, QuinticSpline, Vector, WendlandC2, WendlandC4};

/// f64s a halo particle takes on the wire: its id (the bits of the u64),
/// its position, its search radius, mass and smoothing length.
pub const fn record_len(dimension: usize) -> usize {
    dimension + 4
}

/// One particle as it crosses between ranks (what the density sum needs of
/// a neighbour).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HaloParticle<const D: usize> {
    pub id: u64,
    pub position: Vector<D>,
    pub radius: f64,
    pub mass: f64,
    pub smoothing_length: f64,
}

/// The particles of this rank that rank `r` needs: those closer to `r`'s
/// box than their own radius or the widest radius of `r`'s particles
/// (`widest[r]`), the rule of [`Decomposition::halos`] taken from this
/// rank's side. Returns per rank the indices into `mine`, in its order.
pub fn sends<const D: usize>(
    decomposition: &Decomposition<D>,
    me: usize,
    mine: &[HaloParticle<D>],
    widest: &[f64],
    geometry: &Geometry<D>,
) -> Vec<Vec<usize>> {
    (0..decomposition.ranks())
        .map(|r| {
            if r == me {
                return Vec::new();
            }
            let b = decomposition.bounds(r);
            (0..mine.len())
                .filter(|&k| {
                    b.distance(&mine[k].position, geometry) < mine[k].radius.max(widest[r])
                })
                .collect()
        })
        .collect()
}

/// Exchange the halos: `mine` are this rank's particles, and every rank
/// receives the particles of the others its box needs. The widest radius
/// of every rank is gathered first (one allgather), then the counts (one
/// all-to-all) and the records (one variable all-to-all). The result is
/// grouped by source rank in increasing rank, each group in the sender's
/// order.
pub fn exchange_halos<C: Communicator, const D: usize>(
    comm: &C,
    decomposition: &Decomposition<D>,
    mine: &[HaloParticle<D>],
    geometry: &Geometry<D>,
) -> Vec<HaloParticle<D>> {
    let size = comm.size() as usize;
    let me = comm.rank() as usize;
    assert_eq!(decomposition.ranks(), size, "one box per rank");
    let own_widest = mine.iter().map(|p| p.radius).fold(0.0, f64::max);
    let mut widest = vec![0.0f64; size];
    comm.all_gather_into(&own_widest, &mut widest[..]);
    let to = sends(decomposition, me, mine, &widest, geometry);
    let w = record_len(D);
    let mut send = Vec::with_capacity(to.iter().map(Vec::len).sum::<usize>() * w);
    let mut counts = Vec::with_capacity(size);
    for list in &to {
        for &k in list {
            let p = &mine[k];
            send.push(f64::from_bits(p.id));
            send.extend(p.position.iter().copied());
            send.push(p.radius);
            send.push(p.mass);
            send.push(p.smoothing_length);
        }
        counts.push((list.len() * w) as Count);
    }
    let mut incoming = vec![0 as Count; size];
    comm.all_to_all_into(&counts[..], &mut incoming[..]);
    let (send_at, recv_at) = (offsets(&counts), offsets(&incoming));
    let total: Count = incoming.iter().sum();
    let mut recv = vec![0.0f64; total as usize];
    {
        let out = Partition::new(&send[..], &counts[..], &send_at[..]);
        let mut into = PartitionMut::new(&mut recv[..], &incoming[..], &recv_at[..]);
        comm.all_to_all_varcount_into(&out, &mut into);
    }
    recv.chunks_exact(w)
        .map(|r| HaloParticle {
            id: r[0].to_bits(),
            position: Vector::<D>::from_fn(|a, _| r[1 + a]),
            radius: r[1 + D],
            mass: r[2 + D],
            smoothing_length: r[3 + D],
        })
        .collect()
}

/// The summation density at fixed h, ρ_i = Σ_j m_j W(r_ij, h_i) over the
/// pair list (r_ij < support·max(h_i, h_j)), of the first `count` of
/// `particles` with all of them as neighbours: on one process all the gas,
/// on a rank its own particles followed by its halo. The same function on
/// both, so the two can be compared.
pub fn summation_density<const D: usize>(
    particles: &[HaloParticle<D>],
    count: usize,
    kernel: KernelKind,
    domain: &RankBox<D>,
    geometry: &Geometry<D>,
    wrapping: [bool; D],
) -> sphgas::Result<Vec<f64>> {
    match kernel {
        KernelKind::CubicSpline => {
            density::<CubicSpline, D>(particles, count, domain, geometry, wrapping)
        }
        KernelKind::QuinticSpline => {
            density::<QuinticSpline, D>(particles, count, domain, geometry, wrapping)
        }
        KernelKind::WendlandC2 => {
            density::<WendlandC2, D>(particles, count, domain, geometry, wrapping)
        }
        KernelKind::WendlandC4 => {
            density::<WendlandC4, D>(particles, count, domain, geometry, wrapping)
        }
    }
}

fn density<K: Kernel, const D: usize>(
    particles: &[HaloParticle<D>],
    count: usize,
    domain: &RankBox<D>,
    geometry: &Geometry<D>,
    wrapping: [bool; D],
) -> sphgas::Result<Vec<f64>> {
    let position: Vec<Vector<D>> = particles.iter().map(|p| p.position).collect();
    let h: Vec<f64> = particles.iter().map(|p| p.smoothing_length).collect();
    let widest = h.iter().copied().fold(0.0, f64::max);
    let mut cells = CellList::<D>::new();
    cells
        .rebuild(
            &position,
            &domain.lo,
            &domain.hi,
            wrapping,
            K::SUPPORT * widest,
        )
        .map_err(|e| sphgas::Error::NotReady(e.to_string()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| sphgas::Error::NotReady(e.to_string()))?;
    let mut pairs = PairList::default();
    pairs.build(
        Exec::new(&pool, position.len()),
        &cells,
        &position,
        &h,
        K::SUPPORT,
    )?;
    Ok((0..count)
        .map(|i| {
            pairs
                .of(i)
                .iter()
                .map(|&j| {
                    let j = j as usize;
                    let r = geometry.separation(&position[i], &position[j]).norm();
                    particles[j].mass * K::w::<D>(r, h[i])
                })
                .sum()
        })
        .collect())
}

/// Where each rank's part starts in a buffer of parts of `counts` values
/// (the exclusive prefix sum), into `at`.
pub(crate) fn offsets_into(counts: &[Count], at: &mut Vec<Count>) {
    at.clear();
    at.extend(counts.iter().scan(0, |sum, &n| {
        let here = *sum;
        *sum += n;
        Some(here)
    }));
}

pub(crate) fn offsets(counts: &[Count]) -> Vec<Count> {
    let mut at = Vec::with_capacity(counts.len());
    offsets_into(counts, &mut at);
    at
}

/// Every rank's snapshot (of the gas it owns) made one on `root`, in id
/// order as one process's: `Some` on the root, `None` elsewhere. The ranks'
/// snapshots have the same columns.
pub fn gather_snapshot<C: Communicator>(
    comm: &C,
    root: i32,
    s: &sphgas::Snapshot,
) -> Option<sphgas::Snapshot> {
    let d = s.dimension;
    let width = 1 + 2 * d + 6 + s.extra.len();
    let mut mine = Vec::with_capacity(s.len() * width);
    for k in 0..s.len() {
        mine.push(f64::from_bits(s.id[k]));
        mine.extend_from_slice(&s.position[k * d..(k + 1) * d]);
        mine.extend_from_slice(&s.velocity[k * d..(k + 1) * d]);
        mine.extend([
            s.density[k],
            s.pressure[k],
            s.internal_energy[k],
            s.mass[k],
            s.smoothing_length[k],
            s.sound_speed[k],
        ]);
        mine.extend(s.extra.iter().map(|(_, v)| v[k]));
    }
    let count = mine.len() as Count;
    let process = comm.process_at_rank(root);
    if comm.rank() != root {
        process.gather_into(&count);
        process.gather_varcount_into(&mine[..]);
        return None;
    }
    let mut counts = vec![0 as Count; comm.size() as usize];
    process.gather_into_root(&count, &mut counts[..]);
    let at = offsets(&counts);
    let mut all = vec![0.0f64; counts.iter().sum::<Count>() as usize];
    {
        let mut into = PartitionMut::new(&mut all[..], &counts[..], &at[..]);
        process.gather_varcount_into_root(&mine[..], &mut into);
    }
    let mut rows: Vec<&[f64]> = all.chunks_exact(width).collect();
    rows.sort_by_key(|r| r[0].to_bits());
    let column = |c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f64>>();
    let s0 = 1 + 2 * d;
    Some(sphgas::Snapshot {
        dimension: d,
        time: s.time,
        id: rows.iter().map(|r| r[0].to_bits()).collect(),
        position: rows
            .iter()
            .flat_map(|r| r[1..1 + d].iter().copied())
            .collect(),
        velocity: rows
            .iter()
            .flat_map(|r| r[1 + d..1 + 2 * d].iter().copied())
            .collect(),
        density: column(s0),
        pressure: column(s0 + 1),
        internal_energy: column(s0 + 2),
        mass: column(s0 + 3),
        smoothing_length: column(s0 + 4),
        sound_speed: column(s0 + 5),
        extra: s
            .extra
            .iter()
            .enumerate()
            .map(|(k, (name, _))| (name.clone(), column(s0 + 6 + k)))
            .collect(),
    })
}

/// Every rank's totals summed (on every rank).
pub fn sum_totals<C: Communicator>(comm: &C, t: &sphgas::Totals) -> sphgas::Totals {
    let mut local = vec![
        t.mass,
        t.kinetic_energy,
        t.internal_energy,
        t.wall_energy,
        t.potential_energy,
    ];
    local.extend(t.momentum.iter().copied());
    let mut sum = vec![0.0f64; local.len()];
    comm.all_reduce_into(&local[..], &mut sum[..], SystemOperation::sum());
    let mut out = *t;
    out.mass = sum[0];
    out.kinetic_energy = sum[1];
    out.internal_energy = sum[2];
    out.wall_energy = sum[3];
    out.potential_energy = sum[4];
    for (m, v) in out.momentum.iter_mut().zip(&sum[5..]) {
        *m = *v;
    }
    out
}
