//! What one part of a distributed run holds of the whole initial gas, and
//! how the gas the hosts give their ranks becomes the parts' rows without
//! any rank holding the whole of it.
//!
//! A part holds, as rows, the gas of its own region of the bisection and,
//! as copies the first exchange drops ([`crate::partition::OWNED`] 0), the
//! gas within 3 kernel supports of the largest h of a side that makes
//! boundary particles (the deepest reach of their making: Morris layers 2.5
//! supports, flow buffers 1.25), so that every part makes the whole
//! simulation's boundary particles, ids included. Every other particle of
//! the whole gas only takes its id. [`crate::Scene::build_part`] and the C
//! API's distributed build ([`Sim::add_hosted_gas`]) share this rule.

use super::Sim;
use crate::boundary::{monaghan, WholeGas};
use crate::decomposition::{Decomposition, RankBox};
use crate::domain::{Domain, Side};
use crate::math::Vector;
use crate::partition::Distribute;
use crate::{Error, Result};

/// Which rows part `rank` makes of the whole initial gas (module doc).
pub(crate) struct Share<'a, const D: usize> {
    split: &'a Decomposition<D>,
    rank: usize,
    domain: Domain<D>,
    /// The sides that make boundary particles.
    sides: Vec<(usize, Side)>,
    /// How far from such a side a particle is copied.
    reach: f64,
}

impl<'a, const D: usize> Share<'a, D> {
    /// Part `rank`'s share of the regions `split` in `sim`'s domain, for
    /// gas whose largest h is `whole.smoothing_length`.
    pub(crate) fn new(
        sim: &Sim<D>,
        split: &'a Decomposition<D>,
        rank: usize,
        whole: &WholeGas,
    ) -> Self {
        let kinds = *sim.boundaries();
        Share {
            split,
            rank,
            domain: *sim.domain(),
            sides: (0..D)
                .flat_map(|a| [(a, Side::Low), (a, Side::High)])
                .filter(|&(a, side)| kinds.get(a, side).makes_particles())
                .collect(),
            reach: 3.0 * sim.support() * whole.smoothing_length,
        }
    }

    /// Whether every part holds a particle at `x` (as its own or a copy).
    pub(crate) fn beside_a_side(&self, x: &Vector<D>) -> bool {
        self.sides
            .iter()
            .any(|&(a, side)| self.domain.inside(x, a, side) < self.reach)
    }

    /// The row part `rank` makes of a particle at `x`: its own
    /// (`Some(true)`), a copy (`Some(false)`) or none.
    pub(crate) fn row(&self, x: &Vector<D>) -> Option<bool> {
        match self.split.locate(x) == self.rank {
            true => Some(true),
            false => self.beside_a_side(x).then_some(false),
        }
    }
}

impl<const D: usize> Sim<D> {
    /// What boundary creation reads of a gas particle of the whole gas:
    /// its h (the scheme's rule) and (|v| + c)², folded into `whole`.
    pub(crate) fn fold_whole_gas(
        &self,
        whole: &mut WholeGas,
        mass: f64,
        density: f64,
        velocity: &Vector<D>,
        internal_energy: f64,
    ) {
        let h = self.smoothing_length_for(mass, density);
        let speed2 = monaghan::signal_speed2(&self.eos, velocity, internal_energy);
        whole.smoothing_length = whole.smoothing_length.max(h);
        whole.signal_speed2 = whole.signal_speed2.max(speed2);
    }
}

/// The gas a host gives one rank of a distributed run: columns of one
/// length, in the order the host added the particles.
#[derive(Clone, Copy)]
pub struct HostGas<'a, const D: usize> {
    pub position: &'a [Vector<D>],
    pub velocity: &'a [Vector<D>],
    pub mass: &'a [f64],
    pub density: &'a [f64],
    pub internal_energy: &'a [f64],
}

impl<const D: usize> HostGas<'_, D> {
    fn len(&self) -> usize {
        self.mass.len()
    }
}

/// Values a particle takes on its way to the parts that hold it: its id,
/// whether the receiver owns it (1) or holds a copy (0), position,
/// velocity, mass, density and specific internal energy.
const fn record_len(dimension: usize) -> usize {
    2 * dimension + 5
}

impl<const D: usize> Sim<D> {
    /// This part's rows of a distributed run in which each rank's host
    /// gave its rank some of the gas, `mine` ([`crate::partition::Distribute`];
    /// the C API's `sphgas_mpi_create`), before the first derivation, on
    /// every part at once. The result is what one process given every
    /// rank's gas in rank order would hold of it as [`crate::Scene::build_part`]
    /// splits a scene: the whole gas's ids (rank r's particles after those
    /// of ranks below r), the regions bisected by count over the domain
    /// ([`Decomposition::bisect_collective`]), the rows of the module
    /// doc's rule, the whole gas's largest h and signal speed as the
    /// boundaries' floors. No rank holds more than its own gas, its region's
    /// and the copies beside the wall and flow sides: the particles travel
    /// in one all-to-all ([`Distribute::exchange`]). A failure on one part
    /// is an error on every part. Returns the regions.
    pub fn add_hosted_gas(
        &mut self,
        mine: HostGas<'_, D>,
        distribute: &mut dyn Distribute<D>,
    ) -> Result<Decomposition<D>> {
        let (rank, ranks) = (distribute.rank(), distribute.ranks());
        let n = mine.len();
        let columns = [
            mine.position.len(),
            mine.velocity.len(),
            mine.density.len(),
            mine.internal_energy.len(),
        ];
        let local = if columns.iter().any(|&c| c != n) {
            Err(Error::arg("gas", "the columns differ in length"))
        } else if self.gas > 0 || self.boundary_ready {
            Err(Error::NotReady(
                "hosted gas goes into a simulation without particles".into(),
            ))
        } else {
            Ok(())
        };
        distribute.agree(local.as_ref().err())?;
        // Every rank's count (so the ids) and the whole gas's floors.
        let mut whole = WholeGas::default();
        for i in 0..n {
            let (m, rho) = (mine.mass[i], mine.density[i]);
            let (v, e) = (&mine.velocity[i], mine.internal_energy[i]);
            self.fold_whole_gas(&mut whole, m, rho, v, e);
        }
        let mut counts = vec![0.0; ranks + 2];
        counts[rank] = n as f64;
        counts[ranks] = -whole.smoothing_length;
        counts[ranks + 1] = -whole.signal_speed2;
        let (floors, counts) = {
            let mut floors = [counts[ranks], counts[ranks + 1]];
            distribute.reduce().min(&mut floors)?;
            counts[ranks..].fill(0.0);
            distribute.reduce().sum(&mut counts)?;
            (floors, counts)
        };
        let whole = WholeGas {
            smoothing_length: -floors[0],
            signal_speed2: -floors[1],
        };
        let first: u64 = counts[..rank].iter().map(|&c| c as u64).sum();
        let total: u64 = counts[..ranks].iter().map(|&c| c as u64).sum();
        let domain = RankBox {
            lo: self.domain().lo,
            hi: self.domain().hi,
        };
        let split =
            Decomposition::bisect_collective(mine.position, &domain, ranks, distribute.reduce())?
                .into_regions();
        // Each particle to its owner, and as a copy to every other part
        // when it lies beside a side that makes boundary particles.
        let w = record_len(D);
        let share = Share::new(self, &split, rank, &whole);
        let send = (|| -> Result<(Vec<f64>, Vec<usize>)> {
            let mut counts = vec![0usize; ranks];
            for x in mine.position {
                match share.beside_a_side(x) {
                    true => counts.iter_mut().for_each(|c| *c += w),
                    false => counts[split.locate(x)] += w,
                }
            }
            let values: usize = counts.iter().sum();
            let mut send = Vec::new();
            crate::memory::grow(&mut send, values).map_err(|_| {
                let bytes = 8 * values as u64;
                Error::out_of_memory("the particles to send", bytes, (values / w) as u64)
            })?;
            send.resize(values, 0.0);
            // Where the next record for each part goes.
            let mut at: Vec<usize> = counts
                .iter()
                .scan(0, |sum, &c| {
                    *sum += c;
                    Some(*sum - c)
                })
                .collect();
            for i in 0..n {
                let x = &mine.position[i];
                let owner = split.locate(x);
                let copies = share.beside_a_side(x);
                for (k, at) in at.iter_mut().enumerate() {
                    if k == owner || copies {
                        let r = &mut send[*at..*at + w];
                        r[0] = (first + i as u64) as f64;
                        r[1] = (k == owner) as u8 as f64;
                        for a in 0..D {
                            r[2 + a] = x[a];
                            r[2 + D + a] = mine.velocity[i][a];
                        }
                        r[2 + 2 * D..].copy_from_slice(&[
                            mine.mass[i],
                            mine.density[i],
                            mine.internal_energy[i],
                        ]);
                        *at += w;
                    }
                }
            }
            Ok((send, counts))
        })();
        distribute.agree(send.as_ref().err())?;
        let (send, counts) = send?;
        let held = distribute.exchange(&send, &counts)?;
        drop(send);
        // In part order, each part's in its own order: ascending ids.
        let added = (|| -> Result<()> {
            self.reserve(held.len() / w)?;
            self.set_whole_gas(whole);
            for r in held.chunks_exact(w) {
                let id = r[0] as u64;
                if id < self.next_id || id >= total {
                    return Err(Error::NotReady(format!(
                        "particle {id} arrived out of order (next {} of {total})",
                        self.next_id
                    )));
                }
                self.pass_over_ids(id - self.next_id)?;
                let x = Vector::<D>::from_fn(|a, _| r[2 + a]);
                let v = Vector::<D>::from_fn(|a, _| r[2 + D + a]);
                let (m, rho, e) = (r[2 + 2 * D], r[3 + 2 * D], r[4 + 2 * D]);
                match r[1] != 0.0 {
                    true => self.add_gas(x, v, m, rho, e)?,
                    false => self.add_gas_copy(x, v, m, rho, e)?,
                };
            }
            self.pass_over_ids(total - self.next_id)
        })();
        distribute.agree(added.as_ref().err())?;
        Ok(split)
    }
}
