//! A part of a distributed run built on its own (`Scene::build_part`): the
//! rank's region of the bisection of the whole gas, with the ids the whole
//! simulation gives, and the same boundary particles — so that no rank has
//! to hold the whole scene as rows.

use crate::common::scene;
use sphgas::partition::OWNED;
use sphgas::{Scene, Sim};
use std::collections::BTreeMap;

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
    let mut whole = scene.build_sim::<D>().unwrap();
    let whole_gas = gas_rows(&whole, false);
    whole.prepare().unwrap();
    let whole_boundary = boundary_rows(&whole);
    let mut union = Rows::new();
    for rank in 0..ranks {
        let (mut part, split) = scene.build_part::<D>(rank, ranks).unwrap();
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
