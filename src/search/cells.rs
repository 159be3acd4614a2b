//! O(N) cell-list (linked-cell) neighbour search in 1, 2 and 3 dimensions.
//!
//! The list is rebuilt every step by a counting sort of the particles into cells of a
//! given edge, and keeps a copy of the positions sorted by cell, so a query scans the
//! cells around the query point through contiguous memory. The cells may be smaller than
//! the query radius: a query of radius r visits, per axis, every cell that overlaps
//! [x − r, x + r], i.e. 2k + 1 cells with k = ⌈r / edge⌉ (fewer at non-periodic edges).
//! Cells of r/2 (a 5^D stencil) test fewer candidates than cells of r (3^D): in 2D the
//! scanned area drops from about 9r² towards 6.25r², for πr² of neighbours.
//!
//! Periodic axes implement the seed paper's *modified search across the boundary*
//! (its eq. 26, `|x_i − x_wall| + |x_j − x_wall| < 2h`): particles near one wall also
//! see the cells at the opposite wall, with the separation measured through the boundary.
//! This lives in [`CellList::for_each_neighbour`]: the stencil runs past the edge of the
//! grid by up to k cells, each such cell wraps to the opposite side, and it is scanned
//! with the query point shifted by ∓L — no ghost particles are created.

use super::Geometry;
use crate::math::Vector;
use std::fmt;

/// Candidates tested per batch in the query loop.
const CHUNK: usize = 64;

/// Largest stencil half-width k = ⌈radius / edge⌉ per axis served from fixed-size stack
/// arrays. A query whose cell range spans more than `SPAN` cells on some axis takes a
/// slower path that walks the same cells, in the same order, without the arrays.
const K_MAX: usize = 4;

/// Cells per axis the fixed arrays of a query hold.
const SPAN: usize = 2 * K_MAX + 1;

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
    /// Absolute round-off allowance added to the query radius when choosing cells: covers
    /// the rounding of cell coordinates, of wrapped positions and of the distance test.
    slack: [f64; D],
    /// The smallest cell edge over the axes (see [`CellList::cell_size`]).
    edge: f64,
}

/// The cells a query visits on one axis: `len` consecutive unwrapped cells starting at
/// grid cell `first` of image `image` (the cell u = first + image·n is scanned with the
/// query shifted by image·period). Non-periodic axes always have image 0 and stay on
/// the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
struct AxisSpan {
    first: usize,
    image: i64,
    len: usize,
}

/// Image selection for a query whose stencil is wider than the grid on some periodic
/// axis (more than n cells), so that a cell is scanned under two images: there a
/// candidate is taken only under its nearest image round((x − x_j)/L). That number is
/// computed the same way whatever image is being scanned, so exactly one scan can accept
/// the candidate, whatever the rounding of the two separations.
#[derive(Debug, Clone, Copy)]
struct Wrap<const D: usize> {
    /// Some axis needs the selection (otherwise the plain radius test suffices).
    any: bool,
    /// 1/L on the axes that need it, 0 elsewhere.
    inv_period: [f64; D],
    xq: Vector<D>,
}

impl<const D: usize> Wrap<D> {
    #[inline(always)]
    fn new(g: &Grid<D>, xq: &Vector<D>, span: &[AxisSpan; D]) -> Self {
        let mut w = Wrap {
            any: false,
            inv_period: [0.0; D],
            xq: *xq,
        };
        for a in 0..D {
            if g.periodic[a] && span[a].len > g.n[a] {
                w.any = true;
                w.inv_period[a] = 1.0 / g.period[a];
            }
        }
        w
    }

    /// Whether image `img` is the nearest image of `p` on every axis that needs it.
    #[inline(always)]
    fn nearest(&self, p: &Vector<D>, img: &[f64; D]) -> bool {
        let mut ok = true;
        for a in 0..D {
            if self.inv_period[a] != 0.0 {
                ok &= ((self.xq[a] - p[a]) * self.inv_period[a]).round() == img[a];
            }
        }
        ok
    }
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
            slack: [0.0; D],
            edge: 0.0,
        }
    }

    /// Cell coordinate of `xa` on axis `a`, and `xa` wrapped by whole periods so that it
    /// lies in that cell (periodic axes; unchanged elsewhere). Off-grid points on
    /// non-periodic axes are clamped to the edge cell. Rebuild and query both use this, so
    /// a particle and a query at the same point agree bit for bit.
    #[inline(always)]
    fn axis_cell(&self, a: usize, xa: f64) -> (usize, f64) {
        let n = self.n[a];
        let t = cell_floor((xa - self.origin[a]) * self.inv_w[a]);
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

    /// The wrapped query coordinate on axis `a` and the cells within `radius` of it: the
    /// unwrapped cells ⌊(x − r − origin)/w⌋ ..= ⌊(x + r − origin)/w⌋, with r widened by
    /// the round-off slack. Non-periodic axes clip the range to the grid (keeping at
    /// least the nearest edge cell); periodic axes keep the unwrapped range, at most
    /// n + 2 cells — all that a radius <= period/2 can reach — so every (cell, image)
    /// appears once.
    #[inline(always)]
    fn axis_span(&self, a: usize, xa: f64, radius: f64) -> (f64, AxisSpan) {
        let n = self.n[a];
        let (_, xw) = self.axis_cell(a, xa);
        let reach = radius + self.slack[a] + 64.0 * f64::EPSILON * (xa.abs() + radius);
        let t0 = cell_floor((xw - reach - self.origin[a]) * self.inv_w[a]);
        let t1 = cell_floor((xw + reach - self.origin[a]) * self.inv_w[a]);
        let span = if self.periodic[a] {
            let (u0, u1) = (t0 as i64, t1 as i64); // saturating; NaN -> 0
            let ni = n as i64;
            let len = u1.saturating_sub(u0).saturating_add(1).clamp(1, ni + 2) as usize;
            let (first, image) = if (0..ni).contains(&u0) {
                (u0 as usize, 0)
            } else {
                (u0.rem_euclid(ni) as usize, u0.div_euclid(ni))
            };
            AxisSpan { first, image, len }
        } else {
            // `as usize` saturates and maps NaN to 0, so the span stays in the grid.
            let last = (n - 1) as f64;
            let c0 = t0.max(0.0).min(last) as usize;
            let c1 = (t1.max(0.0).min(last) as usize).max(c0);
            AxisSpan {
                first: c0,
                image: 0,
                len: c1 - c0 + 1,
            }
        };
        (xw, span)
    }

    fn total_cells(&self) -> usize {
        self.n.iter().product()
    }
}

/// ⌊t⌋ for the cell coordinates, without the call to libm's `floor` that
/// the baseline x86-64 target makes of `f64::floor` (2–3 % of a 1D run).
/// Equal to `t.floor()` for |t| < 2⁶³; beyond, and for NaN, it saturates
/// like the `as` casts that follow it (NaN gives 0), so every caller picks
/// the same cell as with `floor`.
#[inline(always)]
fn cell_floor(t: f64) -> f64 {
    let truncated = t as i64 as f64;
    truncated - (truncated > t) as i64 as f64
}

/// Cell list with cells of a fixed edge (at least the `cell_size` given to the rebuild).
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
    /// [lo, hi]).
    ///
    /// `cell_size` is the cell edge: cells are at least that wide (a hair wider, against
    /// round-off, and wider still under the cell-count cap; [`Self::cell_size`] reports the
    /// edge used). It may be smaller than the radii later passed to the queries — a query
    /// of radius r visits about (2⌈r / edge⌉ + 1)^D cells — or larger. On periodic axes it
    /// must be <= (hi − lo)/2 (an error otherwise), and so must every query radius.
    ///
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
                    "cell_size {cell_size} exceeds half the period {len} of periodic \
                     axis {a}: it must be <= (hi - lo)/2"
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

        // Grid geometry. Cells are made a hair wider than `cell_size`, so that a grid built
        // for cells of exactly the radius keeps its 3-cell stencil despite round-off.
        let cap = (2 * np).max(64);
        let mut g = Grid::empty();
        g.periodic = periodic;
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
            let far = if np == 0 {
                0.0
            } else {
                mn[a].abs().max(mx[a].abs())
            };
            g.slack[a] = 64.0 * f64::EPSILON * (o.abs() + ext + far);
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
        g.edge = f64::INFINITY;
        for (a, &ext) in extent.iter().enumerate() {
            g.inv_w[a] = if ext > 0.0 { g.n[a] as f64 / ext } else { 0.0 };
            // Only a single cell can be narrower than `cell_size` (all positions fit in
            // it): such an axis counts as `cell_size`.
            g.edge = g.edge.min((ext / g.n[a] as f64).max(cell_size));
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

    /// The list's buffers, each to grow to room for `rows` positions (and
    /// the cells of the cap), into `r`.
    pub fn buffers<'a>(&'a mut self, rows: usize, r: &mut crate::memory::Reservation<'a>) {
        r.add(&mut self.cell_start, (2 * rows).max(64) + 1);
        r.add(&mut self.order, rows);
        r.add(&mut self.pos, rows);
    }

    /// Call `f(j, dx, r2)` for every particle j (including i itself if `x` is particle i,
    /// with dx = 0) with r2 = |dx|² < radius², where dx = x − x_j through periodic
    /// boundaries (minimum image). Any radius works on non-periodic axes; on periodic
    /// axes it must be <= (hi − lo)/2 (checked by a `debug_assert`).
    ///
    /// Per axis the query visits the cells overlapping [x − radius, x + radius]: 2k + 1
    /// cells with k = ⌈radius / edge⌉, clipped at non-periodic edges. Up to k = 4
    /// (`K_MAX`) the stencil lives in fixed-size stack arrays; wider queries walk the same
    /// cells in the same order without them. Nothing is allocated either way.
    ///
    /// This is where the seed's modified search (eq. 26) lives: on a periodic axis the
    /// stencil of a cell near the wall runs up to k cells past it; those cells wrap to the
    /// opposite wall and are scanned with the query point shifted by the period, so dx is
    /// measured through the wall. Each (cell, shift) is visited at most once. With few
    /// cells on a periodic axis the stencil can be wider than the whole row (2k + 1 > n),
    /// and then a cell is visited under two shifts; on such an axis a particle is taken
    /// only through its nearest image, round((x − x_j)/L), which does not depend on the
    /// shift, so no pair is reported twice even when the radius is L/2 and rounding
    /// puts both images inside it.
    ///
    /// The visiting order depends only on the rebuild's input and the query. `&self`
    /// only: safe to call from many threads at once.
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
            (0..D).all(|a| !g.periodic[a] || radius <= 0.5 * g.period[a]),
            "query radius {radius} exceeds half the period {:?} of a periodic axis",
            g.period
        );
        let rr = radius * radius;
        let (xq, span) = self.spans(x, radius);
        let wrap = Wrap::new(g, &xq, &span);
        if span.iter().any(|s| s.len > SPAN) {
            self.visit_wide(&xq, &span, rr, &wrap, &mut f);
            return;
        }

        // Axes >= 1: up to SPAN (linear offset, image) pairs. Axis 0: runs of contiguous
        // cells with one image each (one run unless the row wraps).
        let mut cnt = [0usize; D];
        let mut off = [[0usize; SPAN]; D];
        let mut image = [[0.0f64; SPAN]; D];
        for a in 1..D {
            let AxisSpan {
                mut first,
                image: mut m,
                len,
            } = span[a];
            for e in 0..len {
                off[a][e] = first * g.stride[a];
                image[a][e] = m as f64;
                first += 1;
                if first == g.n[a] {
                    first = 0;
                    m += 1;
                }
            }
            cnt[a] = len;
        }
        let mut runs = [(0usize, 0usize, 0.0f64); SPAN];
        let mut nruns = 0;
        {
            let AxisSpan {
                mut first,
                image: mut m,
                mut len,
            } = span[0];
            while len > 0 {
                let take = len.min(g.n[0] - first);
                runs[nruns] = (first, first + take, m as f64);
                nruns += 1;
                len -= take;
                first = 0;
                m += 1;
            }
        }

        let starts = &self.cell_start[..];
        let mut idx = [0usize; D];
        let mut img = [0.0; D];
        loop {
            let mut base = 0;
            let mut xs = xq;
            for a in 1..D {
                base += off[a][idx[a]];
                img[a] = image[a][idx[a]];
                xs[a] = xq[a] - img[a] * g.period[a];
            }
            for &(c0, c1, m) in &runs[..nruns] {
                img[0] = m;
                xs[0] = xq[0] - m * g.period[0];
                let begin = starts[base + c0] as usize;
                let end = starts[base + c1] as usize;
                self.scan(begin, end, &xs, rr, &wrap, &img, &mut f);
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

    /// The wrapped query point and its cell range on every axis.
    #[inline(always)]
    fn spans(&self, x: &Vector<D>, radius: f64) -> (Vector<D>, [AxisSpan; D]) {
        let mut xq = *x;
        let mut span = [AxisSpan {
            first: 0,
            image: 0,
            len: 1,
        }; D];
        for a in 0..D {
            (xq[a], span[a]) = self.grid.axis_span(a, x[a], radius);
        }
        (xq, span)
    }

    /// The query loop for stencils wider than the fixed arrays: the same cells in the
    /// same order as the fast path (see [`Self::walk`]).
    #[inline(never)]
    fn visit_wide<F: FnMut(usize, Vector<D>, f64)>(
        &self,
        xq: &Vector<D>,
        span: &[AxisSpan; D],
        rr: f64,
        wrap: &Wrap<D>,
        f: &mut F,
    ) {
        self.walk(xq, span, |begin, end, xs, img| {
            self.scan(begin, end, xs, rr, wrap, img, f)
        });
    }

    /// Call `run(begin, end, xs, img)` for every run of contiguous cells of the query
    /// (slice `begin..end` of the sorted particles, query point shifted to `xs` by image
    /// `img`), in the fast path's order, with the cell and image of every axis advanced
    /// in place instead of read from a table (any stencil width).
    #[inline(always)]
    fn walk<R: FnMut(usize, usize, &Vector<D>, &[f64; D])>(
        &self,
        xq: &Vector<D>,
        span: &[AxisSpan; D],
        mut run: R,
    ) {
        let g = &self.grid;
        let starts = &self.cell_start[..];
        // Per axis >= 1: current grid cell, image and position in the span.
        let mut cur = [(0usize, 0i64, 0usize); D];
        for a in 1..D {
            cur[a] = (span[a].first, span[a].image, 0);
        }
        let mut img = [0.0; D];
        loop {
            let mut base = 0;
            let mut xs = *xq;
            for a in 1..D {
                base += cur[a].0 * g.stride[a];
                img[a] = cur[a].1 as f64;
                xs[a] = xq[a] - img[a] * g.period[a];
            }
            let AxisSpan {
                mut first,
                image: mut m,
                mut len,
            } = span[0];
            while len > 0 {
                let take = len.min(g.n[0] - first);
                img[0] = m as f64;
                xs[0] = xq[0] - img[0] * g.period[0];
                let begin = starts[base + first] as usize;
                let end = starts[base + first + take] as usize;
                run(begin, end, &xs, &img);
                len -= take;
                first = 0;
                m += 1;
            }
            let mut a = 1;
            loop {
                if a >= D {
                    return;
                }
                let c = &mut cur[a];
                c.2 += 1;
                if c.2 < span[a].len {
                    c.0 += 1;
                    if c.0 == g.n[a] {
                        c.0 = 0;
                        c.1 += 1;
                    }
                    break;
                }
                *c = (span[a].first, span[a].image, 0);
                a += 1;
            }
        }
    }

    /// The number of particles in the cells a query of `radius` at `x` visits: the
    /// candidates it tests (diagnostics).
    pub fn candidates(&self, x: &Vector<D>, radius: f64) -> usize {
        if self.pos.is_empty() {
            return 0;
        }
        let (xq, span) = self.spans(x, radius);
        let mut total = 0;
        self.walk(&xq, &span, |begin, end, _, _| total += end - begin);
        total
    }

    /// Whether a query of `radius` at `x` visits cells through a periodic boundary
    /// (some of its candidates are then seen under a shifted image). A query of a
    /// smaller radius at `x` does so only if this one does.
    pub fn wraps(&self, x: &Vector<D>, radius: f64) -> bool {
        let g = &self.grid;
        (0..D).any(|a| {
            g.periodic[a] && {
                let (_, s) = g.axis_span(a, x[a], radius);
                s.image != 0 || s.first + s.len > g.n[a]
            }
        })
    }

    /// Report the particles `begin..end` (in cell order) within the radius of `xs` (the
    /// query shifted by image `img` per axis).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn scan<F: FnMut(usize, Vector<D>, f64)>(
        &self,
        begin: usize,
        end: usize,
        xs: &Vector<D>,
        rr: f64,
        wrap: &Wrap<D>,
        img: &[f64; D],
        f: &mut F,
    ) {
        // Two passes per chunk: first collect the candidates inside the radius without a
        // branch (whether r² < radius² is unpredictable, and a mispredicted branch per
        // candidate costs more than the test), then visit them.
        let pos = &self.pos[begin..end];
        let ord = &self.order[begin..end];
        for (pc, oc) in pos.chunks(CHUNK).zip(ord.chunks(CHUNK)) {
            let mut inside = [0u8; CHUNK];
            let mut count = 0;
            if wrap.any {
                for (k, p) in pc.iter().enumerate() {
                    inside[count] = k as u8;
                    count += (((xs - p).norm_squared() < rr) & wrap.nearest(p, img)) as usize;
                }
            } else {
                for (k, p) in pc.iter().enumerate() {
                    inside[count] = k as u8;
                    count += ((xs - p).norm_squared() < rr) as usize;
                }
            }
            for &k in &inside[..count] {
                let d = xs - pc[k as usize];
                f(oc[k as usize] as usize, d, d.norm_squared());
            }
        }
    }

    /// The cell edge in use: the smallest over the axes of extent / cells. Each axis's
    /// edge is at least the rebuild's `cell_size` — a hair more against round-off, more
    /// where the cell-count cap enlarged the cells; an axis whose positions all fit in one
    /// cell counts as `cell_size`. 0 before the first rebuild.
    pub fn cell_size(&self) -> f64 {
        self.grid.edge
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
    let geometry = Geometry::new(lo, hi, periodic);
    positions
        .iter()
        .enumerate()
        .filter(|(_, p)| geometry.minimum_image(x, p).norm_squared() < rr)
        .map(|(j, _)| j)
        .collect()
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

    #[test]
    fn cell_floor_is_floor_where_cells_are_counted() {
        let mut values = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 - f64::EPSILON,
            -1.0 + f64::EPSILON,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            4.5e15,
            -4.5e15,
            9.0e18,
            -9.0e18,
        ];
        let mut x = 0.123_456_789f64;
        for _ in 0..10_000 {
            x = (x * 7919.0 + 0.5).fract();
            values.push((x - 0.5) * 1e4);
        }
        for t in values {
            assert_eq!(cell_floor(t), t.floor(), "t = {t}");
        }
        // Saturated and NaN inputs land where the casts after `floor` put them.
        assert_eq!(cell_floor(f64::NAN) as usize, f64::NAN.floor() as usize);
        assert_eq!(cell_floor(1e300) as i64, 1e300f64.floor() as i64);
        assert_eq!(cell_floor(-1e300) as i64, (-1e300f64).floor() as i64);
        assert!(cell_floor(f64::INFINITY) >= 1e18 && cell_floor(f64::NEG_INFINITY) <= -1e18);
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
                let want = Geometry::new(lo, hi, per).minimum_image(x, &pts[j]);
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

    /// Deterministic pseudo-random points in the box [lo, lo + len).
    fn scatter<const D: usize>(n: usize, lo: f64, len: f64, seed: u64) -> Vec<Vector<D>> {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| Vector::<D>::from_fn(|_, _| lo + len * next()))
            .collect()
    }

    fn masks<const D: usize>() -> impl Iterator<Item = [bool; D]> {
        (0..1u32 << D).map(|m| std::array::from_fn(|a| m & (1 << a) != 0))
    }

    #[test]
    fn cell_size_reports_the_edge_used() {
        assert_eq!(CellList::<2>::new().cell_size(), 0.0);
        let pts = scatter::<2>(400, 0.0, 1.0, 1);
        let (lo, hi) = (Vector::zeros(), Vector2::new(1.0, 2.0));
        let mut cl = CellList::new();
        // 1/0.1 = 10 cells would leave no room for round-off: 9 cells of 1/9.
        cl.rebuild(&pts, &lo, &hi, [true, true], 0.1).unwrap();
        assert_eq!(cl.cell_counts(), [9, 19]);
        assert_eq!(cl.cell_size(), 2.0 / 19.0); // the smaller of 1/9 and 2/19
        cl.rebuild(&pts, &lo, &hi, [true, true], 0.13).unwrap();
        assert_eq!(cl.cell_counts(), [7, 15]);
        assert_eq!(cl.cell_size(), 2.0 / 15.0);
        // The cell-count cap (max(2N, 64) = 800) enlarges the cells.
        cl.rebuild(&pts, &lo, &hi, [true, true], 0.01).unwrap();
        let n = cl.cell_counts();
        assert!(n[0] * n[1] <= 800);
        assert_eq!(cl.cell_size(), (1.0 / n[0] as f64).min(2.0 / n[1] as f64));
        assert!(cl.cell_size() > 0.03);
        // No extent at all: one cell, the requested size.
        cl.rebuild(&[Vector2::new(0.3, 0.3)], &lo, &hi, [false; 2], 0.2)
            .unwrap();
        assert_eq!((cl.cell_counts(), cl.cell_size()), ([1, 1], 0.2));
    }

    #[test]
    fn stencils_of_two_and_three_cells_per_side() {
        for (per_side, ratio) in [(2usize, 0.5), (3, 1.0 / 3.0)] {
            let r = 0.12;
            let (lo, hi) = (Vector::zeros(), Vector::repeat(1.0));
            let pts2 = scatter::<2>(700, 0.0, 1.0, 2);
            let pts3 = scatter::<3>(1500, 0.0, 1.0, 3);
            for per in masks::<2>() {
                let cl = check_all(&pts2, &lo, &hi, per, r, r * ratio);
                let w = cl.cell_size();
                assert!(w >= r * ratio && (r / w).ceil() as usize == per_side);
                // Radii smaller and larger than the cells, from one list.
                for rq in [0.3 * w, w, 1.7 * w, 0.49] {
                    check_all(&pts2, &lo, &hi, per, rq, r * ratio);
                }
                // A query at a cell centre visits 2k + 1 cells per axis.
                let c = Vector2::new(5.5 * w, 4.5 * w);
                let (_, span) = cl.spans(&c, r);
                assert!(span.iter().all(|s| s.len == 2 * per_side + 1), "{span:?}");
                // Near a non-periodic wall the stencil is clipped, on a periodic one
                // it runs k cells past the wall.
                let (_, span) = cl.spans(&Vector2::new(0.5 * w, 0.5), r);
                let want = if per[0] {
                    AxisSpan {
                        first: cl.cell_counts()[0] - per_side,
                        image: -1,
                        len: 2 * per_side + 1,
                    }
                } else {
                    AxisSpan {
                        first: 0,
                        image: 0,
                        len: per_side + 1,
                    }
                };
                assert_eq!(span[0], want);
            }
            for per in masks::<3>() {
                check_all(
                    &pts3,
                    &Vector::zeros(),
                    &Vector::repeat(1.0),
                    per,
                    r,
                    r * ratio,
                );
            }
        }
    }

    #[test]
    fn stencils_beyond_the_fixed_arrays_take_the_wide_path() {
        let (lo, hi) = (Vector::zeros(), Vector::repeat(1.0));
        let pts2 = scatter::<2>(900, 0.0, 1.0, 4);
        let pts3 = scatter::<3>(1200, 0.0, 1.0, 5);
        let pts1 = scatter::<1>(300, 0.0, 1.0, 6);
        for (r, cs) in [(0.3, 0.03), (0.45, 0.04), (0.5, 0.05), (0.2, 0.035)] {
            for per in masks::<2>() {
                let cl = check_all(&pts2, &lo, &hi, per, r, cs);
                let (_, span) = cl.spans(&Vector2::new(0.5, 0.5), r);
                assert!(span.iter().any(|s| s.len > SPAN), "{span:?}");
            }
            for per in masks::<3>() {
                check_all(&pts3, &Vector::zeros(), &Vector::repeat(1.0), per, r, cs);
            }
            for per in masks::<1>() {
                check_all(&pts1, &Vector1::new(0.0), &Vector1::new(1.0), per, r, cs);
            }
        }
        // Off-grid queries on non-periodic axes, with radii reaching into the grid.
        let cl = check_all(&pts2, &lo, &hi, [false, true], 0.4, 0.02);
        let far = Vector2::new(1.3, 0.1);
        let mut got: Vec<usize> = query(&cl, &far, 0.4).iter().map(|e| e.0).collect();
        got.sort();
        assert!(!got.is_empty());
        assert_eq!(
            got,
            brute_force_neighbours(&pts2, &far, &lo, &hi, [false, true], 0.4)
        );
    }

    #[test]
    fn wide_path_visits_in_the_same_order_as_the_fixed_arrays() {
        let (lo, hi) = (Vector::zeros(), Vector::repeat(1.0));
        let pts = scatter::<3>(2000, 0.0, 1.0, 7);
        let mut cl = CellList::new();
        for per in masks::<3>() {
            cl.rebuild(&pts, &lo, &hi, per, 0.05).unwrap();
            for (i, x) in pts.iter().enumerate().step_by(37) {
                let r = [0.04, 0.09, 0.14, 0.19][i % 4];
                let fast = query(&cl, x, r);
                let (xq, span) = cl.spans(x, r);
                assert!(span.iter().all(|s| s.len <= SPAN));
                let wrap = Wrap::new(&cl.grid, &xq, &span);
                let mut wide = Vec::new();
                let mut push = |j, d, r2| wide.push((j, d, r2));
                cl.visit_wide(&xq, &span, r * r, &wrap, &mut push);
                assert_eq!(fast, wide);
            }
        }
    }

    #[test]
    fn stencil_wider_than_a_tiny_periodic_grid() {
        // Few cells on a periodic axis but a radius of up to half the period: the stencil
        // covers more than the whole row (2k + 1 > n), so some cells are visited under
        // two images. Each particle must still come once, through its nearest image.
        let (lo, hi) = (Vector2::new(-0.5, 0.0), Vector2::new(0.5, 3.0));
        let pts = scatter::<2>(300, -0.5, 1.0, 8)
            .into_iter()
            .map(|p| Vector2::new(p[0], 3.0 * (p[1] + 0.5)))
            .collect::<Vec<_>>();
        let mut exercised = 0;
        for cs in [0.5, 0.4, 0.3, 0.2, 0.12, 0.1, 0.07] {
            for r in [0.5, 0.45, 0.3, 0.26] {
                for per in [[true, false], [true, true]] {
                    let cl = check_all(&pts, &lo, &hi, per, r, cs);
                    let n = cl.cell_counts()[0];
                    // Only where the 2r-wide range can overlap more than n cells.
                    if ((2.0 * r * n as f64).ceil() as usize) < n {
                        continue;
                    }
                    exercised += 1;
                    let mut wider = false;
                    for x in &pts {
                        let (_, span) = cl.spans(x, r);
                        assert!(span[0].len <= n + 2);
                        wider |= span[0].len > n;
                    }
                    assert!(wider, "cs {cs}, r {r}: no stencil wider than {n} cells");
                }
            }
        }
        assert!(exercised >= 20, "{exercised}");
        let pts1 = scatter::<1>(50, 0.0, 1.0, 9);
        let (lo1, hi1) = (Vector1::new(0.0), Vector1::new(1.0));
        for cs in [0.5, 0.34, 0.25, 0.2, 0.15] {
            check_all(&pts1, &lo1, &hi1, [true], 0.5, cs);
            check_all(&pts1, &lo1, &hi1, [true], 0.41, cs);
        }
    }

    #[test]
    fn half_period_radius_never_reports_a_pair_twice() {
        // Lattice points exactly L/2 apart and radius L/2: whether such a pair is inside
        // is decided by rounding, and both images of it can round to inside. Only the
        // nearest image may be reported, once.
        let mut ambiguous = 0;
        for t in 0..400 {
            let lo = Vector1::new(-3.0 + 0.0031 * t as f64);
            let hi = Vector1::new(lo[0] + 0.37 + 0.0137 * t as f64);
            let len = hi[0] - lo[0];
            let pts: Vec<Vector<1>> = (0..16)
                .map(|k| Vector1::new(lo[0] + len * k as f64 / 16.0))
                .collect();
            for cs in [0.5 * len, 0.26 * len, 0.11 * len] {
                let mut cl = CellList::new();
                cl.rebuild(&pts, &lo, &hi, [true], cs).unwrap();
                for x in &pts {
                    let r = 0.5 * len;
                    let mut ids: Vec<usize> = query(&cl, x, r).iter().map(|e| e.0).collect();
                    let n = ids.len();
                    ids.sort();
                    ids.dedup();
                    assert_eq!(ids.len(), n, "duplicate pair");
                    let want = brute_force_neighbours(&pts, x, &lo, &hi, [true], r);
                    for j in 0..pts.len() {
                        if ids.contains(&j) != want.contains(&j) {
                            let d =
                                Geometry::new(&lo, &hi, [true]).minimum_image(x, &pts[j])[0].abs();
                            assert!((d - r).abs() < 1e-14 * len, "{d} vs {r}");
                            ambiguous += 1;
                        }
                    }
                }
            }
        }
        assert!(ambiguous > 0);
    }

    /// Every particle of `cl` whose stored position passes the query's own distance test
    /// under some image (-1, 0, 1 per periodic axis; only 0 counts elsewhere), ascending.
    fn full_scan<const D: usize>(cl: &CellList<D>, x: &Vector<D>, r: f64) -> Vec<usize> {
        let g = &cl.grid;
        let xq = g.locate(x).1;
        let mut out = Vec::new();
        for (p, &j) in cl.pos.iter().zip(&cl.order) {
            for code in 0..3usize.pow(D as u32) {
                let mut xs = xq;
                let mut c = code;
                for a in 0..D {
                    let m = (c % 3) as f64 - 1.0;
                    c /= 3;
                    xs[a] -= if g.periodic[a] { m * g.period[a] } else { 0.0 };
                }
                if (xs - p).norm_squared() < r * r {
                    out.push(j as usize);
                    break;
                }
            }
        }
        out.sort();
        out
    }

    #[test]
    fn pairs_at_the_radius_across_cell_boundaries() {
        // Particles within a few ulps of cell boundaries, queried from a radius away (to
        // a few ulps): whether such a pair is inside is decided by rounding, and the cells
        // chosen for the query must allow for it, whichever way it goes. The reference is
        // the list's own distance test applied to every particle and image, so that only
        // the choice of cells is under test.
        let ulps = |v: f64, k: i64| f64::from_bits((v.to_bits() as i64 + k) as u64);
        for (lo, len) in [(0.1, 1.0), (-7.3, 2.9), (1e3, 3.0)] {
            for per in [[true], [false]] {
                let (lo, hi) = (Vector1::new(lo), Vector1::new(lo + len));
                for div in [1.0, 2.0, 3.0, 4.0, 7.0] {
                    let r = 0.1 * len;
                    let mut cl = CellList::new();
                    let probe = [lo, hi];
                    cl.rebuild(&probe, &lo, &hi, per, r / div).unwrap();
                    let w = cl.cell_size();
                    let mut pts = vec![lo, Vector1::new(hi[0] - 1e-9)];
                    for j in 1..(len / w) as i64 {
                        let b = lo[0] + j as f64 * w;
                        pts.extend((-3..=3).map(|k| Vector1::new(ulps(b, k))));
                        if per[0] {
                            // Whole periods outside: wrapped by the rebuild.
                            for m in [-5.0, 3.0, 40.0] {
                                let b = b + m * len;
                                pts.extend((-3..=3).map(|k| Vector1::new(ulps(b, k))));
                            }
                        }
                    }
                    cl.rebuild(&pts, &lo, &hi, per, r / div).unwrap();
                    for p in pts.clone() {
                        for side in [-1.0, 1.0] {
                            for k in -4..=4 {
                                let x = Vector1::new(ulps(p[0] + side * r, k));
                                let mut got: Vec<usize> =
                                    query(&cl, &x, r).iter().map(|e| e.0).collect();
                                got.sort();
                                let want = full_scan(&cl, &x, r);
                                assert_eq!(got, want, "x {x}, r {r}, w {w}, {per:?}");
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn wraps_and_candidates_describe_the_query() {
        let (lo, hi) = (Vector::zeros(), Vector2::new(1.0, 2.0));
        let pts = scatter::<2>(800, 0.0, 1.0, 10)
            .into_iter()
            .map(|p| Vector2::new(p[0], 2.0 * p[1]))
            .collect::<Vec<_>>();
        let mut cl = CellList::new();
        for per in masks::<2>() {
            cl.rebuild(&pts, &lo, &hi, per, 0.04).unwrap();
            let (mut wrapping, mut plain) = (0, 0);
            for (i, x) in pts.iter().enumerate() {
                let r = [0.03, 0.1, 0.25, 0.5][i % 4];
                let found = query(&cl, x, r);
                // A query that does not wrap sees every candidate unshifted.
                if cl.wraps(x, r) {
                    wrapping += 1;
                } else {
                    plain += 1;
                    assert!(found.iter().all(|&(j, d, _)| d == x - pts[j]));
                }
                // Smaller radii wrap only if larger ones do.
                assert!(!cl.wraps(x, r) || cl.wraps(x, 1.5 * r));
                assert!(cl.candidates(x, r) >= found.len());
                assert!(cl.candidates(x, r) <= cl.candidates(x, 1.5 * r));
            }
            assert!(plain > 0);
            assert_eq!(wrapping > 0, per.iter().any(|&p| p), "{per:?}");
        }
        cl.rebuild(&pts, &lo, &hi, [false; 2], 10.0).unwrap();
        assert_eq!(cl.candidates(&pts[0], 0.01), pts.len()); // one cell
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
