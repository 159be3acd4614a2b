//! The Profile panel: the chosen field against x. In 1D every particle is a
//! point; in 2D/3D the particles are binned along x (mean, and a min–max
//! band). For a Riemann problem the exact solution at the snapshot's time is
//! drawn over them and the running L1 error of the field is in the title.

use super::{sig, Theme};
use crate::app::{App, Field};
use ratatui::layout::{Alignment, Rect};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph};
use ratatui::Frame;
use sphgas::exact::RiemannSolution;
use sphgas::{L1Errors, Snapshot};

/// Mean, min and max of a field in bins along x.
#[derive(Clone, Debug, PartialEq)]
pub struct Bins {
    /// (bin centre, mean, min, max) of the bins that hold particles.
    pub bins: Vec<(f64, f64, f64, f64)>,
}

pub fn bin_along_x(s: &Snapshot, field: Field, lo: f64, hi: f64, n: usize) -> Bins {
    let n = n.max(1);
    let width = (hi - lo) / n as f64;
    let mut sum = vec![0.0; n];
    let mut count = vec![0usize; n];
    let mut min = vec![f64::INFINITY; n];
    let mut max = vec![f64::NEG_INFINITY; n];
    for k in 0..s.len() {
        let x = s.x(k, 0);
        if !(lo..=hi).contains(&x) {
            continue;
        }
        let b = (((x - lo) / width) as usize).min(n - 1);
        let v = field.of(s, k);
        sum[b] += v;
        count[b] += 1;
        min[b] = min[b].min(v);
        max[b] = max[b].max(v);
    }
    Bins {
        bins: (0..n)
            .filter(|&b| count[b] > 0)
            .map(|b| {
                (
                    lo + (b as f64 + 0.5) * width,
                    sum[b] / count[b] as f64,
                    min[b],
                    max[b],
                )
            })
            .collect(),
    }
}

/// The exact solution sampled at `n` points across [lo, hi] at time `t`.
pub fn exact_curve(
    exact: &RiemannSolution,
    field: Field,
    gamma: f64,
    t: f64,
    lo: f64,
    hi: f64,
    n: usize,
) -> Vec<(f64, f64)> {
    let n = n.max(2);
    (0..n)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / (n - 1) as f64;
            (x, field.of_exact(&exact.sample(x, t), gamma))
        })
        .collect()
}

/// The L1 error of `field` (ρ, p, v_x come from [`sphgas::riemann_l1`]; e has none).
pub fn field_l1(l1: &L1Errors, field: Field) -> Option<f64> {
    match field {
        Field::Density => Some(l1.density),
        Field::Pressure => Some(l1.pressure),
        Field::VelocityX => Some(l1.velocity),
        Field::Energy => None,
    }
}

/// y bounds with a margin; a flat field gets a band around its value.
fn y_bounds(values: impl Iterator<Item = f64>) -> [f64; 2] {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return [0.0, 1.0];
    }
    let span = hi - lo;
    let pad = if span > 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        0.05 * span
    } else {
        0.1 * lo.abs().max(1e-3)
    };
    [lo - pad, hi + pad]
}

pub fn draw(f: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let field = app.field;
    let mut block = Block::bordered().title(Span::styled(
        format!(" Profile: {}(x) ", field.symbol()),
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
    let s = &frame.snapshot;
    let (lo, hi) = (app.scene.lo[0], app.scene.hi[0]);
    if let Some(v) = app.l1.as_ref().and_then(|l1| field_l1(l1, field)) {
        block = block.title(
            Line::from(Span::styled(format!(" L1 {} ", sig(v, 3)), theme.exact()))
                .alignment(Alignment::Right),
        );
    }
    let inner = block.inner(area);
    // Braille cells are 2 dots wide.
    let columns = (inner.width as usize * 2).clamp(8, 800);

    let mut datasets = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    let points: Vec<(f64, f64)>;
    let band: Vec<(f64, f64)>;
    if s.dimension == 1 {
        points = (0..s.len()).map(|k| (s.x(k, 0), field.of(s, k))).collect();
        band = vec![];
        ys.extend(points.iter().map(|p| p.1));
    } else {
        let bins = bin_along_x(s, field, lo, hi, columns / 2);
        points = bins.bins.iter().map(|b| (b.0, b.1)).collect();
        ys.extend(bins.bins.iter().flat_map(|b| [b.2, b.3]));
        // The band as columns of dots from min to max.
        let [y0, y1] = y_bounds(ys.iter().copied());
        let dy = (y1 - y0) / (inner.height.max(1) as f64 * 4.0);
        band = bins
            .bins
            .iter()
            .flat_map(|&(x, _, min, max)| {
                let n = ((max - min) / dy).ceil().clamp(0.0, 400.0) as usize;
                (0..=n).map(move |k| (x, min + (max - min) * k as f64 / n.max(1) as f64))
            })
            .collect();
    }
    let exact = app
        .exact
        .as_ref()
        .map(|e| exact_curve(e, field, app.scene.gamma, s.time, lo, hi, columns));
    if let Some(curve) = &exact {
        ys.extend(curve.iter().map(|p| p.1));
    }
    let [y0, y1] = y_bounds(ys.into_iter());

    if !band.is_empty() {
        datasets.push(
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Scatter)
                .style(theme.band())
                .data(&band),
        );
    }
    datasets.push(
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(if s.dimension == 1 {
                GraphType::Scatter
            } else {
                GraphType::Line
            })
            .style(theme.particles())
            .data(&points),
    );
    if let Some(curve) = &exact {
        datasets.push(
            Dataset::default()
                // Without colour the exact line must still stand apart.
                .marker(if theme.color {
                    Marker::Braille
                } else {
                    Marker::Dot
                })
                .graph_type(GraphType::Line)
                .style(theme.exact())
                .data(curve),
        );
    }
    let mut legend = vec![Span::styled(
        if s.dimension == 1 {
            " · particles"
        } else {
            " — mean, band min–max"
        },
        theme.particles(),
    )];
    if exact.is_some() {
        legend.push(Span::styled(" — exact ", theme.exact()));
    }
    let block = block.title_bottom(Line::from(legend));
    let x_labels = [lo, 0.5 * (lo + hi), hi].map(|v| Span::styled(sig(v, 3), theme.label()));
    let y_labels = [y0, 0.5 * (y0 + y1), y1].map(|v| Span::styled(sig(v, 3), theme.label()));
    let chart = Chart::new(datasets)
        .block(block)
        .legend_position(None)
        .x_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels(x_labels)
                .style(theme.dim()),
        )
        .y_axis(
            Axis::default()
                .bounds([y0, y1])
                .labels(y_labels)
                .style(theme.dim()),
        );
    f.render_widget(chart, area);
}
