//! sphgas across MPI ranks (issue 15). What is here so far: the halo
//! exchange of a decomposition ([`sphgas::decomposition`]) over MPI — every
//! rank sends each other rank the particles of its own within that rank's
//! search reach, decided from its own particles and the ranks' boxes alone —
//! and the checks that it delivers exactly the halo the decomposition
//! defines. The distributed step itself is not built yet (mpi/README.md).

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
    let offsets = |c: &[Count]| {
        c.iter()
            .scan(0, |at, &n| {
                let here = *at;
                *at += n;
                Some(here)
            })
            .collect::<Vec<Count>>()
    };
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
