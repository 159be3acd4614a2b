//! O(N) cell-list (linked-cell) neighbour search in 1, 2 and 3 dimensions.
//!
//! The list is rebuilt every step by a counting sort of the particles into cells of at
//! least the search radius, and keeps a copy of the positions sorted by cell, so a query
//! scans the 3^D cells around the query point through contiguous memory.
//!
//! Periodic axes implement the seed paper's *modified search across the boundary*
//! (its eq. 26, `|x_i − x_wall| + |x_j − x_wall| < 2h`): particles in an edge cell also
//! see the opposite edge cell, with the separation measured through the boundary. This
//! lives in [`CellList::for_each_neighbour`]: cell indices wrap, and each wrapped cell is
//! scanned with the query point shifted by ∓L — no ghost particles are created.

use nalgebra::SVector;
use std::fmt;

/// A position or separation in `D` dimensions.
/// Candidates tested per batch in the query loop.
const CHUNK: usize = 64;

pub type Vector<const D: usize> = SVector<f64, D>;

/// Invalid input to [`CellList::rebuild`].
#[derive(Debug, Clone, PartialEq)]
pub struct NeighbourError(pub String);

impl fmt::Display for NeighbourError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "neighbour search: {}", self.0)
    }
}

impl std::error::Error for NeighbourError {}

/// Geometry of the cell grid (small, `Copy`, read by every query).
#[derive(Debug, Clone, Copy)]
struct Grid<const D: usize> {
    /// Cells per axis (always >= 1).
    n: [usize; D],
    /// Linear-index stride per axis (axis 0 is contiguous).
    stride: [usize; D],
    /// Lower corner of cell 0: `lo` on periodic axes, the bounding-box minimum elsewhere.
    origin: [f64; D],
    /// Cells per unit length.
    inv_w: [f64; D],
    /// Period `hi − lo` on periodic axes, 0 elsewhere.
    period: [f64; D],
    periodic: [bool; D],
    /// The `cell_size` given to the last rebuild (largest allowed query radius).
    cell_size: f64,
}

impl<const D: usize> Grid<D> {
    fn empty() -> Self {
        Grid {
            n: [1; D],
            stride: [1; D],
            origin: [0.0; D],
            inv_w: [0.0; D],
            period: [0.0; D],
            periodic: [false; D],
            cell_size: 0.0,
        }
    }

    /// Cell coordinate of `xa` on axis `a`, and `xa` wrapped by whole periods so that it
    /// lies in that cell (periodic axes; unchanged elsewhere). Off-grid points on
    /// non-periodic axes are clamped to the edge cell. Rebuild and query both use this, so
    /// a particle and a query at the same point agree bit for bit.
    #[inline(always)]
    fn axis_cell(&self, a: usize, xa: f64) -> (usize, f64) {
        let n = self.n[a];
        let t = ((xa - self.origin[a]) * self.inv_w[a]).floor();
        if self.periodic[a] {
            let ci = t as i64; // saturating; NaN -> 0
            let ni = n as i64;
            if (0..ni).contains(&ci) {
                (ci as usize, xa)
            } else {
                let k = ci.div_euclid(ni);
                ((ci - k * ni) as usize, xa - k as f64 * self.period[a])
            }
        } else if t <= 0.0 {
            (0, xa)
        } else if t >= (n - 1) as f64 {
            (n - 1, xa)
        } else {
            (t as usize, xa)
        }
    }

    /// Linear cell index and wrapped position of `x`.
    #[inline(always)]
    fn locate(&self, x: &Vector<D>) -> (usize, Vector<D>) {
        let mut c = 0;
        let mut w = *x;
        for a in 0..D {
            let (ca, xa) = self.axis_cell(a, x[a]);
            c += ca * self.stride[a];
            w[a] = xa;
        }
        (c, w)
    }

    fn total_cells(&self) -> usize {
        self.n.iter().product()
    }
}

/// Cell list with cells of at least `cell_size` (usually the kernel support 2h_max).
#[derive(Debug, Clone)]
pub struct CellList<const D: usize> {
    grid: Grid<D>,
    /// `cell_start[c]..cell_start[c + 1]` is the slice of cell `c` in `order` / `pos`.
    cell_start: Vec<u32>,
    /// Particle indices sorted by cell (stable: by index within a cell).
    order: Vec<u32>,
    /// Positions in `order`, wrapped into `[lo, hi)` on periodic axes.
    pos: Vec<Vector<D>>,
}

impl<const D: usize> Default for CellList<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> CellList<D> {
    /// An empty list (no allocation until the first rebuild).
    pub fn new() -> Self {
        assert!((1..=3).contains(&D), "CellList supports D = 1, 2, 3");
        CellList {
            grid: Grid::empty(),
            cell_start: Vec::new(),
            order: Vec::new(),
            pos: Vec::new(),
        }
    }

    /// Rebuild for `positions`. `lo`/`hi`: the domain box. On axes with `periodic[a] == true`
    /// positions are expected in [lo, hi) (the caller wraps them; x == hi, round-off or even
    /// whole periods outside are wrapped here) and pairs wrap with period hi − lo. On other
    /// axes the grid covers the bounding box of the positions (they may be far outside
    /// [lo, hi]). `cell_size` must be >= the largest radius later passed to the queries and,
    /// on periodic axes, <= (hi − lo)/2 (so every query radius is too); an error otherwise.
    /// Allocates only when N or the cell count grows. The total cell count is capped at
    /// max(2N, 64) by enlarging cells (non-periodic axes first), so memory stays O(N).
    pub fn rebuild(
        &mut self,
        positions: &[Vector<D>],
        lo: &Vector<D>,
        hi: &Vector<D>,
        periodic: [bool; D],
        cell_size: f64,
    ) -> Result<(), NeighbourError> {
        let np = positions.len();
        if !(cell_size.is_finite() && cell_size > 0.0) {
            return Err(NeighbourError(format!(
                "cell_size must be finite and > 0, got {cell_size}"
            )));
        }
        if np >= u32::MAX as usize {
            return Err(NeighbourError(format!(
                "{np} particles exceed the u32 index range"
            )));
        }
        for a in 0..D {
            if !periodic[a] {
                continue;
            }
            let len = hi[a] - lo[a];
            if !(lo[a].is_finite() && hi[a].is_finite() && len.is_finite() && len > 0.0) {
                return Err(NeighbourError(format!(
                    "periodic axis {a} needs finite lo < hi, got lo = {}, hi = {}",
                    lo[a], hi[a]
                )));
            }
            if cell_size > 0.5 * len {
                return Err(NeighbourError(format!(
                    "cell_size (search radius) {cell_size} exceeds half the period \
                     {len} of periodic axis {a}: the radius must be <= (hi - lo)/2"
                )));
            }
        }

        // Bounding box (and finiteness) of the positions.
        let mut mn = [f64::INFINITY; D];
        let mut mx = [f64::NEG_INFINITY; D];
        for (i, p) in positions.iter().enumerate() {
            for a in 0..D {
                let v = p[a];
                if !v.is_finite() {
                    return Err(NeighbourError(format!(
                        "position of particle {i} is not finite: {v} on axis {a}"
                    )));
                }
                mn[a] = mn[a].min(v);
                mx[a] = mx[a].max(v);
            }
        }

        // Grid geometry. Cells are made a hair wider than `cell_size` so that round-off in
        // the cell coordinate can never put two particles closer than the radius two cells
        // apart.
        let cap = (2 * np).max(64);
        let mut g = Grid::empty();
        g.periodic = periodic;
        g.cell_size = cell_size;
        let mut extent = [0.0; D];
        for a in 0..D {
            let (o, ext) = if periodic[a] {
                (lo[a], hi[a] - lo[a])
            } else if np == 0 {
                (0.0, 0.0)
            } else {
                (mn[a], mx[a] - mn[a])
            };
            if !ext.is_finite() {
                return Err(NeighbourError(format!(
                    "bounding box of the positions on axis {a} is too large ({ext})"
                )));
            }
            g.origin[a] = o;
            extent[a] = ext;
            if periodic[a] {
                g.period[a] = ext;
            }
            if ext > 0.0 {
                let raw = ext / cell_size;
                let margin = 1e-12 + 32.0 * f64::EPSILON * raw * (1.0 + o.abs() / ext);
                let m = (raw / (1.0 + margin)).floor();
                g.n[a] = if m >= 1.0 {
                    m.min(cap as f64) as usize
                } else {
                    1
                };
            }
        }
        // Cap the cell count: coarsen the axis with most cells, non-periodic ones first.
        while g.n.iter().fold(1u128, |p, &v| p * v as u128) > cap as u128 {
            let widest = |want_periodic: bool| {
                (0..D)
                    .filter(|&a| periodic[a] == want_periodic && g.n[a] > 1)
                    .max_by_key(|&a| g.n[a])
            };
            match widest(false).or_else(|| widest(true)) {
                Some(a) => g.n[a] = (g.n[a] * 3 / 4).max(1),
                None => break,
            }
        }
        for (a, &ext) in extent.iter().enumerate() {
            g.inv_w[a] = if ext > 0.0 { g.n[a] as f64 / ext } else { 0.0 };
            g.stride[a] = if a == 0 {
                1
            } else {
                g.stride[a - 1] * g.n[a - 1]
            };
        }
        let ncells = g.total_cells();

        // Counting sort.
        let starts = &mut self.cell_start;
        starts.clear();
        starts.resize(ncells + 1, 0);
        for p in positions {
            starts[g.locate(p).0] += 1;
        }
        let mut acc = 0u32;
        for s in &mut starts[..ncells] {
            let count = *s;
            *s = acc;
            acc += count;
        }
        starts[ncells] = acc;
        self.order.clear();
        self.order.resize(np, 0);
        self.pos.clear();
        self.pos.resize(np, Vector::zeros());
        for (i, p) in positions.iter().enumerate() {
            let (c, w) = g.locate(p);
            let k = starts[c] as usize;
            starts[c] += 1;
            self.order[k] = i as u32;
            self.pos[k] = w;
        }
        // Each start now holds the next cell's start: shift back by one.
        for c in (1..=ncells).rev() {
            starts[c] = starts[c - 1];
        }
        starts[0] = 0;
        self.grid = g;
        Ok(())
    }

    /// Call `f(j, dx, r2)` for every particle j (including i itself if `x` is particle i,
    /// with dx = 0) with r2 = |dx|² < radius², where dx = x − x_j through periodic
    /// boundaries (minimum image). Needs radius <= the rebuild's `cell_size`.
    ///
    /// This is where the seed's modified search (eq. 26) lives: on a periodic axis the
    /// neighbouring cells c−1, c+1 of an edge cell wrap to the opposite edge, and that cell
    /// is scanned with the query point shifted by the period, so dx is measured through
    /// the wall. Each (cell, shift) is visited at most once, so with fewer than 3 cells on
    /// an axis no pair is reported twice (at most one image lies within radius <= L/2).
    ///
    /// The visiting order depends only on the rebuild's input. `&self` only: safe to call
    /// from many threads at once.
    #[inline]
    pub fn for_each_neighbour<F: FnMut(usize, Vector<D>, f64)>(
        &self,
        x: &Vector<D>,
        radius: f64,
        mut f: F,
    ) {
        if self.pos.is_empty() {
            return;
        }
        let g = &self.grid;
        debug_assert!(
            radius <= g.cell_size,
            "query radius {radius} exceeds the cell size {}",
            g.cell_size
        );
        let rr = radius * radius;

        // Per axis >= 1: up to 3 (linear offset, shift) pairs. Axis 0: up to 3 runs of
        // contiguous cells with one shift each (one run unless the row wraps).
        let mut xq = *x;
        let mut cnt = [0usize; D];
        let mut off = [[0usize; 3]; D];
        let mut shift = [[0.0f64; 3]; D];
        let mut runs = [(0usize, 0usize, 0.0f64); 3];
        let mut nruns = 0;
        for a in 0..D {
            let (c, xa) = g.axis_cell(a, x[a]);
            xq[a] = xa;
            let n = g.n[a];
            let mut push = |cell: usize, s: f64| {
                if a == 0 {
                    if nruns > 0 && runs[nruns - 1].1 == cell && runs[nruns - 1].2 == s {
                        runs[nruns - 1].1 = cell + 1;
                    } else {
                        runs[nruns] = (cell, cell + 1, s);
                        nruns += 1;
                    }
                } else {
                    off[a][cnt[a]] = cell * g.stride[a];
                    shift[a][cnt[a]] = s;
                    cnt[a] += 1;
                }
            };
            if g.periodic[a] {
                let len = g.period[a];
                // u - 1 is the unwrapped cell (c - 1, c, c + 1); outside 0..n it wraps.
                for u in c..c + 3 {
                    if u == 0 {
                        push(n - 1, -len);
                    } else if u > n {
                        push(u - 1 - n, len);
                    } else {
                        push(u - 1, 0.0);
                    }
                }
            } else {
                for cell in c.saturating_sub(1)..=(c + 1).min(n - 1) {
                    push(cell, 0.0);
                }
            }
        }

        let starts = &self.cell_start[..];
        let mut idx = [0usize; D];
        loop {
            let mut base = 0;
            let mut xs = xq;
            for a in 1..D {
                base += off[a][idx[a]];
                xs[a] = xq[a] - shift[a][idx[a]];
            }
            for &(c0, c1, s) in &runs[..nruns] {
                let begin = starts[base + c0] as usize;
                let end = starts[base + c1] as usize;
                xs[0] = xq[0] - s;
                // Two passes per chunk: first collect the candidates inside
                // the radius without a branch (whether r² < radius² is
                // unpredictable, and a mispredicted branch per candidate
                // costs more than the test), then visit them.
                let pos = &self.pos[begin..end];
                let ord = &self.order[begin..end];
                for (pc, oc) in pos.chunks(CHUNK).zip(ord.chunks(CHUNK)) {
                    let mut inside = [0u8; CHUNK];
                    let mut count = 0;
                    for (k, p) in pc.iter().enumerate() {
                        inside[count] = k as u8;
                        count += ((xs - p).norm_squared() < rr) as usize;
                    }
                    for &k in &inside[..count] {
                        let d = xs - pc[k as usize];
                        f(oc[k as usize] as usize, d, d.norm_squared());
                    }
                }
            }
            // Next combination of cells on axes 1..D.
            let mut a = 1;
            loop {
                if a >= D {
                    return;
                }
                idx[a] += 1;
                if idx[a] < cnt[a] {
                    break;
                }
                idx[a] = 0;
                a += 1;
            }
        }
    }

    /// Particle indices sorted by cell (the counting-sort order), for reordering the
    /// particle arrays for cache locality.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Number of cells per axis (diagnostics).
    pub fn cell_counts(&self) -> [usize; D] {
        self.grid.n
    }
}

/// Reference O(N²) search with the same contract as [`CellList::for_each_neighbour`]:
/// indices j (ascending) with |x − x_j|² < radius², minimum image on periodic axes.
pub fn brute_force_neighbours<const D: usize>(
    positions: &[Vector<D>],
    x: &Vector<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    periodic: [bool; D],
    radius: f64,
) -> Vec<usize> {
    let rr = radius * radius;
    positions
        .iter()
        .enumerate()
        .filter(|(_, p)| min_image(x, p, lo, hi, periodic).norm_squared() < rr)
        .map(|(j, _)| j)
        .collect()
}

/// x − y, folded to the nearest image on periodic axes.
fn min_image<const D: usize>(
    x: &Vector<D>,
    y: &Vector<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    periodic: [bool; D],
) -> Vector<D> {
    let mut d = x - y;
    for a in 0..D {
        if periodic[a] {
            let len = hi[a] - lo[a];
            d[a] -= len * (d[a] / len).round();
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2, Vector3};

    type Found<const D: usize> = Vec<(usize, Vector<D>, f64)>;

    fn query<const D: usize>(cl: &CellList<D>, x: &Vector<D>, r: f64) -> Found<D> {
        let mut v = Vec::new();
        cl.for_each_neighbour(x, r, |j, d, r2| v.push((j, d, r2)));
        v
    }

    /// Every particle's neighbours equal the brute force (indices, no duplicates, dx).
    fn check_all<const D: usize>(
        pts: &[Vector<D>],
        lo: &Vector<D>,
        hi: &Vector<D>,
        per: [bool; D],
        r: f64,
        cs: f64,
    ) -> CellList<D> {
        let mut cl = CellList::new();
        cl.rebuild(pts, lo, hi, per, cs).unwrap();
        for x in pts {
            let mut got = query(&cl, x, r);
            got.sort_by_key(|e| e.0);
            let ids: Vec<usize> = got.iter().map(|e| e.0).collect();
            assert_eq!(ids, brute_force_neighbours(pts, x, lo, hi, per, r));
            for (j, d, r2) in got {
                let want = min_image(x, &pts[j], lo, hi, per);
                assert!((d - want).amax() < 1e-12, "dx {d} vs {want}");
                assert!((r2 - d.norm_squared()).abs() < 1e-12);
            }
        }
        cl
    }

    #[test]
    fn periodic_pair_straddling_boundary_1d() {
        let pts = [Vector1::new(0.02), Vector1::new(0.97), Vector1::new(0.5)];
        let (lo, hi) = (Vector1::new(0.0), Vector1::new(1.0));
        let mut cl = CellList::new();
        cl.rebuild(&pts, &lo, &hi, [true], 0.1).unwrap();
        let mut got = query(&cl, &pts[0], 0.1);
        got.sort_by_key(|e| e.0);
        assert_eq!(got.len(), 2);
        assert_eq!((got[0].0, got[0].1[0]), (0, 0.0));
        assert_eq!(got[1].0, 1);
        assert!((got[1].1[0] - 0.05).abs() < 1e-15);
        let got = query(&cl, &pts[1], 0.1);
        assert!(got
            .iter()
            .any(|e| e.0 == 0 && (e.1[0] + 0.05).abs() < 1e-15));
        // Not periodic: the pair is 0.95 apart.
        cl.rebuild(&pts, &lo, &hi, [false], 0.1).unwrap();
        assert_eq!(query(&cl, &pts[0], 0.1).len(), 1);
    }

    #[test]
    fn pair_just_over_radius_is_not_found() {
        let r = 0.1;
        let pts = [
            Vector1::new(0.5),
            Vector1::new(0.6 + 1e-9),
            Vector1::new(0.4 + 1e-9),
        ];
        let (lo, hi) = (Vector1::new(0.0), Vector1::new(1.0));
        for per in [[false], [true]] {
            let mut cl = CellList::new();
            cl.rebuild(&pts, &lo, &hi, per, r).unwrap();
            let mut ids: Vec<usize> = query(&cl, &pts[0], r).iter().map(|e| e.0).collect();
            ids.sort();
            assert_eq!(ids, vec![0, 2]);
        }
        // Through the boundary: separation 0.1 + 2e-9 vs 0.1 - 2e-9.
        let pts = [
            Vector1::new(0.05 + 1e-9),
            Vector1::new(0.95 - 1e-9),
            Vector1::new(0.95 + 3e-9),
        ];
        let mut cl = CellList::new();
        cl.rebuild(&pts, &lo, &hi, [true], r).unwrap();
        let mut ids: Vec<usize> = query(&cl, &pts[0], r).iter().map(|e| e.0).collect();
        ids.sort();
        assert_eq!(ids, vec![0, 2]);
    }

    #[test]
    fn corner_pair_2d_and_mixed_3d() {
        let pts = [
            Vector2::new(0.01, 0.01),
            Vector2::new(0.99, 0.98),
            Vector2::new(0.5, 0.5),
        ];
        let (lo, hi) = (Vector::zeros(), Vector::repeat(1.0));
        let cl = check_all(&pts, &lo, &hi, [true, true], 0.1, 0.1);
        let got = query(&cl, &pts[0], 0.1);
        let e = got.iter().find(|e| e.0 == 1).expect("corner pair found");
        assert!((e.1 - Vector2::new(0.02, 0.03)).amax() < 1e-15);
        // Only x periodic: the pair is 0.97 apart in y.
        let cl = check_all(&pts, &lo, &hi, [true, false], 0.1, 0.1);
        assert_eq!(query(&cl, &pts[0], 0.1).len(), 1);

        let pts = [
            Vector3::new(0.3, 1.98, -0.5),
            Vector3::new(0.33, 0.01, -0.45),
            Vector3::new(0.33, 0.01, 3.0),
        ];
        let (lo, hi) = (Vector::zeros(), Vector3::new(1.0, 2.0, 1.0));
        let cl = check_all(&pts, &lo, &hi, [false, true, false], 0.2, 0.25);
        let got = query(&cl, &pts[0], 0.2);
        let e = got.iter().find(|e| e.0 == 1).expect("pair through y found");
        assert!((e.1 - Vector3::new(-0.03, -0.03, -0.05)).amax() < 1e-14);
        assert!(!got.iter().any(|e| e.0 == 2));
    }

    #[test]
    fn few_cells_on_periodic_axis_no_duplicates() {
        // cell_size 0.5 of L = 1 gives one cell per axis, 0.4 gives two.
        let mut pts = Vec::new();
        for i in 0..7 {
            for k in 0..5 {
                pts.push(Vector2::new(0.13 * i as f64 + 0.01, 0.19 * k as f64 + 0.03));
            }
        }
        let (lo, hi) = (Vector::zeros(), Vector::repeat(1.0));
        for (r, cs) in [
            (0.5, 0.5),
            (0.45, 0.5),
            (0.4, 0.4),
            (0.3, 0.45),
            (0.3, 0.34),
        ] {
            for per in [[true, true], [true, false], [false, true]] {
                let cl = check_all(&pts, &lo, &hi, per, r, cs);
                for (p, n) in per.iter().zip(cl.cell_counts()) {
                    assert!(!p || n < 3);
                }
                for x in &pts {
                    let mut ids: Vec<usize> = query(&cl, x, r).iter().map(|e| e.0).collect();
                    let n = ids.len();
                    ids.sort();
                    ids.dedup();
                    assert_eq!(ids.len(), n, "duplicate pair");
                }
            }
        }
        let pts1: Vec<Vector<1>> = (0..9).map(|i| Vector1::new(0.11 * i as f64)).collect();
        let cl = check_all(
            &pts1,
            &Vector1::new(0.0),
            &Vector1::new(1.0),
            [true],
            0.5,
            0.5,
        );
        assert_eq!(cl.cell_counts(), [1]);
        check_all(
            &pts1,
            &Vector1::new(0.0),
            &Vector1::new(1.0),
            [true],
            0.4,
            0.4,
        );
    }

    #[test]
    fn positions_far_outside_nonperiodic_box() {
        let mut pts = Vec::new();
        for i in 0..40 {
            let t = i as f64;
            pts.push(Vector2::new(-1e3 + 0.07 * t, 0.3 + 0.05 * (t * 0.7).sin()));
            pts.push(Vector2::new(5e4 + 0.05 * t, 0.8 + 0.1 * (t * 1.3).cos()));
        }
        let (lo, hi) = (Vector::zeros(), Vector::repeat(1.0));
        // y periodic in [0, 1), x non-periodic with a huge bounding box.
        let cl = check_all(&pts, &lo, &hi, [false, true], 0.2, 0.2);
        let n = cl.cell_counts();
        assert!(n[0] * n[1] <= (2 * pts.len()).max(64));
        check_all(&pts, &lo, &hi, [false, false], 0.2, 0.3);
        let pts3: Vec<Vector<3>> = (0..30)
            .map(|i| {
                let t = i as f64;
                Vector3::new(1e6 * (t * 0.37).sin(), 0.01 * t, -1e5 + 0.02 * t)
            })
            .collect();
        let cl = check_all(
            &pts3,
            &Vector::zeros(),
            &Vector::repeat(1.0),
            [false; 3],
            0.05,
            0.05,
        );
        assert!(cl.cell_counts().iter().product::<usize>() <= 64);
    }

    #[test]
    fn wraps_points_on_or_past_the_periodic_edges() {
        let (lo, hi) = (Vector1::new(-1.0), Vector1::new(1.0));
        let pts = [
            Vector1::new(1.0),
            Vector1::new(-1.0 - 1e-15),
            Vector1::new(-0.95),
            Vector1::new(0.97),
            Vector1::new(2.9), // a whole period outside: wrapped too
        ];
        check_all(&pts, &lo, &hi, [true], 0.2, 0.3);
    }

    #[test]
    fn order_is_a_permutation_sorted_by_cell() {
        let pts: Vec<Vector<2>> = (0..200)
            .map(|i| {
                let t = i as f64;
                Vector2::new((t * 0.618).fract(), (t * 0.414).fract() * 2.0)
            })
            .collect();
        let (lo, hi) = (Vector::zeros(), Vector2::new(1.0, 2.0));
        let mut cl = CellList::new();
        cl.rebuild(&pts, &lo, &hi, [true, false], 0.1).unwrap();
        let mut seen = vec![false; pts.len()];
        let mut last = 0;
        for &i in cl.order() {
            assert!(!seen[i as usize]);
            seen[i as usize] = true;
            let c = cl.grid.locate(&pts[i as usize]).0;
            assert!(c >= last);
            last = c;
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn rebuild_reuses_buffers_when_warm() {
        let pts: Vec<Vector<2>> = (0..500)
            .map(|i| Vector2::new((i as f64 * 0.618).fract(), (i as f64 * 0.414).fract()))
            .collect();
        let (lo, hi) = (Vector::zeros(), Vector::repeat(1.0));
        let mut cl = CellList::new();
        cl.rebuild(&pts, &lo, &hi, [true, true], 0.05).unwrap();
        let ptrs = (cl.cell_start.as_ptr(), cl.order.as_ptr(), cl.pos.as_ptr());
        let moved: Vec<Vector<2>> = pts.iter().map(|p| p.map(|v| (v + 0.3).fract())).collect();
        cl.rebuild(&moved, &lo, &hi, [true, true], 0.05).unwrap();
        cl.rebuild(&pts[..300], &lo, &hi, [true, true], 0.05)
            .unwrap();
        assert_eq!(
            ptrs,
            (cl.cell_start.as_ptr(), cl.order.as_ptr(), cl.pos.as_ptr())
        );
    }

    #[test]
    fn shareable_across_threads() {
        fn assert_sync_send<T: Sync + Send>() {}
        assert_sync_send::<CellList<1>>();
        assert_sync_send::<CellList<2>>();
        assert_sync_send::<CellList<3>>();
    }

    #[test]
    fn rejects_bad_input() {
        let pts = [Vector2::new(0.1, 0.2)];
        let (lo, hi) = (Vector::zeros(), Vector2::new(1.0, 4.0));
        let mut cl = CellList::new();
        let e = cl.rebuild(&pts, &lo, &hi, [true, false], 0.6).unwrap_err();
        assert!(e.to_string().contains("half the period"), "{e}");
        assert!(cl.rebuild(&pts, &lo, &hi, [false, true], 0.6).is_ok());
        assert!(cl.rebuild(&pts, &lo, &hi, [true, true], 0.0).is_err());
        assert!(cl.rebuild(&pts, &lo, &hi, [true, true], f64::NAN).is_err());
        assert!(cl.rebuild(&pts, &hi, &lo, [true, false], 0.1).is_err());
        let bad = [Vector2::new(f64::NAN, 0.0)];
        assert!(cl.rebuild(&bad, &lo, &hi, [false, false], 0.1).is_err());
        // Empty sets and unbuilt lists find nothing.
        assert!(query(&CellList::<2>::new(), &pts[0], 0.1).is_empty());
        cl.rebuild(&[], &lo, &hi, [false, true], 0.1).unwrap();
        assert!(query(&cl, &pts[0], 0.1).is_empty());
    }
}
