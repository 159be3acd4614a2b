//! Pair-list build on a 2D galactic disk: rings of equal-mass particles with surface
//! density Σ ∝ 1/cosh(r/L), L = 1, h = 1.3 (m/Σ(r))^½, so h grows by ~3× out to
//! R = 3 and ~9× out to R = 5; and a uniform square lattice for comparison.
//!
//! `cargo bench --bench pairs -- [N] [THREADS] [max]` prints, per set, the median time
//! of a cell-list rebuild and of a pair-list build (reach 2.2, the adaptive solve's),
//! the candidates tested and the pairs kept per particle. The cells are as the
//! simulation sizes them, half the search radius of the median h; with `max`, as it
//! sized them before, half the largest radius, and the candidates counted are those of
//! a search of the largest radius from every particle (the former pair-list build).

use sphgas::parallel::Exec;
use sphgas::search::{CellList, PairList};
use sphgas::Vector;
use std::f64::consts::PI;
use std::time::Instant;

const REACH: f64 = 2.2;
const REPEATS: usize = 25;

/// Rings out to `radius`, about `n` particles: positions and smoothing lengths.
fn disk(n: usize, radius: f64) -> (Vec<Vector<2>>, Vec<f64>) {
    let sigma = |r: f64| 1.0 / r.cosh();
    // Total mass ∫ 2πr Σ dr (midpoint rule), shared by n particles.
    let steps = 100_000;
    let dr = radius / steps as f64;
    let total: f64 = (0..steps)
        .map(|k| {
            let r = (k as f64 + 0.5) * dr;
            2.0 * PI * r * sigma(r) * dr
        })
        .sum();
    let m = total / n as f64;
    let spacing = |r: f64| (m / sigma(r)).sqrt();
    let (mut x, mut h) = (Vec::new(), Vec::new());
    // A ring of width s at r holds 2πr s Σ(r) / m particles.
    let mut inner = 0.0;
    let mut ring = 0;
    while inner < radius {
        let s = spacing(inner);
        let r = inner + 0.5 * s;
        let count = ((2.0 * PI * r * s * sigma(r) / m).round() as usize).max(1);
        let phase = ring as f64 * 0.618_033_988_749_895 * 2.0 * PI;
        for k in 0..count {
            let t = phase + 2.0 * PI * k as f64 / count as f64;
            x.push(Vector::<2>::new(r * t.cos(), r * t.sin()));
            h.push(1.3 * spacing(r));
        }
        inner += s;
        ring += 1;
    }
    (x, h)
}

/// A square lattice of about `n` particles in the unit square, h = 1.3 spacing.
fn lattice(n: usize) -> (Vec<Vector<2>>, Vec<f64>) {
    let side = (n as f64).sqrt().round() as usize;
    let dx = 1.0 / side as f64;
    let x = (0..side * side)
        .map(|k| {
            Vector::<2>::new(
                ((k % side) as f64 + 0.5) * dx,
                ((k / side) as f64 + 0.5) * dx,
            )
        })
        .collect::<Vec<_>>();
    (x, vec![1.3 * dx; side * side])
}

fn median(h: &[f64]) -> f64 {
    let mut s = h.to_vec();
    let k = (s.len() - 1) / 2;
    *s.select_nth_unstable_by(k, f64::total_cmp).1
}

fn median_seconds(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[REPEATS / 2]
}

fn measure(
    label: &str,
    pool: &rayon::ThreadPool,
    by_max: bool,
    (x, h): (Vec<Vector<2>>, Vec<f64>),
) {
    let (lo, hi) = (Vector::<2>::repeat(-10.0), Vector::<2>::repeat(10.0));
    let largest = REACH * h.iter().copied().fold(0.0, f64::max);
    let edge = if by_max { largest } else { REACH * median(&h) } / 2.0;
    let mut cells = CellList::<2>::new();
    cells.rebuild(&x, &lo, &hi, [false; 2], edge).unwrap();
    // Rows by cell, as the simulation keeps them.
    let order = cells.order().to_vec();
    let x: Vec<_> = order.iter().map(|&i| x[i as usize]).collect();
    let h: Vec<_> = order.iter().map(|&i| h[i as usize]).collect();
    let n = x.len();
    let exec = Exec::new(pool, n);
    let t_cells = median_seconds(|| cells.rebuild(&x, &lo, &hi, [false; 2], edge).unwrap());
    let mut pairs = PairList::default();
    let t_pairs = median_seconds(|| pairs.build(exec, &cells, &x, &h, REACH).unwrap());
    let radius = |i: usize| if by_max { largest } else { REACH * h[i] };
    let tested: usize = (0..n).map(|i| cells.candidates(&x[i], radius(i))).sum();
    let (h_min, h_max) = h
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    println!(
        "{label:<16} N {n:>6}  h {h_min:.3}..{h_max:.3}  cells {:?}  rebuild {:.2} ms  \
         pairs {:.2} ms  tested/particle {:.1}  kept/particle {:.1}",
        cells.cell_counts(),
        1e3 * t_cells,
        1e3 * t_pairs,
        tested as f64 / n as f64,
        pairs.total() as f64 / n as f64,
    );
}

fn main() {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    let by_max = raw.iter().any(|a| a == "max");
    let args: Vec<usize> = raw.iter().filter_map(|a| a.parse().ok()).collect();
    let n = args.first().copied().unwrap_or(40_000);
    let threads = args.get(1).copied().unwrap_or(2);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let cells = if by_max { "largest" } else { "median" };
    println!("threads {threads}, reach {REACH}, cells from the {cells} h, median of {REPEATS}");
    measure("disk R = 3", &pool, by_max, disk(n, 3.0));
    measure("disk R = 5", &pool, by_max, disk(n, 5.0));
    measure("lattice", &pool, by_max, lattice(n));
}
