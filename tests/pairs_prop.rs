//! Property test: the pair lists hold, for every particle i, exactly the particles j
//! (i included) with r_ij < reach·max(h_i, h_j), each once, against a brute-force
//! search, in 1, 2 and 3 dimensions, with and without wrapping axes, with h varying by
//! up to 10× (at random or growing away from a dense centre), and with cells from a
//! quarter of the smallest search radius to the largest. Positions on wrapping axes
//! lie in [lo, hi), as the simulation keeps them.

use proptest::collection::vec;
use proptest::prelude::*;
use sphgas::parallel::{Exec, PARALLEL_THRESHOLD};
use sphgas::search::{CellList, Geometry, PairList};
use sphgas::Vector;

#[derive(Debug, Clone)]
struct Case {
    lo: Vec<f64>,
    len: Vec<f64>,
    /// Axes that wrap (bit a for axis a).
    mask: u32,
    /// Largest search radius as a fraction of the largest allowed one.
    radius_frac: f64,
    /// Largest h over smallest, 1..10.
    ratio: f64,
    /// h at random (false) or growing with the distance from the box centre (true).
    radial: bool,
    /// Cell edge: log-uniform from a quarter of the smallest radius (0) to the largest (1).
    cell_frac: f64,
    reach: f64,
    /// Per particle: a coordinate fraction per axis (squared towards the centre when
    /// `radial`), and the h fraction.
    raw: Vec<(Vec<f64>, f64)>,
}

fn case(d: usize, max_n: usize) -> impl Strategy<Value = Case> {
    (
        vec(-3.0..3.0f64, d),
        vec(0.5..5.0f64, d),
        0u32..(1 << d),
        0.05..1.0f64,
        prop_oneof![Just(1.0), Just(10.0), 1.0..10.0f64],
        any::<bool>(),
        0.0..1.0f64,
        prop_oneof![Just(2.0), Just(2.2)],
        (1usize..max_n).prop_flat_map(move |n| vec((vec(0.0..1.0f64, d), 0.0..1.0f64), n)),
    )
        .prop_map(
            |(lo, len, mask, radius_frac, ratio, radial, cell_frac, reach, raw)| Case {
                lo,
                len,
                mask,
                radius_frac,
                ratio,
                radial,
                cell_frac,
                reach,
                raw,
            },
        )
}

/// Positions, smoothing lengths and the box of a case.
struct Setup<const D: usize> {
    lo: Vector<D>,
    hi: Vector<D>,
    periodic: [bool; D],
    position: Vec<Vector<D>>,
    h: Vec<f64>,
    cell: f64,
}

fn setup<const D: usize>(c: &Case) -> Setup<D> {
    let periodic: [bool; D] = std::array::from_fn(|a| c.mask & (1 << a) != 0);
    let lo = Vector::<D>::from_fn(|a, _| c.lo[a]);
    let hi = Vector::<D>::from_fn(|a, _| c.lo[a] + c.len[a]);
    let half_period = (0..D)
        .filter(|&a| periodic[a])
        .map(|a| 0.5 * c.len[a])
        .fold(f64::INFINITY, f64::min);
    let largest = c.radius_frac * half_period.min(2.0);
    let h_max = largest / c.reach;
    let mut position = Vec::with_capacity(c.raw.len());
    let mut h = Vec::with_capacity(c.raw.len());
    for (x, u) in &c.raw {
        let mut r2 = 0.0;
        let p = Vector::<D>::from_fn(|a, _| {
            // Radial: dense at the centre of the box, sparse at the edges.
            let f = if c.radial {
                let s = 2.0 * x[a] - 1.0;
                0.5 + 0.5 * s * s.abs()
            } else {
                x[a]
            };
            r2 += (2.0 * f - 1.0) * (2.0 * f - 1.0);
            (lo[a] + f * c.len[a]).min(hi[a] - 1e-12 * c.len[a])
        });
        position.push(p);
        let t = if c.radial { (r2 / D as f64).sqrt() } else { *u };
        h.push(h_max * c.ratio.powf(t - 1.0));
    }
    let smallest = c.reach * h.iter().copied().fold(f64::INFINITY, f64::min);
    let cell_min = 0.25 * smallest;
    let cell = (cell_min * (largest / cell_min).powf(c.cell_frac)).min(half_period);
    Setup {
        lo,
        hi,
        periodic,
        position,
        h,
        cell,
    }
}

fn build<const D: usize>(s: &Setup<D>, reach: f64, threads: usize) -> PairList {
    let mut cells = CellList::<D>::new();
    cells
        .rebuild(&s.position, &s.lo, &s.hi, s.periodic, s.cell)
        .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut pairs = PairList::default();
    let exec = Exec::new(&pool, s.position.len());
    pairs.build(exec, &cells, &s.position, &s.h, reach).unwrap();
    pairs
}

fn check<const D: usize>(c: &Case) -> Result<(), TestCaseError> {
    let s = setup::<D>(c);
    let pairs = build(&s, c.reach, 1);
    let n = s.position.len();
    let mut total = 0;
    for i in 0..n {
        let mut got: Vec<usize> = pairs.of(i).iter().map(|&j| j as usize).collect();
        got.sort();
        let want: Vec<usize> = (0..n)
            .filter(|&j| {
                let r = Geometry::new(&s.lo, &s.hi, s.periodic)
                    .minimum_image(&s.position[i], &s.position[j])
                    .norm();
                r < c.reach * s.h[i].max(s.h[j])
            })
            .collect();
        prop_assert_eq!(&got, &want, "particle {}, h {}", i, s.h[i]);
        total += got.len();
    }
    prop_assert_eq!(pairs.total(), total);
    check_gathering(&s, c.reach, &pairs)
}

/// What `build_gathering` folds in the walk is the sum over each particle's
/// list of a function of support reach·h_i (here (reach·h_i)² − r², cut at
/// 0), and the lists it builds are those of `build`, entry for entry.
fn check_gathering<const D: usize>(
    s: &Setup<D>,
    reach: f64,
    plain: &PairList,
) -> Result<(), TestCaseError> {
    let mut cells = CellList::<D>::new();
    cells
        .rebuild(&s.position, &s.lo, &s.hi, s.periodic, s.cell)
        .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let exec = Exec::new(&pool, s.position.len());
    let mut pairs = PairList::default();
    let mut sums: Vec<(f64, f64)> = Vec::new();
    pairs
        .build_gathering(
            exec,
            &cells,
            &s.position,
            &s.h,
            reach,
            &mut sums,
            |i| ((reach * s.h[i]).powi(2), 0.0),
            |acc, _j, r2| acc.1 += (acc.0 - r2).max(0.0),
        )
        .unwrap();
    prop_assert!(pairs.generation() != plain.generation());
    let g = Geometry::new(&s.lo, &s.hi, s.periodic);
    for (i, gathered) in sums.iter().enumerate() {
        prop_assert_eq!(pairs.of(i), plain.of(i), "particle {}", i);
        let support2 = (reach * s.h[i]).powi(2);
        let want: f64 = pairs
            .of(i)
            .iter()
            .map(|&j| {
                let r2 = g
                    .minimum_image(&s.position[i], &s.position[j as usize])
                    .norm_squared();
                (support2 - r2).max(0.0)
            })
            .sum();
        prop_assert!(
            (gathered.1 - want).abs() <= 1e-9 * support2 * (1 + pairs.of(i).len()) as f64,
            "particle {}: gathered {} against {}",
            i,
            gathered.1,
            want
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn pair_lists_are_the_brute_force_sets_1d(c in case(1, 200)) {
        check::<1>(&c)?;
    }

    #[test]
    fn pair_lists_are_the_brute_force_sets_2d(c in case(2, 300)) {
        check::<2>(&c)?;
    }

    #[test]
    fn pair_lists_are_the_brute_force_sets_3d(c in case(3, 300)) {
        check::<3>(&c)?;
    }
}

/// A set large enough for the parallel path: the lists are the same for one and two
/// threads, entry for entry, and long enough to need a wider stride.
#[test]
fn pair_lists_do_not_depend_on_the_thread_count() {
    let n = 2 * PARALLEL_THRESHOLD;
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let raw = (0..n).map(|_| (vec![next(), next()], next())).collect();
    let c = Case {
        lo: vec![0.0, 0.0],
        len: vec![1.0, 1.0],
        mask: 0b10,
        radius_frac: 0.2,
        ratio: 10.0,
        radial: true,
        cell_frac: 0.3,
        reach: 2.0,
        raw,
    };
    check::<2>(&c).unwrap();
    let st = setup::<2>(&c);
    let (one, two) = (build(&st, 2.0, 1), build(&st, 2.0, 2));
    assert!((0..n).any(|i| one.of(i).len() > 16));
    for i in 0..n {
        assert_eq!(one.of(i), two.of(i), "particle {i}");
    }
}
