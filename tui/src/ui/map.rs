//! The map of a 2D/3D run: the field's mean over pixels of the x–y plane
//! (3D: over z too), two pixels per terminal cell with the upper half-block
//! `▀` (foreground the upper pixel, background the lower). Without colour
//! (NO_COLOR) one pixel per cell, drawn with a character ramp. The plane is
//! stretched to the panel.

use super::{min_max, sig, Theme};
use crate::app::field::Field;
use crate::app::App;
use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Rect};
use ratatui::style::Color;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};
use ratatui::Frame;
use sphgas::Snapshot;

/// Mean of a field on a `cols`×`rows` grid over [lo, hi] (row 0 at the top,
/// i.e. at the largest y). `None` where no particle falls.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub cols: usize,
    pub rows: usize,
    pub cells: Vec<Option<f64>>,
}

impl Grid {
    pub fn of(
        s: &Snapshot,
        field: Field,
        lo: [f64; 2],
        hi: [f64; 2],
        cols: usize,
        rows: usize,
    ) -> Self {
        let (cols, rows) = (cols.max(1), rows.max(1));
        let mut sum = vec![0.0; cols * rows];
        let mut count = vec![0u32; cols * rows];
        for k in 0..s.len() {
            let (x, y) = (s.x(k, 0), s.x(k, 1));
            let u = (x - lo[0]) / (hi[0] - lo[0]);
            let w = (hi[1] - y) / (hi[1] - lo[1]);
            if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&w) {
                continue;
            }
            let c = ((u * cols as f64) as usize).min(cols - 1);
            let r = ((w * rows as f64) as usize).min(rows - 1);
            sum[r * cols + c] += field.of(s, k);
            count[r * cols + c] += 1;
        }
        Grid {
            cols,
            rows,
            cells: sum
                .iter()
                .zip(&count)
                .map(|(&s, &n)| (n > 0).then(|| s / n as f64))
                .collect(),
        }
    }

    /// Nearest-pixel resampling to `cols`×`rows`.
    pub fn resampled(&self, cols: usize, rows: usize) -> Grid {
        let mut cells = Vec::with_capacity(cols * rows);
        for r in 0..rows {
            let rs = (r * self.rows / rows.max(1)).min(self.rows - 1);
            for c in 0..cols {
                let cs = (c * self.cols / cols.max(1)).min(self.cols - 1);
                cells.push(self.get(cs, rs));
            }
        }
        Grid { cols, rows, cells }
    }

    pub fn get(&self, col: usize, row: usize) -> Option<f64> {
        self.cells[row * self.cols + col]
    }

    pub fn range(&self) -> Option<(f64, f64)> {
        let (lo, hi) = min_max(self.cells.iter().flatten().copied());
        lo.is_finite().then_some((lo, hi))
    }
}

/// About how many particles lie along x and along y, for `n` particles
/// spread evenly over the box (in 3D the z layers stack up in the x–y plane,
/// so the counts along x and y are those of the lattice).
pub fn lattice_counts(n: usize, lo: &[f64], hi: &[f64]) -> [f64; 2] {
    let d = lo.len().max(1);
    let volume: f64 = lo.iter().zip(hi).map(|(a, b)| b - a).product();
    let per_length = (n as f64 / volume).powf(1.0 / d as f64);
    [per_length * (hi[0] - lo[0]), per_length * (hi[1] - lo[1])]
}

/// A viridis-like colour for u in [0, 1].
pub fn colour(u: f64) -> Color {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let u = u.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (u.floor() as usize).min(STOPS.len() - 2);
    let t = u - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * t).round() as u8;
    Color::Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Characters from low to high for the map without colour.
pub const RAMP: &[u8] = b" .:-=+*#%@";

struct MapWidget<'a> {
    grid: &'a Grid,
    range: (f64, f64),
    color: bool,
}

impl MapWidget<'_> {
    fn unit(&self, v: f64) -> f64 {
        let (lo, hi) = self.range;
        if hi > lo {
            (v - lo) / (hi - lo)
        } else {
            0.5
        }
    }
}

impl Widget for MapWidget<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        for cy in 0..area.height {
            for cx in 0..area.width {
                let Some(cell) = buf.cell_mut((area.x + cx, area.y + cy)) else {
                    continue;
                };
                let c = cx as usize;
                if self.color {
                    let top = self.grid.get(c, 2 * cy as usize);
                    let bottom = self.grid.get(c, 2 * cy as usize + 1);
                    match (top, bottom) {
                        (Some(t), Some(b)) => {
                            cell.set_symbol("▀")
                                .set_fg(colour(self.unit(t)))
                                .set_bg(colour(self.unit(b)));
                        }
                        (Some(t), None) => {
                            cell.set_symbol("▀").set_fg(colour(self.unit(t)));
                        }
                        (None, Some(b)) => {
                            cell.set_symbol("▄").set_fg(colour(self.unit(b)));
                        }
                        (None, None) => {
                            cell.set_symbol(" ");
                        }
                    }
                } else {
                    let ch = match self.grid.get(c, cy as usize) {
                        Some(v) => {
                            let k = (self.unit(v) * (RAMP.len() - 1) as f64).round() as usize;
                            // The lowest value must still show a particle is there.
                            RAMP[k.clamp(1, RAMP.len() - 1)] as char
                        }
                        None => ' ',
                    };
                    cell.set_char(ch);
                }
            }
        }
    }
}

pub fn draw(f: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let field = app.field;
    let plane = if app.scene.dimension == 3 {
        "(x, y), mean over z"
    } else {
        "(x, y)"
    };
    let block = Block::bordered().title(Span::styled(
        format!(" Map: {}{plane} ", app.scene.symbol(field)),
        theme.title(),
    ));
    let Some(frame) = &app.frame else {
        f.render_widget(
            Paragraph::new("waiting for the first snapshot…")
                .style(theme.dim())
                .block(block),
            area,
        );
        return;
    };
    let inner = block.inner(area);
    let (lo, hi) = (&app.scene.lo, &app.scene.hi);
    let per_cell = if theme.color { 2 } else { 1 };
    let (cols, rows) = (inner.width as usize, inner.height as usize * per_cell);
    let lattice = lattice_counts(frame.snapshot.len(), &app.scene.lo, &app.scene.hi);
    // Pixels no finer than the particles (else rows of empty pixels between
    // lattice rows), then stretched to the panel.
    let data = Grid::of(
        &frame.snapshot,
        field,
        [lo[0], lo[1]],
        [hi[0], hi[1]],
        cols.min((lattice[0] / 1.5).ceil() as usize),
        rows.min((lattice[1] / 1.5).ceil() as usize),
    );
    let grid = data.resampled(cols, rows);
    let range = grid.range().unwrap_or((0.0, 1.0));
    let mut scale = vec![Span::styled(
        format!(" {} ", sig(range.0, 3)),
        theme.label(),
    )];
    if theme.color {
        for k in 0..8 {
            scale.push(Span::styled(
                "█",
                ratatui::style::Style::default().fg(colour(k as f64 / 7.0)),
            ));
        }
    } else {
        scale.push(Span::raw(
            std::str::from_utf8(&RAMP[1..]).expect("ASCII").to_string(),
        ));
    }
    scale.push(Span::styled(
        format!(" {} ", sig(range.1, 3)),
        theme.label(),
    ));
    let block = block
        .title(
            Line::from(Span::styled(
                format!(" x {}…{}  y {}…{} ", lo[0], hi[0], lo[1], hi[1]),
                theme.dim(),
            ))
            .alignment(Alignment::Right),
        )
        .title_bottom(Line::from(scale));
    f.render_widget(block, area);
    f.render_widget(
        MapWidget {
            grid: &grid,
            range,
            color: theme.color,
        },
        inner,
    );
}
