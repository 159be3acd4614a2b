//! Property test: the cell list finds exactly the brute-force neighbour sets, with the
//! same minimum-image separations, in 1, 2 and 3 dimensions and for every combination of
//! wrapping axes (the seed's modified search across periodic boundaries, eq. 26), with
//! cells from a quarter of the query radius up to half the period — smaller or larger
//! than the radius — and with several radii queried from one list. The axes that wrap
//! come from a `Boundaries` value as the simulation builds it (`Boundaries::wrapping`):
//! periodic or recycle axes wrap, axes with free, outflow, inflow or wall sides do not.

use proptest::collection::vec;
use proptest::prelude::*;
use sphgas::search::{brute_force_neighbours, CellList, Geometry};
use sphgas::Vector;
use sphgas::{Boundaries, BoundaryKind, InflowState, Side};

/// Raw random input; turned into positions once the box and radius are known.
#[derive(Debug, Clone)]
struct Case {
    lo: Vec<f64>,
    len: Vec<f64>,
    /// Axes that wrap (bit a for axis a).
    mask: u32,
    /// Per axis, which kinds make it wrap or not (see [`boundaries`]).
    kinds: Vec<(u8, u8, u8)>,
    /// Radius as a fraction of the largest allowed one.
    radius_frac: f64,
    /// Cell size: kinds 0..4 are exactly radius / (kind + 1); otherwise log-uniform between
    /// radius / 4 (fraction 0) and the largest allowed value (1).
    cell: (u8, f64),
    /// Per query, a second radius as a fraction of the first.
    radius2_frac: f64,
    /// One (kind, fraction) per particle and axis.
    coords: Vec<(u8, f64)>,
    /// Extra query points that are not particles.
    queries: Vec<(u8, f64)>,
}

fn case(d: usize) -> impl Strategy<Value = Case> {
    case_with(d, 0u32..(1 << d), 0.01..1.0f64)
}

/// Small periodic boxes: a radius of nearly half the (shortest) period, so a stencil of
/// cells from r/4 to L/2 covers more than the whole row (2k + 1 > n cells).
fn tiny_case(d: usize) -> impl Strategy<Value = Case> {
    case_with(d, 1u32..(1 << d), 0.9..1.0f64)
}

fn case_with(
    d: usize,
    mask: impl Strategy<Value = u32>,
    radius_frac: impl Strategy<Value = f64>,
) -> impl Strategy<Value = Case> {
    (
        vec(-3.0..3.0f64, d),
        vec(0.5..5.0f64, d),
        mask,
        radius_frac,
        (
            0u8..10,
            prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64],
            0.05..1.5f64,
        ),
        (1usize..300).prop_flat_map(move |n| vec((0u8..20, 0.0..1.0f64), n * d)),
        vec((0u8..20, 0.0..1.0f64), 4 * d),
        vec((0u8..2, 0u8..5, 0u8..4), d),
    )
        .prop_map(
            |(lo, len, mask, radius_frac, (kind, frac, radius2_frac), coords, queries, kinds)| {
                Case {
                    lo,
                    len,
                    mask,
                    kinds,
                    radius_frac,
                    cell: (kind, frac),
                    radius2_frac,
                    coords,
                    queries,
                }
            },
        )
}

/// The boundaries of a box whose axes in `mask` wrap: such an axis is periodic or
/// recycle (with an inflow state), the others get non-wrapping kinds on each side —
/// free, outflow, Morris or Monaghan walls, or inflow on the low side (with a state
/// entering the box). The value is a valid scene's.
fn boundaries<const D: usize>(mask: u32, kinds: &[(u8, u8, u8)]) -> Boundaries<D> {
    const OPEN: [BoundaryKind; 5] = [
        BoundaryKind::Free,
        BoundaryKind::Outflow,
        BoundaryKind::MorrisWall,
        BoundaryKind::MonaghanWall,
        BoundaryKind::Inflow,
    ];
    let mut b = Boundaries::<D>::default();
    for (a, &(wrap_kind, low, high)) in kinds.iter().enumerate().take(D) {
        let (lo, hi) = if mask & (1 << a) != 0 {
            let k = [BoundaryKind::Periodic, BoundaryKind::Recycle][wrap_kind as usize];
            (k, k)
        } else {
            (OPEN[low as usize], OPEN[high as usize]) // high: never inflow
        };
        b.set(a, Side::Low, lo);
        b.set(a, Side::High, hi);
        if matches!(lo, BoundaryKind::Recycle | BoundaryKind::Inflow) {
            b.inflow[a] = Some(InflowState {
                density: 1.0,
                pressure: 1.0,
                velocity: Vector::<D>::from_fn(|k, _| if k == a { 1.0 } else { 0.0 }),
            });
        }
    }
    b
}

/// A coordinate on one axis: edge cases, clusters at the walls, a coarse lattice (for
/// coincident points), points outside the box on non-periodic axes, and uniform ones.
fn coordinate(kind: u8, f: f64, lo: f64, len: f64, periodic: bool, radius: f64) -> f64 {
    let hi = lo + len;
    if periodic {
        match kind {
            0 => lo,
            1 => hi, // x == hi: must wrap to the first cell
            2 => lo - 1e-15 * len,
            3 => hi - 1e-15 * len,
            4 => lo + f * radius,
            5 => hi - f * radius,
            6 => lo + (f * 8.0).floor() / 8.0 * len,
            _ => lo + f * len,
        }
    } else {
        match kind {
            0 => lo - (1.0 + f) * 40.0 * len,
            1 => hi + (1.0 + f) * 40.0 * len,
            2..=4 => lo + (3.0 * f - 1.0) * len,
            5 => lo,
            6 => lo + (f * 8.0).floor() / 8.0 * len,
            _ => lo + f * len,
        }
    }
}

fn check<const D: usize>(c: &Case, tiny: bool) -> Result<(), TestCaseError> {
    let boundaries = boundaries::<D>(c.mask, &c.kinds);
    prop_assert!(boundaries.validate().is_ok(), "{:?}", boundaries.validate());
    let periodic = boundaries.wrapping();
    let wanted: [bool; D] = std::array::from_fn(|a| c.mask & (1 << a) != 0);
    prop_assert_eq!(periodic, wanted, "wrapping axes of {:?}", boundaries);
    let lo = Vector::<D>::from_fn(|a, _| c.lo[a]);
    let hi = Vector::<D>::from_fn(|a, _| c.lo[a] + c.len[a]);
    let half_period = (0..D)
        .filter(|&a| periodic[a])
        .map(|a| 0.5 * (hi[a] - lo[a]))
        .fold(f64::INFINITY, f64::min);
    let radius_max = if half_period.is_finite() {
        half_period
    } else {
        2.0
    };
    let radius = c.radius_frac * radius_max;
    let cell_max = if half_period.is_finite() {
        half_period
    } else {
        4.0 * radius
    };
    let cell_min = 0.25 * radius;
    let cell_size = match c.cell {
        (k @ 0..=3, _) => radius / f64::from(k + 1),
        (_, f) => cell_min * (cell_max / cell_min).powf(f),
    }
    .clamp(cell_min, cell_max);
    // A second radius per query, up to 1.5 times the first, short of half the period: at
    // exactly L/2, lattice points L/2 apart are inside or not by rounding alone.
    let radius2 = (c.radius2_frac * radius).min(radius_max * (1.0 - 1e-9));

    let point = |raw: &[(u8, f64)]| {
        Vector::<D>::from_fn(|a, _| {
            let (k, f) = raw[a];
            coordinate(k, f, lo[a], hi[a] - lo[a], periodic[a], radius)
        })
    };
    let pts: Vec<Vector<D>> = c.coords.chunks(D).map(point).collect();
    let n = pts.len();

    // Warm the list on a different set first, so stale buffers would show.
    let mut cl = CellList::<D>::new();
    cl.rebuild(&pts[..n / 2], &lo, &hi, periodic, cell_size)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    cl.rebuild(&pts, &lo, &hi, periodic, cell_size)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;

    let counts = cl.cell_counts();
    prop_assert!(counts.iter().all(|&k| k >= 1));
    prop_assert!(counts.iter().product::<usize>() <= (2 * n).max(64));
    prop_assert!(cl.cell_size() >= cell_size);
    let len: Vec<f64> = (0..D).map(|a| hi[a] - lo[a]).collect();
    if tiny {
        // On the shortest periodic axis the stencil is wider than the grid.
        let a = (0..D)
            .filter(|&a| periodic[a])
            .min_by(|&a, &b| len[a].total_cmp(&len[b]))
            .unwrap();
        let k = (radius * counts[a] as f64 / len[a]).ceil() as usize;
        prop_assert!(2 * k + 1 > counts[a], "k = {}, {} cells", k, counts[a]);
    }
    let mut seen = vec![false; n];
    for &i in cl.order() {
        prop_assert!(!std::mem::replace(&mut seen[i as usize], true));
    }
    prop_assert!(seen.iter().all(|&s| s) && cl.order().len() == n);

    let extra: Vec<Vector<D>> = c.queries.chunks(D).map(point).collect();
    let queries = pts.iter().chain(&extra).enumerate();
    for ((qi, x), radius) in queries.flat_map(|q| [(q, radius), (q, radius2)]) {
        let mut got: Vec<(usize, Vector<D>, f64)> = Vec::new();
        cl.for_each_neighbour(x, radius, |j, d, r2| got.push((j, d, r2)));
        got.sort_by_key(|e| e.0);
        let ids: Vec<usize> = got.iter().map(|e| e.0).collect();
        let want = brute_force_neighbours(&pts, x, &lo, &hi, periodic, radius);
        prop_assert_eq!(&ids, &want, "query {} at {:?}", qi, x);
        if qi < n {
            prop_assert!(ids.binary_search(&qi).is_ok(), "particle misses itself");
        }
        for (j, d, r2) in got {
            let m = Geometry::new(&lo, &hi, periodic).minimum_image(x, &pts[j]);
            prop_assert!(
                (d - m).amax() <= 1e-12,
                "dx {:?} vs {:?} for j = {}",
                d,
                m,
                j
            );
            prop_assert!((r2 - d.norm_squared()).abs() <= 1e-12);
            prop_assert!(r2 < radius * radius);
            if j == qi {
                prop_assert_eq!(d, Vector::<D>::zeros());
            }
        }
    }
    Ok(())
}

proptest! {
    // No regression files: failures print the minimal case instead.
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn matches_brute_force_1d(c in case(1)) {
        check::<1>(&c, false)?;
    }

    #[test]
    fn matches_brute_force_2d(c in case(2)) {
        check::<2>(&c, false)?;
    }

    #[test]
    fn matches_brute_force_3d(c in case(3)) {
        check::<3>(&c, false)?;
    }

    #[test]
    fn tiny_periodic_boxes_1d(c in tiny_case(1)) {
        check::<1>(&c, true)?;
    }

    #[test]
    fn tiny_periodic_boxes_2d(c in tiny_case(2)) {
        check::<2>(&c, true)?;
    }

    #[test]
    fn tiny_periodic_boxes_3d(c in tiny_case(3)) {
        check::<3>(&c, true)?;
    }
}
