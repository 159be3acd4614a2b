//! The bisection of a gas that no process holds whole: each rank has some
//! of the particles, and every decision of [`Decomposition::bisect`] — the
//! bounds, each box's count, the particle values on either side of a cut —
//! is a reduction over the ranks instead of a sort of every position. The
//! regions are the serial bisection's of the union of the ranks' particles
//! with unit work, cut for cut, wherever no two particles share the
//! coordinate a cut falls between (there the serial bisection orders them
//! by index, which no rank knows).

use super::{Decomposition, Node, RankBox};
use crate::math::Vector;
use crate::{Error, Result};

/// The reductions a collective bisection needs, over every rank taking part
/// (each call is collective: every rank makes the same calls, with slices
/// of the same length). Sums are of counts, exact in f64 below 2⁵³.
pub trait Reduce {
    /// Element-wise sum over the ranks, in place.
    fn sum(&mut self, values: &mut [f64]) -> Result<()>;
    /// Element-wise minimum over the ranks, in place.
    fn min(&mut self, values: &mut [f64]) -> Result<()>;
}

/// An f64 as a key whose unsigned order is the numbers' order (finite values).
fn key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

fn value(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

impl<const D: usize> Decomposition<D> {
    /// [`Decomposition::bisect`] of the union over the ranks of each one's
    /// `position` (unit work: the counts are balanced), without gathering
    /// them: about 70 reductions of a value per box for each level of the
    /// tree (⌈log₂ ranks⌉ levels), each after a pass over this rank's
    /// particles. Every rank gets the same regions (without particles, as
    /// [`Decomposition::into_regions`]). A non-finite position on any rank
    /// is an error on every rank.
    pub fn bisect_collective(
        position: &[Vector<D>],
        domain: &RankBox<D>,
        ranks: usize,
        reduce: &mut dyn Reduce,
    ) -> Result<Self> {
        if ranks == 0 || ranks >= u32::MAX as usize {
            return Err(Error::arg("ranks", "must be at least 1 and fit u32"));
        }
        let bad = position
            .iter()
            .position(|x| x.iter().any(|v| !v.is_finite()));
        let mut flag = [bad.is_some() as u8 as f64];
        reduce.sum(&mut flag)?;
        if let Some(i) = bad {
            return Err(Error::arg(
                "position",
                format!("particle {i} has a non-finite coordinate"),
            ));
        }
        if flag[0] > 0.0 {
            return Err(Error::arg(
                "position",
                "another rank's particle has a non-finite coordinate",
            ));
        }
        // The box of every position and the domain: the lower ends and the
        // negated upper ends, in one reduction.
        let mut lo_hi = vec![0.0; 2 * D];
        for a in 0..D {
            lo_hi[a] = domain.lo[a];
            lo_hi[D + a] = -domain.hi[a];
            for x in position {
                lo_hi[a] = lo_hi[a].min(x[a]);
                lo_hi[D + a] = lo_hi[D + a].min(-x[a]);
            }
        }
        reduce.min(&mut lo_hi)?;
        let bounds = RankBox {
            lo: Vector::<D>::from_fn(|a, _| lo_hi[a]),
            hi: Vector::<D>::from_fn(|a, _| -lo_hi[D + a]),
        };
        let mut d = Decomposition {
            nodes: Vec::with_capacity(2 * ranks - 1),
            order: Vec::new(),
            owner: Vec::new(),
            leaf: vec![0; ranks],
        };
        d.nodes.push(Node {
            bounds,
            ranks: 0..ranks,
            particles: 0..0,
            children: None,
            cut: (0, 0.0),
        });
        // The node of every particle of this rank at the current level.
        let mut at = vec![0u32; position.len()];
        let mut level = vec![0usize];
        while !level.is_empty() {
            let cutting: Vec<usize> = level
                .iter()
                .copied()
                .filter(|&n| d.nodes[n].ranks.len() >= 2)
                .collect();
            if cutting.is_empty() {
                break;
            }
            let mut slots = vec![usize::MAX; d.nodes.len()];
            for (s, &n) in cutting.iter().enumerate() {
                slots[n] = s;
            }
            let slot = |n: usize| Some(slots[n]).filter(|&s| s != usize::MAX);
            let axis: Vec<usize> = cutting
                .iter()
                .map(|&n| {
                    let e = d.nodes[n].bounds.hi - d.nodes[n].bounds.lo;
                    (0..D).fold(0, |b, a| if e[a] > e[b] { a } else { b })
                })
                .collect();
            // The particles of this rank in each node being cut: (slot, key).
            let mine: Vec<(usize, u64)> = position
                .iter()
                .zip(&at)
                .filter_map(|(x, &n)| slot(n as usize).map(|s| (s, key(x[axis[s]]))))
                .collect();
            let m = cutting.len();
            let mut count = vec![0.0; m];
            for &(s, _) in &mine {
                count[s] += 1.0;
            }
            reduce.sum(&mut count)?;
            // As the serial bisection: the fewest particles that reach
            // ⌊k/2⌋/k of the box's count.
            let split: Vec<f64> = cutting
                .iter()
                .zip(&count)
                .map(|(&n, &total)| {
                    let k = d.nodes[n].ranks.len();
                    if total > 0.0 {
                        (total * (k / 2) as f64 / k as f64).ceil()
                    } else {
                        0.0
                    }
                })
                .collect();
            // The smallest key K with #(key ≤ K) ≥ split, by bisection of
            // the keys: the value of the split-th particle in order.
            let (mut low, mut high) = (vec![0u64; m], vec![u64::MAX; m]);
            let mut below = vec![0.0; m];
            for _ in 0..64 {
                let mid: Vec<u64> = (0..m).map(|s| low[s] + (high[s] - low[s]) / 2).collect();
                below.iter_mut().for_each(|b| *b = 0.0);
                for &(s, k) in &mine {
                    below[s] += (k <= mid[s]) as u8 as f64;
                }
                reduce.sum(&mut below)?;
                for s in 0..m {
                    if below[s] >= split[s] {
                        high[s] = mid[s];
                    } else {
                        low[s] = mid[s] + 1;
                    }
                }
                if (0..m).all(|s| low[s] >= high[s]) {
                    break;
                }
            }
            // The next value up: the smallest above K (or K again, when
            // particles share the value of the split-th).
            let mut next = vec![f64::INFINITY; m];
            let mut at_k = vec![0.0; m];
            for &(s, k) in &mine {
                if k > high[s] {
                    next[s] = next[s].min(value(k));
                } else {
                    at_k[s] += 1.0;
                }
            }
            reduce.min(&mut next)?;
            reduce.sum(&mut at_k)?;
            let mut children = Vec::with_capacity(2 * m);
            for (s, &n) in cutting.iter().enumerate() {
                let node = d.nodes[n].clone();
                let a = axis[s];
                let v1 = value(high[s]);
                let cut = if split[s] == 0.0 {
                    node.bounds.lo[a]
                } else if split[s] >= count[s] {
                    node.bounds.hi[a]
                } else if at_k[s] > split[s] {
                    v1
                } else {
                    0.5 * (v1 + next[s])
                };
                let first = d.split_node(n, a, cut, [0..0, 0..0]);
                children.extend([first, first + 1]);
            }
            for (x, n) in position.iter().zip(at.iter_mut()) {
                if let Some([lower, upper]) = d.nodes[*n as usize].children {
                    let (a, cut) = d.nodes[*n as usize].cut;
                    *n = if x[a] < cut { lower } else { upper } as u32;
                }
            }
            level = children;
        }
        for (n, node) in d.nodes.iter().enumerate() {
            if node.children.is_none() {
                d.leaf[node.ranks.start] = n;
            }
        }
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Barrier, Mutex};

    /// Ranks as threads: each reduction puts every thread's values in its
    /// slot, then each thread reduces all slots.
    struct Threads {
        rank: usize,
        slots: Arc<Mutex<Vec<Vec<f64>>>>,
        barrier: Arc<Barrier>,
    }

    impl Threads {
        fn all(&mut self, values: &mut [f64], f: fn(f64, f64) -> f64) -> Result<()> {
            self.slots.lock().unwrap()[self.rank] = values.to_vec();
            self.barrier.wait();
            {
                let slots = self.slots.lock().unwrap();
                for (k, v) in values.iter_mut().enumerate() {
                    *v = slots.iter().map(|s| s[k]).reduce(f).unwrap();
                }
            }
            self.barrier.wait();
            Ok(())
        }
    }

    impl Reduce for Threads {
        fn sum(&mut self, values: &mut [f64]) -> Result<()> {
            self.all(values, |a, b| a + b)
        }
        fn min(&mut self, values: &mut [f64]) -> Result<()> {
            self.all(values, f64::min)
        }
    }

    fn random<const D: usize>(n: usize, seed: u64) -> Vec<Vector<D>> {
        let mut s = seed;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| Vector::<D>::from_fn(|a, _| (a + 1) as f64 * (1.2 * next() - 0.1)))
            .collect()
    }

    /// Each of `threads` ranks with the positions i ≡ rank (mod threads).
    fn collective<const D: usize>(
        x: &[Vector<D>],
        domain: RankBox<D>,
        ranks: usize,
        threads: usize,
    ) -> Vec<Result<Decomposition<D>>> {
        let slots = Arc::new(Mutex::new(vec![Vec::new(); threads]));
        let barrier = Arc::new(Barrier::new(threads));
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|rank| {
                    let mine: Vec<Vector<D>> =
                        x.iter().skip(rank).step_by(threads).copied().collect();
                    let mut reduce = Threads {
                        rank,
                        slots: Arc::clone(&slots),
                        barrier: Arc::clone(&barrier),
                    };
                    scope.spawn(move || {
                        Decomposition::bisect_collective(&mine, &domain, ranks, &mut reduce)
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        })
    }

    fn same_regions<const D: usize>(n: usize, seed: u64) {
        let x = random::<D>(n, seed);
        // A domain smaller than the gas on every axis: the bounds widen.
        let domain = RankBox {
            lo: Vector::<D>::zeros(),
            hi: Vector::<D>::from_element(1.0),
        };
        for ranks in [1usize, 2, 3, 5, 8] {
            let serial = Decomposition::bisect(&x, &vec![1.0; n], &domain, ranks).unwrap();
            for got in collective(&x, domain, ranks, 3) {
                let got = got.unwrap();
                assert_eq!(got.ranks(), ranks);
                for r in 0..ranks {
                    assert_eq!(
                        got.bounds(r),
                        serial.bounds(r),
                        "{D}D, {ranks} ranks, rank {r}"
                    );
                }
                for p in &x {
                    assert_eq!(got.locate(p), serial.locate(p));
                }
            }
        }
    }

    #[test]
    fn the_ranks_together_cut_as_the_serial_bisection_of_their_union() {
        same_regions::<1>(500, 1);
        same_regions::<2>(1000, 2);
        same_regions::<3>(1500, 3);
    }

    #[test]
    fn a_bad_position_on_one_rank_is_an_error_on_every_rank() {
        let mut x = random::<2>(300, 4);
        x[7][1] = f64::NAN;
        let domain = RankBox {
            lo: Vector::<2>::zeros(),
            hi: Vector::<2>::from_element(1.0),
        };
        let got = collective(&x, domain, 4, 3);
        for (rank, r) in got.iter().enumerate() {
            let e = r.as_ref().expect_err("refused on every rank").to_string();
            let expect = if rank == 7 % 3 {
                "particle 2 has"
            } else {
                "another rank's"
            };
            assert!(e.contains(expect), "rank {rank}: {e}");
        }
    }

    #[test]
    fn keys_order_as_the_numbers() {
        let v = [-3.5e300, -1.0, -1e-300, -0.0, 0.0, 1e-300, 2.0, 7e300];
        for w in v.windows(2) {
            assert!(key(w[0]) < key(w[1]), "{} {}", w[0], w[1]);
        }
        for x in v {
            assert_eq!(value(key(x)).to_bits(), x.to_bits());
        }
    }
}
