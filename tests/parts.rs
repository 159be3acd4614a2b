//! A part of a distributed run built on its own (`Scene::build_part`): the
//! rank's region of the bisection of the whole gas, with the ids the whole
//! simulation gives, and the same boundary particles — so that no rank has
//! to hold the whole scene as rows.

use crate::common::scene;
use sphgas::decomposition::{Decomposition, Reduce};
use sphgas::partition::{Distribute, Partition, OWNED};
use sphgas::sim::HostGas;
use sphgas::{Error, IdealGas, Result, Scene, Sim, Vector};
use std::collections::BTreeMap;
use std::sync::{Arc, Barrier, Mutex};

/// Bits of what a particle is made with, by id.
type Rows = BTreeMap<u64, Vec<u64>>;

fn gas_rows<const D: usize>(sim: &Sim<D>, own_only: bool) -> Rows {
    let p = sim.particles();
    let owned = p.column(OWNED);
    (0..sim.gas_count())
        .filter(|&i| !own_only || owned.is_none_or(|o| o[i] != 0.0))
        .map(|i| {
            let mut bits: Vec<u64> = p.position[i]
                .iter()
                .chain(p.velocity[i].iter())
                .map(|v| v.to_bits())
                .collect();
            for v in [
                p.mass[i],
                p.density[i],
                p.internal_energy[i],
                p.smoothing_length[i],
            ] {
                bits.push(v.to_bits());
            }
            (p.id[i], bits)
        })
        .collect()
}

/// The boundary rows after `prepare`, by id: kind and position.
fn boundary_rows<const D: usize>(sim: &Sim<D>) -> Rows {
    let p = sim.particles();
    (sim.gas_count()..p.len())
        .map(|i| {
            let mut bits = vec![p.kind[i] as u8 as u64];
            bits.extend(p.position[i].iter().map(|v| v.to_bits()));
            (p.id[i], bits)
        })
        .collect()
}

fn parts_match_the_whole<const D: usize>(scene: &Scene, ranks: usize) {
    let parts = (0..ranks)
        .map(|rank| scene.build_part::<D>(rank, ranks).unwrap())
        .collect();
    parts_are_the_whole(scene, parts);
}

/// The parts' own gas is the whole simulation's, each particle in its
/// region, and each part makes the whole simulation's boundary rows.
fn parts_are_the_whole<const D: usize>(scene: &Scene, parts: Vec<(Sim<D>, Decomposition<D>)>) {
    let ranks = parts.len();
    let mut whole = scene.build_sim::<D>().unwrap();
    let whole_gas = gas_rows(&whole, false);
    whole.prepare().unwrap();
    let whole_boundary = boundary_rows(&whole);
    let mut union = Rows::new();
    for (rank, (mut part, split)) in parts.into_iter().enumerate() {
        assert_eq!(split.ranks(), ranks);
        let own = gas_rows(&part, true);
        assert!(!own.is_empty(), "rank {rank} of {ranks} has no gas");
        let held = part.gas_count();
        assert!(
            held < whole_gas.len(),
            "rank {rank} of {ranks} holds {held} of {} gas rows",
            whole_gas.len()
        );
        let p = part.particles();
        for i in (0..held).filter(|&i| p.column(OWNED).is_none_or(|o| o[i] != 0.0)) {
            assert_eq!(
                split.locate(&p.position[i]),
                rank,
                "particle {} outside its region",
                p.id[i]
            );
        }
        for (id, bits) in own {
            assert_eq!(
                whole_gas.get(&id),
                Some(&bits),
                "rank {rank}: gas particle {id}"
            );
            assert!(
                union.insert(id, bits).is_none(),
                "particle {id} owned twice"
            );
        }
        part.prepare().unwrap();
        assert_eq!(
            boundary_rows(&part),
            whole_boundary,
            "rank {rank} of {ranks}: boundary rows"
        );
    }
    assert_eq!(union, whole_gas, "the parts' own gas is the whole gas");
}

#[test]
fn parts_of_the_seed_tube_with_morris_walls() {
    let s = scene(
        include_str!("../examples/scenes/walls_morris_1d.toml"),
        Some(400),
    );
    parts_match_the_whole::<1>(&s, 3);
}

#[test]
fn parts_of_the_tube_with_monaghan_walls() {
    let s = scene(
        include_str!("../examples/scenes/walls_monaghan_1d.toml"),
        Some(400),
    );
    parts_match_the_whole::<1>(&s, 2);
}

#[test]
fn parts_of_the_2d_strip_walls_and_periodic_y() {
    let s = scene(
        include_str!("../examples/scenes/sod_seed_2d.toml"),
        Some(3000),
    );
    parts_match_the_whole::<2>(&s, 3);
}

#[test]
fn parts_of_the_inflow_outflow_channel() {
    let s = scene(
        include_str!("../examples/scenes/inflow_outflow_2d.toml"),
        Some(2000),
    );
    parts_match_the_whole::<2>(&s, 3);
}

#[test]
fn parts_of_the_galactic_disk() {
    let s = scene(
        include_str!("../examples/scenes/galactic_disk.toml"),
        Some(2000),
    );
    parts_match_the_whole::<2>(&s, 2);
}

#[test]
fn a_part_of_a_rank_past_the_count_is_refused() {
    let s = scene(
        include_str!("../examples/scenes/sod_seed_1d.toml"),
        Some(100),
    );
    let e = s
        .build_part::<1>(2, 2)
        .err()
        .expect("rank 2 of 2 is refused");
    assert!(e.to_string().contains("rank 2 of 2"), "{e}");
}

/// Ranks as threads for [`Sim::add_hosted_gas`]: each collective call puts
/// every thread's values in its slot, waits for all, and reads the slots.
struct Threads {
    rank: usize,
    slots: Arc<Mutex<Vec<Vec<Vec<f64>>>>>,
    barrier: Arc<Barrier>,
}

impl Threads {
    /// Every thread's `mine`, in rank order.
    fn all(&mut self, mine: Vec<Vec<f64>>) -> Vec<Vec<Vec<f64>>> {
        self.slots.lock().unwrap()[self.rank] = mine;
        self.barrier.wait();
        let all = self.slots.lock().unwrap().clone();
        self.barrier.wait();
        all
    }

    fn reduce_with(&mut self, values: &mut [f64], f: fn(f64, f64) -> f64) {
        let all = self.all(vec![values.to_vec()]);
        for (k, v) in values.iter_mut().enumerate() {
            *v = all.iter().map(|s| s[0][k]).reduce(f).unwrap();
        }
    }
}

impl Reduce for Threads {
    fn sum(&mut self, values: &mut [f64]) -> Result<()> {
        self.reduce_with(values, |a, b| a + b);
        Ok(())
    }
    fn min(&mut self, values: &mut [f64]) -> Result<()> {
        self.reduce_with(values, f64::min);
        Ok(())
    }
}

impl<const D: usize> Distribute<D> for Threads {
    fn rank(&self) -> usize {
        self.rank
    }
    fn ranks(&self) -> usize {
        self.slots.lock().unwrap().len()
    }
    fn agree(&mut self, mine: Option<&Error>) -> Result<()> {
        let message = mine.map(|e| e.to_string().into_bytes().into_iter().map(f64::from));
        let all = self.all(vec![message.map_or(Vec::new(), Iterator::collect)]);
        match all.iter().position(|s| !s[0].is_empty()) {
            None => Ok(()),
            Some(part) if part == self.rank => Err(mine.unwrap().clone()),
            Some(part) => Err(Error::Part {
                part,
                message: String::from_utf8(all[part][0].iter().map(|&b| b as u8).collect())
                    .unwrap(),
                kind: sphgas::ErrorKind::NotReady,
            }),
        }
    }
    fn reduce(&mut self) -> &mut dyn Reduce {
        self
    }
    fn exchange(&mut self, send: &[f64], counts: &[usize]) -> Result<Vec<f64>> {
        let mut parts = Vec::new();
        let mut rest = send;
        for &c in counts {
            let (to, after) = rest.split_at(c);
            parts.push(to.to_vec());
            rest = after;
        }
        let all = self.all(parts);
        Ok(all.iter().flat_map(|s| s[self.rank].clone()).collect())
    }
    fn partition(&mut self, _: &Sim<D>, _: Decomposition<D>) -> Result<Box<dyn Partition<D>>> {
        Err(Error::NotReady("threads make no partition".into()))
    }
}

/// A maker of simulations configured as `whole`, without particles.
fn configuration<const D: usize>(whole: &Sim<D>) -> impl Fn() -> Sim<D> + Send + use<D> {
    let (gamma, domain) = (whole.gamma(), *whole.domain());
    let (boundaries, scheme) = (*whole.boundaries(), *whole.scheme());
    move || Sim::<D>::new(IdealGas::new(gamma).unwrap(), domain, boundaries, scheme).unwrap()
}

/// The whole scene's gas given to `ranks` hosts, host r the r-th of
/// consecutive shares of the sizes `shares` (in id order), each part
/// built on a thread of its own by `Sim::add_hosted_gas`.
fn hosted_parts<const D: usize>(
    scene: &Scene,
    shares: &[usize],
) -> Vec<(Sim<D>, Decomposition<D>)> {
    let whole = scene.build_sim::<D>().unwrap();
    let p = whole.particles();
    let n = whole.gas_count();
    let total: usize = shares.iter().sum();
    let mut bounds = vec![0];
    for s in shares {
        bounds.push(bounds.last().unwrap() + s * n / total);
    }
    *bounds.last_mut().unwrap() = n;
    let empty = configuration(&whole);
    on_threads(shares.len(), |rank, threads| {
        let own = bounds[rank]..bounds[rank + 1];
        let mut sim = empty();
        let mine = HostGas {
            position: &p.position[own.clone()],
            velocity: &p.velocity[own.clone()],
            mass: &p.mass[own.clone()],
            density: &p.density[own.clone()],
            internal_energy: &p.internal_energy[own],
        };
        let split = sim.add_hosted_gas(mine, threads).unwrap();
        (sim, split)
    })
}

/// `f(rank, distribute)` on `ranks` threads at once, each a rank of
/// [`Threads`]; the results in rank order.
fn on_threads<T: Send>(ranks: usize, f: impl Fn(usize, &mut Threads) -> T + Sync) -> Vec<T> {
    let slots = Arc::new(Mutex::new(vec![Vec::new(); ranks]));
    let barrier = Arc::new(Barrier::new(ranks));
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..ranks)
            .map(|rank| {
                let mut threads = Threads {
                    rank,
                    slots: Arc::clone(&slots),
                    barrier: Arc::clone(&barrier),
                };
                let f = &f;
                scope.spawn(move || f(rank, &mut threads))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

#[test]
fn hosted_parts_of_the_tube_with_morris_walls() {
    let s = scene(
        include_str!("../examples/scenes/walls_morris_1d.toml"),
        Some(400),
    );
    parts_are_the_whole::<1>(&s, hosted_parts(&s, &[1, 2, 3]));
}

#[test]
fn hosted_parts_of_the_inflow_outflow_channel_from_one_host_rank() {
    // One host rank holds every particle (as a host that reads its file
    // on rank 0 only): the others start with none.
    let s = scene(
        include_str!("../examples/scenes/inflow_outflow_2d.toml"),
        Some(2000),
    );
    parts_are_the_whole::<2>(&s, hosted_parts(&s, &[0, 1, 0]));
}

#[test]
fn hosted_parts_of_the_2d_strip_and_the_monaghan_tube() {
    let s = scene(
        include_str!("../examples/scenes/sod_seed_2d.toml"),
        Some(3000),
    );
    parts_are_the_whole::<2>(&s, hosted_parts(&s, &[2, 1]));
    let s = scene(
        include_str!("../examples/scenes/walls_monaghan_1d.toml"),
        Some(400),
    );
    parts_are_the_whole::<1>(&s, hosted_parts(&s, &[1, 1, 1]));
}

#[test]
fn a_hosted_part_that_fails_fails_every_part() {
    // A simulation that already has gas refuses hosted gas: that part's
    // error, and every other part's error names it.
    let s = scene(
        include_str!("../examples/scenes/sod_seed_1d.toml"),
        Some(100),
    );
    let empty = configuration(&s.build_sim::<1>().unwrap());
    let errors = on_threads(2, |rank, threads| {
        let mut sim = empty();
        if rank == 1 {
            let x = Vector::<1>::new(0.0);
            sim.add_gas(x, Vector::<1>::zeros(), 1.0, 1.0, 1.0).unwrap();
        }
        let none = HostGas::<1> {
            position: &[],
            velocity: &[],
            mass: &[],
            density: &[],
            internal_energy: &[],
        };
        sim.add_hosted_gas(none, threads).err().unwrap()
    });
    assert!(
        errors[1].to_string().contains("without particles"),
        "{}",
        errors[1]
    );
    assert!(
        matches!(&errors[0], Error::Part { part: 1, message, .. } if message.contains("without particles")),
        "{}",
        errors[0]
    );
}
