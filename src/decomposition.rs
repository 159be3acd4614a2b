//! Domain decomposition for a run across ranks (issue 15): orthogonal
//! recursive bisection of the particles by their work, each rank a box of
//! the domain, and per rank its halo — the particles of other ranks within
//! the search reach of its own, which a distributed step must receive
//! before each pass over the pair lists.
//!
//! Everything here is deterministic: the same positions, work and rank
//! count give the same boxes, owners and halos on every rank and for any
//! number of threads, so ranks can each compute the decomposition instead
//! of receiving it.

use crate::io::checkpoint::{Decoder, Encoder};
use crate::math::Vector;
use crate::search::Geometry;
use crate::{Error, Result};
use std::ops::Range;

mod collective;
pub use collective::Reduce;

/// An axis-aligned box of the domain owned by one rank (or by a node of the
/// bisection: the union of its ranks' boxes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RankBox<const D: usize> {
    pub lo: Vector<D>,
    pub hi: Vector<D>,
}

impl<const D: usize> RankBox<D> {
    /// The distance from `x` to the box (0 inside), through the periodic
    /// boundary on the axes where `geometry` wraps (x there in [lo, hi) of
    /// the domain, as the engine keeps its positions).
    pub fn distance(&self, x: &Vector<D>, geometry: &Geometry<D>) -> f64 {
        let mut d2 = 0.0;
        for a in 0..D {
            let gap = |xa: f64| (self.lo[a] - xa).max(xa - self.hi[a]).max(0.0);
            let mut g = gap(x[a]);
            let period = geometry.period[a];
            if period > 0.0 {
                g = g.min(gap(x[a] - period)).min(gap(x[a] + period));
            }
            d2 += g * g;
        }
        d2.sqrt()
    }
}

/// One node of the bisection tree: its box, the ranks below it, and the
/// particles it holds as a range of [`Decomposition::order`].
#[derive(Clone, Debug)]
struct Node<const D: usize> {
    bounds: RankBox<D>,
    ranks: Range<usize>,
    particles: Range<usize>,
    /// The two halves (indices into the nodes), none for a rank's leaf.
    children: Option<[usize; 2]>,
    /// The cut between them: its axis and coordinate (the lower half below it).
    cut: (usize, f64),
}

/// The particles of every rank, by orthogonal recursive bisection: the box
/// holding `k` ranks is cut across its longest side where the work on the
/// lower side reaches ⌊k/2⌋/k of the box's work, and each half is cut again
/// until every box holds one rank.
#[derive(Clone, Debug)]
pub struct Decomposition<const D: usize> {
    nodes: Vec<Node<D>>,
    /// Particle indices, those of each node contiguous (the leaves' in rank
    /// order), sorted along each node's cut axis.
    order: Vec<u32>,
    /// Rank of every particle.
    owner: Vec<u32>,
    /// The leaf of every rank.
    leaf: Vec<usize>,
}

impl<const D: usize> Decomposition<D> {
    /// Split the particles at `position`, of work `work` (for instance the
    /// length of each one's neighbour list; 1 each balances the counts),
    /// into `ranks` boxes that tile `domain` (widened to every position on
    /// an axis that does not wrap, so that free particles outside the box
    /// have an owner). Errors name the bad argument.
    pub fn bisect(
        position: &[Vector<D>],
        work: &[f64],
        domain: &RankBox<D>,
        ranks: usize,
    ) -> Result<Self> {
        if ranks == 0 {
            return Err(Error::arg("ranks", "must be at least 1"));
        }
        if work.len() != position.len() {
            return Err(Error::arg(
                "work",
                format!("{} values for {} particles", work.len(), position.len()),
            ));
        }
        if position.len() >= u32::MAX as usize || ranks >= u32::MAX as usize {
            return Err(Error::arg("ranks", "more than u32 indices hold"));
        }
        let mut bounds = *domain;
        for (i, (x, w)) in position.iter().zip(work).enumerate() {
            if !(w.is_finite() && *w >= 0.0) {
                return Err(Error::arg("work", format!("particle {i} has work {w}")));
            }
            for a in 0..D {
                if !x[a].is_finite() {
                    return Err(Error::arg(
                        "position",
                        format!("particle {i} has x[{a}] = {}", x[a]),
                    ));
                }
                bounds.lo[a] = bounds.lo[a].min(x[a]);
                bounds.hi[a] = bounds.hi[a].max(x[a]);
            }
        }
        let mut d = Decomposition {
            nodes: Vec::with_capacity(2 * ranks - 1),
            order: (0..position.len() as u32).collect(),
            owner: vec![0; position.len()],
            leaf: vec![0; ranks],
        };
        d.nodes.push(Node {
            bounds,
            ranks: 0..ranks,
            particles: 0..position.len(),
            children: None,
            cut: (0, 0.0),
        });
        // Breadth first over a growing list: nodes are cut in creation order.
        let mut next = 0;
        while next < d.nodes.len() {
            d.cut(next, position, work);
            next += 1;
        }
        for (n, node) in d.nodes.iter().enumerate() {
            if node.children.is_none() {
                let r = node.ranks.start;
                d.leaf[r] = n;
                for &i in &d.order[node.particles.clone()] {
                    d.owner[i as usize] = r as u32;
                }
            }
        }
        Ok(d)
    }

    /// Cut node `n` in two if it holds more than one rank.
    fn cut(&mut self, n: usize, position: &[Vector<D>], work: &[f64]) {
        let Node {
            bounds,
            ranks,
            particles,
            ..
        } = self.nodes[n].clone();
        let k = ranks.len();
        if k < 2 {
            return;
        }
        let extent = bounds.hi - bounds.lo;
        let axis = (0..D).fold(0, |b, a| if extent[a] > extent[b] { a } else { b });
        let slice = &mut self.order[particles.clone()];
        // The key includes the index: every order is total, so the sort
        // gives the same result whatever its algorithm.
        slice.sort_unstable_by(|&i, &j| {
            position[i as usize][axis]
                .total_cmp(&position[j as usize][axis])
                .then(i.cmp(&j))
        });
        let lower_ranks = k / 2;
        let total: f64 = slice.iter().map(|&i| work[i as usize]).sum();
        let target = total * lower_ranks as f64 / k as f64;
        // The fewest particles whose work reaches the target (by count
        // when there is no work at all).
        let mut split = 0;
        if total > 0.0 {
            let mut sum = 0.0;
            while split < slice.len() && sum < target {
                sum += work[slice[split] as usize];
                split += 1;
            }
        } else {
            split = slice.len() * lower_ranks / k;
        }
        let at = |s: usize| position[slice[s] as usize][axis];
        let cut = if split == 0 {
            bounds.lo[axis]
        } else if split == slice.len() {
            bounds.hi[axis]
        } else {
            0.5 * (at(split - 1) + at(split))
        };
        let pmid = particles.start + split;
        self.split_node(n, axis, cut, [particles.start..pmid, pmid..particles.end]);
    }

    /// Cut node `n` across `axis` at `cut`: two children, the lower
    /// ⌊k/2⌋ of its k ranks below the cut and the rest above it, holding
    /// `particles` (ranges of the order; empty for regions without
    /// particles). Returns the first child's index.
    fn split_node(
        &mut self,
        n: usize,
        axis: usize,
        cut: f64,
        particles: [Range<usize>; 2],
    ) -> usize {
        let Node { bounds, ranks, .. } = self.nodes[n].clone();
        let (mut lower, mut upper) = (bounds, bounds);
        lower.hi[axis] = cut;
        upper.lo[axis] = cut;
        let first = self.nodes.len();
        let mid = ranks.start + ranks.len() / 2;
        let [below, above] = particles;
        for (bounds, ranks, particles) in [
            (lower, ranks.start..mid, below),
            (upper, mid..ranks.end, above),
        ] {
            self.nodes.push(Node {
                bounds,
                ranks,
                particles,
                children: None,
                cut: (0, 0.0),
            });
        }
        self.nodes[n].children = Some([first, first + 1]);
        self.nodes[n].cut = (axis, cut);
        first
    }

    /// The same regions without the particles they were made from, as
    /// [`Decomposition::decode_regions`] gives them: [`Decomposition::owner`]
    /// and [`Decomposition::owned`] are empty. What a run keeps of the
    /// bisection of its initial gas (4 bytes a particle less, twice).
    pub fn into_regions(mut self) -> Self {
        self.order = Vec::new();
        self.owner = Vec::new();
        for node in &mut self.nodes {
            node.particles = 0..0;
        }
        self
    }

    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.leaf.len()
    }

    /// The rank that owns each particle.
    pub fn owner(&self) -> &[u32] {
        &self.owner
    }

    /// The box of rank `r`.
    pub fn bounds(&self, r: usize) -> &RankBox<D> {
        &self.nodes[self.leaf[r]].bounds
    }

    /// The rank whose region holds the point `x`: down the tree, the lower
    /// half of each cut below its coordinate, the upper half from it on.
    /// Every point has one, outside the boxes too (the outermost boxes
    /// reach on to infinity), so a particle that moves has an owner.
    pub fn locate(&self, x: &Vector<D>) -> usize {
        let mut n = 0;
        while let Some([lower, upper]) = self.nodes[n].children {
            let (axis, cut) = self.nodes[n].cut;
            n = if x[axis] < cut { lower } else { upper };
        }
        self.nodes[n].ranks.start
    }

    /// The region of rank `r` ([`Decomposition::locate`]'s): its box, with
    /// the sides on the outside of the whole decomposition moved to
    /// infinity on the axes that do not wrap (`wrapping`).
    pub fn region(&self, r: usize, wrapping: [bool; D]) -> RankBox<D> {
        let (root, mut b) = (&self.nodes[0].bounds, *self.bounds(r));
        for a in 0..D {
            if wrapping[a] {
                continue;
            }
            if b.lo[a] <= root.lo[a] {
                b.lo[a] = f64::NEG_INFINITY;
            }
            if b.hi[a] >= root.hi[a] {
                b.hi[a] = f64::INFINITY;
            }
        }
        b
    }

    /// The particles of rank `r`, in increasing index.
    pub fn owned(&self, r: usize) -> Vec<u32> {
        let mut v = self.order[self.nodes[self.leaf[r]].particles.clone()].to_vec();
        v.sort_unstable();
        v
    }

    /// The halo of every rank: the particles j of other ranks with a
    /// particle i of the rank within `radius[j]` or `radius[i]` of them (the
    /// pair lists' r_ij < reach·max(h_i, h_j), with `radius` = reach·h),
    /// found conservatively from the rank's box: j is in the halo of r if
    /// its distance to r's box is below max(radius[j], the largest radius of
    /// r's particles). Each halo is in increasing index. Distances wrap
    /// through the periodic boundary where `geometry` does.
    pub fn halos(
        &self,
        position: &[Vector<D>],
        radius: &[f64],
        geometry: &Geometry<D>,
    ) -> Vec<Vec<u32>> {
        assert_eq!(
            position.len(),
            self.owner.len(),
            "positions of the decomposition"
        );
        assert_eq!(radius.len(), self.owner.len(), "a radius per particle");
        // The largest radius below each node, children before parents.
        let mut widest = vec![0.0f64; self.nodes.len()];
        for n in (0..self.nodes.len()).rev() {
            widest[n] = match self.nodes[n].children {
                Some([a, b]) => widest[a].max(widest[b]),
                None => self.order[self.nodes[n].particles.clone()]
                    .iter()
                    .map(|&i| radius[i as usize])
                    .fold(0.0, f64::max),
            };
        }
        let mut halos = vec![Vec::new(); self.ranks()];
        let mut stack = Vec::new();
        for (j, x) in position.iter().enumerate() {
            let own = self.owner[j] as usize;
            stack.push(0usize);
            while let Some(n) = stack.pop() {
                let node = &self.nodes[n];
                if node.bounds.distance(x, geometry) >= radius[j].max(widest[n]) {
                    continue;
                }
                match node.children {
                    Some([a, b]) => {
                        stack.push(b);
                        stack.push(a);
                    }
                    None if node.ranks.start != own => halos[node.ranks.start].push(j as u32),
                    None => {}
                }
            }
        }
        halos
    }
}

impl<const D: usize> Decomposition<D> {
    /// The regions (the tree of cuts and every node's box and ranks) into
    /// `e`: what [`Decomposition::locate`] and [`Decomposition::region`]
    /// need to go on after a restart. The particles it was made from are
    /// not written.
    pub fn encode_regions(&self, e: &mut Encoder) {
        e.u64(self.nodes.len() as u64);
        for node in &self.nodes {
            e.vector(&node.bounds.lo);
            e.vector(&node.bounds.hi);
            e.u64(node.ranks.start as u64);
            e.u64(node.ranks.end as u64);
            let [a, b] = node.children.unwrap_or([0, 0]);
            e.bool(node.children.is_some());
            e.u64(a as u64);
            e.u64(b as u64);
            e.u64(node.cut.0 as u64);
            e.f64(node.cut.1);
        }
    }

    /// The regions [`Decomposition::encode_regions`] wrote, checked to be
    /// a bisection tree of `ranks` ranks (the reason when they are not).
    /// It knows no particles: [`Decomposition::owner`] and
    /// [`Decomposition::owned`] are empty, [`Decomposition::halos`] takes
    /// no positions.
    pub fn decode_regions(d: &mut Decoder, ranks: usize) -> std::result::Result<Self, String> {
        let count = d.u64()? as usize;
        if ranks == 0 || count != 2 * ranks - 1 {
            return Err(d.error(format!("{count} regions' nodes for {ranks} ranks")));
        }
        let mut nodes = Vec::with_capacity(count);
        for _ in 0..count {
            let lo = d.vector::<D>()?;
            let hi = d.vector::<D>()?;
            let ranks = d.u64()? as usize..d.u64()? as usize;
            let split = d.bool()?;
            let children = [d.u64()? as usize, d.u64()? as usize];
            let cut = (d.u64()? as usize, d.f64()?);
            nodes.push(Node {
                bounds: RankBox { lo, hi },
                ranks,
                particles: 0..0,
                children: split.then_some(children),
                cut,
            });
        }
        // A tree: node 0 holds every rank, a node's two children come
        // after it, split its ranks at its cut and are nobody else's; a
        // leaf holds one rank.
        let mut leaf = vec![usize::MAX; ranks];
        let mut parent = vec![usize::MAX; count];
        if nodes[0].ranks != (0..ranks) {
            return Err(d.error(format!("the first node holds ranks {:?}", nodes[0].ranks)));
        }
        for (n, node) in nodes.iter().enumerate() {
            let bad = |why: &str| d.error(format!("node {n}: {why}"));
            if n > 0 && parent[n] == usize::MAX {
                return Err(bad("no parent"));
            }
            match node.children {
                None if node.ranks.len() == 1 => leaf[node.ranks.start] = n,
                None => return Err(bad("a leaf of more than one rank")),
                Some([a, b]) => {
                    let (axis, at) = node.cut;
                    let fits = a > n && b > n && a < count && b < count && a != b;
                    if !fits || parent[a] != usize::MAX || parent[b] != usize::MAX {
                        return Err(bad("children out of order"));
                    }
                    let (lower, upper) = (&nodes[a].ranks, &nodes[b].ranks);
                    if lower.start != node.ranks.start
                        || lower.end != upper.start
                        || upper.end != node.ranks.end
                        || lower.is_empty()
                        || upper.is_empty()
                        || axis >= D
                        || !at.is_finite()
                    {
                        return Err(bad("its halves do not split it"));
                    }
                    parent[a] = n;
                    parent[b] = n;
                }
            }
        }
        if let Some(r) = leaf.iter().position(|&l| l == usize::MAX) {
            return Err(d.error(format!("rank {r} has no region")));
        }
        Ok(Decomposition {
            nodes,
            order: Vec::new(),
            owner: Vec::new(),
            leaf,
        })
    }
}

/// What a decomposition costs a distributed step, over the ranks: the
/// largest and mean owned work, halo and number of ranks a rank receives
/// from (the messages of one exchange).
#[derive(Clone, Debug, PartialEq)]
pub struct DecompositionStats {
    pub ranks: usize,
    pub owned_max: usize,
    pub owned_mean: f64,
    /// Largest owned work over the mean (1: perfectly balanced).
    pub imbalance: f64,
    pub halo_max: usize,
    pub halo_mean: f64,
    /// Largest halo over its rank's owned count.
    pub halo_per_owned_max: f64,
    pub sources_max: usize,
    pub sources_mean: f64,
}

impl DecompositionStats {
    /// The statistics of `d` with the halos `halos` (of [`Decomposition::halos`]).
    pub fn of<const D: usize>(d: &Decomposition<D>, work: &[f64], halos: &[Vec<u32>]) -> Self {
        let k = d.ranks();
        let mut owned = vec![0usize; k];
        let mut load = vec![0.0f64; k];
        for (i, &r) in d.owner().iter().enumerate() {
            owned[r as usize] += 1;
            load[r as usize] += work[i];
        }
        let sources: Vec<usize> = halos
            .iter()
            .map(|h| {
                let mut from: Vec<u32> = h.iter().map(|&j| d.owner()[j as usize]).collect();
                from.sort_unstable();
                from.dedup();
                from.len()
            })
            .collect();
        let mean = |v: &[usize]| v.iter().sum::<usize>() as f64 / k as f64;
        let mean_load = load.iter().sum::<f64>() / k as f64;
        DecompositionStats {
            ranks: k,
            owned_max: *owned.iter().max().unwrap_or(&0),
            owned_mean: mean(&owned),
            imbalance: if mean_load > 0.0 {
                load.iter().fold(0.0f64, |m, &l| m.max(l)) / mean_load
            } else {
                1.0
            },
            halo_max: halos.iter().map(Vec::len).max().unwrap_or(0),
            halo_mean: halos.iter().map(Vec::len).sum::<usize>() as f64 / k as f64,
            halo_per_owned_max: halos
                .iter()
                .zip(&owned)
                .map(|(h, &o)| h.len() as f64 / o.max(1) as f64)
                .fold(0.0, f64::max),
            sources_max: *sources.iter().max().unwrap_or(&0),
            sources_mean: mean(&sources),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice2(n: usize) -> Vec<Vector<2>> {
        let dx = 1.0 / n as f64;
        (0..n * n)
            .map(|k| {
                Vector::<2>::new(
                    (k % n) as f64 * dx + 0.5 * dx,
                    (k / n) as f64 * dx + 0.5 * dx,
                )
            })
            .collect()
    }

    fn unit2() -> RankBox<2> {
        RankBox {
            lo: Vector::<2>::new(0.0, 0.0),
            hi: Vector::<2>::new(1.0, 1.0),
        }
    }

    /// The regions written and read back locate every point as before; a
    /// damaged tree is refused.
    #[test]
    fn regions_survive_encoding_and_a_damaged_tree_is_refused() {
        let x = lattice2(20);
        let work = vec![1.0; x.len()];
        for k in [1usize, 2, 3, 7] {
            let d = Decomposition::bisect(&x, &work, &unit2(), k).unwrap();
            let mut e = Encoder::default();
            d.encode_regions(&mut e);
            let back = Decomposition::<2>::decode_regions(&mut Decoder::new(&e.bytes), k).unwrap();
            assert_eq!(back.ranks(), k);
            for p in x
                .iter()
                .chain([Vector::<2>::new(-3.0, 0.5), Vector::<2>::new(0.5, 9.0)].iter())
            {
                assert_eq!(back.locate(p), d.locate(p));
            }
            for r in 0..k {
                assert_eq!(back.region(r, [true, false]), d.region(r, [true, false]));
            }
            assert!(
                Decomposition::<2>::decode_regions(&mut Decoder::new(&e.bytes), k + 1).is_err()
            );
        }
        let d = Decomposition::bisect(&x, &work, &unit2(), 3).unwrap();
        let mut bad = d.clone();
        bad.nodes[0].children = Some([0, 1]);
        let mut e = Encoder::default();
        bad.encode_regions(&mut e);
        let err = Decomposition::<2>::decode_regions(&mut Decoder::new(&e.bytes), 3).unwrap_err();
        assert!(err.contains("children out of order"), "{err}");
    }

    /// Every particle has one owner, every rank a share of the work within
    /// one particle's of the mean, and the boxes tile the domain.
    #[test]
    fn bisection_balances_the_work_and_tiles_the_domain() {
        let x = lattice2(30);
        let work = vec![1.0; x.len()];
        for k in [1usize, 2, 3, 5, 7, 16] {
            let d = Decomposition::bisect(&x, &work, &unit2(), k).unwrap();
            let mut count = vec![0usize; k];
            for (i, &r) in d.owner().iter().enumerate() {
                count[r as usize] += 1;
                let b = d.bounds(r as usize);
                assert!(
                    (0..2).all(|a| b.lo[a] <= x[i][a] && x[i][a] <= b.hi[a]),
                    "{k} ranks: particle {i} outside its box"
                );
            }
            let mean = x.len() as f64 / k as f64;
            // Each cut is off by at most one particle, ⌈log2 k⌉ cuts deep.
            let depth = (k as f64).log2().ceil();
            assert!(
                count
                    .iter()
                    .all(|&c| (c as f64 - mean).abs() <= depth + 1.0),
                "{k} ranks: {count:?}"
            );
            let area: f64 = (0..k)
                .map(|r| {
                    let b = d.bounds(r);
                    (b.hi[0] - b.lo[0]) * (b.hi[1] - b.lo[1])
                })
                .sum();
            assert!((area - 1.0).abs() < 1e-12, "{k} ranks: boxes cover {area}");
            let owned: usize = (0..k).map(|r| d.owned(r).len()).sum();
            assert_eq!(owned, x.len());
        }
    }

    /// A point belongs to a rank whose box holds it (the bisection's owner
    /// unless it lies on a cut: a lattice has rows on them, which the
    /// bisection may split by index, `locate` puts above), and a point
    /// outside the domain to the one whose region reaches it.
    #[test]
    fn a_point_is_located_in_its_rank_region() {
        let x = lattice2(30);
        let work = vec![1.0; x.len()];
        let geometry = Geometry::new(&unit2().lo, &unit2().hi, [false, false]);
        for k in [1usize, 2, 3, 5, 7] {
            let d = Decomposition::bisect(&x, &work, &unit2(), k).unwrap();
            let mut off_owner = 0;
            for (i, &r) in d.owner().iter().enumerate() {
                let at = d.locate(&x[i]);
                let b = d.bounds(at);
                assert!(
                    (0..2).all(|a| b.lo[a] <= x[i][a] && x[i][a] <= b.hi[a]),
                    "{k} ranks: particle {i} located outside the box of rank {at}"
                );
                if at != r as usize {
                    off_owner += 1;
                    let on_cut = (0..2).any(|a| x[i][a] == b.lo[a] || x[i][a] == b.hi[a]);
                    assert!(
                        on_cut,
                        "{k} ranks: particle {i} off every cut, not its owner's"
                    );
                }
            }
            assert!(off_owner < x.len() / 10, "{k} ranks: {off_owner} on cuts");
            for p in [[-3.0, 0.5], [0.5, 7.0], [2.0, -2.0], [0.999, 0.001]] {
                let p = Vector::<2>::new(p[0], p[1]);
                let r = d.locate(&p);
                let region = d.region(r, [false, false]);
                assert_eq!(region.distance(&p, &geometry), 0.0, "{k} ranks: {p:?}");
                let others = (0..k).filter(|&q| q != r);
                for q in others {
                    let b = d.bounds(q);
                    let inside = (0..2).all(|a| b.lo[a] < p[a] && p[a] < b.hi[a]);
                    assert!(
                        !inside,
                        "{k} ranks: {p:?} inside rank {q}'s box, located in {r}"
                    );
                }
            }
        }
    }

    /// The halo found through the tree is the brute-force one: every j of
    /// another rank closer to the box than max(radius_j, the rank's widest).
    #[test]
    fn halos_match_brute_force_with_and_without_wrapping() {
        let mut x = lattice2(24);
        // Jitter, and a wider radius for some particles.
        for (k, p) in x.iter_mut().enumerate() {
            let s = ((k * 7919) % 101) as f64 / 101.0 - 0.5;
            p[0] = (p[0] + 0.01 * s).rem_euclid(1.0);
            p[1] = (p[1] + 0.013 * s).rem_euclid(1.0);
        }
        let radius: Vec<f64> = (0..x.len())
            .map(|k| if k % 17 == 0 { 0.15 } else { 0.09 })
            .collect();
        let work: Vec<f64> = (0..x.len()).map(|k| 1.0 + (k % 3) as f64).collect();
        for wrap in [[false, false], [true, false], [true, true]] {
            let geometry = Geometry::new(&unit2().lo, &unit2().hi, wrap);
            for k in [2usize, 3, 6, 9] {
                let d = Decomposition::bisect(&x, &work, &unit2(), k).unwrap();
                let halos = d.halos(&x, &radius, &geometry);
                for r in 0..k {
                    let widest = d
                        .owned(r)
                        .iter()
                        .map(|&i| radius[i as usize])
                        .fold(0.0, f64::max);
                    let brute: Vec<u32> = (0..x.len() as u32)
                        .filter(|&j| d.owner()[j as usize] as usize != r)
                        .filter(|&j| {
                            d.bounds(r).distance(&x[j as usize], &geometry)
                                < radius[j as usize].max(widest)
                        })
                        .collect();
                    assert_eq!(halos[r], brute, "{wrap:?}, {k} ranks, rank {r}");
                    // And it holds every partner of the rank's pairs.
                    for &i in &d.owned(r) {
                        for j in 0..x.len() {
                            let rij = geometry.separation(&x[i as usize], &x[j]).norm();
                            if d.owner()[j] as usize != r && rij < radius[i as usize].max(radius[j])
                            {
                                assert!(
                                    halos[r].binary_search(&(j as u32)).is_ok(),
                                    "pair {i}-{j} missed by rank {r}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_work_moves_the_cuts() {
        // All the work in the left tenth: two ranks split it there.
        let x = lattice2(20);
        let work: Vec<f64> = x
            .iter()
            .map(|p| if p[0] < 0.1 { 10.0 } else { 0.0 })
            .collect();
        let d = Decomposition::bisect(&x, &work, &unit2(), 2).unwrap();
        assert!(d.bounds(0).hi[0] < 0.1, "cut at {}", d.bounds(0).hi[0]);
        let stats = DecompositionStats::of(
            &d,
            &work,
            &d.halos(
                &x,
                &vec![0.05; x.len()],
                &Geometry::new(&unit2().lo, &unit2().hi, [false; 2]),
            ),
        );
        assert!(stats.imbalance < 1.03, "imbalance {}", stats.imbalance);
    }

    #[test]
    fn bad_input_names_the_argument() {
        let x = lattice2(4);
        let e = Decomposition::bisect(&x, &[1.0; 3], &unit2(), 2).unwrap_err();
        assert!(e.to_string().contains("`work`"), "{e}");
        let e = Decomposition::bisect(&x, &[1.0; 16], &unit2(), 0).unwrap_err();
        assert!(e.to_string().contains("`ranks`"), "{e}");
        let mut y = x.clone();
        y[3][1] = f64::NAN;
        let e = Decomposition::bisect(&y, &[1.0; 16], &unit2(), 2).unwrap_err();
        assert!(e.to_string().contains("particle 3"), "{e}");
        let e = Decomposition::bisect(&x, &[-1.0; 16], &unit2(), 2).unwrap_err();
        assert!(e.to_string().contains("work -1"), "{e}");
    }

    #[test]
    fn the_same_input_gives_the_same_decomposition() {
        let x = lattice2(16);
        let work = vec![1.0; x.len()];
        let a = Decomposition::bisect(&x, &work, &unit2(), 5).unwrap();
        let b = Decomposition::bisect(&x, &work, &unit2(), 5).unwrap();
        assert_eq!(a.owner(), b.owner());
        assert!((0..5).all(|r| a.bounds(r) == b.bounds(r)));
    }
}
