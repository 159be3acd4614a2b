//! The Profile panel: the chosen field against x. In 1D every particle is a
//! point; in 2D/3D the particles are binned along x (mean, and a min–max
//! band). For a Riemann problem the exact solution at the snapshot's time is
//! drawn over them and the running L1 error of the field is in the title.
//!
//! A disk scene's profile is radial instead: every particle at its
//! cylindrical radius R about the disk's centre, the mean in [`ANNULI`]
//! annuli, and for the density of a 2D disk (which is Σ) the initial
//! Σ₀/cosh(R/L) out to R_max as the reference. Its velocity field is v_φ.
//!
//! A blast's or an implosion's profile (`[problem]` sedov or noh) is against
//! r about its centre, with the exact solution over it; its velocity is v_r.
//! A Gresho vortex's is against R about its axis, with its static profile;
//! its velocity is v_φ.

use super::{min_max, sig, Theme};
use crate::app::field::Field;
use crate::app::App;
use crate::metrics::disk::DiskReference;
use ratatui::layout::{Alignment, Rect};
use ratatui::style::Style;
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph};
use ratatui::Frame;
use sphgas::exact::RiemannSolution;
use sphgas::exact::State;
use sphgas::problem::blast::distance;
use sphgas::problem::{GreshoReference, RadialReference};
use sphgas::{L1Errors, Snapshot};

/// Mean, min and max of a field in bins along x.
#[derive(Clone, Debug, PartialEq)]
pub struct Bins {
    /// (bin centre, mean, min, max) of the bins that hold particles.
    pub bins: Vec<(f64, f64, f64, f64)>,
}

/// Bins of `field` along x.
pub fn bin_along_x(s: &Snapshot, field: Field, lo: f64, hi: f64, n: usize) -> Bins {
    bin_by(s, field, |s, k| s.x(k, 0), lo, hi, n)
}

/// Bins of `field` in `n` equal intervals of `coordinate` over [lo, hi]
/// (particles outside are left out).
pub fn bin_by(
    s: &Snapshot,
    field: Field,
    coordinate: impl Fn(&Snapshot, usize) -> f64,
    lo: f64,
    hi: f64,
    n: usize,
) -> Bins {
    let n = n.max(1);
    let width = (hi - lo) / n as f64;
    let mut sum = vec![0.0; n];
    let mut count = vec![0usize; n];
    let mut min = vec![f64::INFINITY; n];
    let mut max = vec![f64::NEG_INFINITY; n];
    for k in 0..s.len() {
        let x = coordinate(s, k);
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
    samples(lo, hi, n)
        .filter_map(|x| Some((x, field.of_exact(&exact.sample(x, t), gamma)?)))
        .collect()
}

/// `n` (≥ 2) evenly spaced points from lo to hi.
fn samples(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    let n = n.max(2);
    (0..n).map(move |k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
}

/// Annuli of the radial profile's mean.
pub const ANNULI: usize = 40;

/// The radial profile of a disk scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RadialProfile {
    /// (R, value) of every particle.
    pub particles: Vec<(f64, f64)>,
    /// The mean in annuli from 0 to `outer`.
    pub mean: Bins,
    /// Σ₀/cosh(R/L) from 0 to R_max (the density of a 2D disk only).
    pub reference: Option<Vec<(f64, f64)>>,
    /// The end of the R axis: the farthest particle, but at least 1.1 R_max
    /// and at most 2 R_max (the Stats panel counts the mass beyond R_max).
    pub outer: f64,
}

/// `field` against R about the disk's centre, the mean in `annuli` annuli
/// and the reference sampled at `points` points.
pub fn radial_profile(
    s: &Snapshot,
    field: Field,
    disk: &DiskReference,
    annuli: usize,
    points: usize,
) -> RadialProfile {
    let r_of = |s: &Snapshot, k: usize| s.radius(k, disk.centre);
    let particles: Vec<(f64, f64)> = (0..s.len()).map(|k| (r_of(s, k), field.of(s, k))).collect();
    let farthest = particles.iter().map(|p| p.0).fold(0.0, f64::max);
    let outer = farthest.clamp(1.1 * disk.radius(), 2.0 * disk.radius());
    let reference = (field == Field::Density && s.dimension == 2).then(|| {
        samples(0.0, disk.radius(), points)
            .map(|r| (r, disk.profile.surface_density_at(r)))
            .collect()
    });
    RadialProfile {
        particles,
        mean: bin_by(s, field, r_of, 0.0, outer, annuli),
        reference,
        outer,
    }
}

/// The L1 error of `field` (ρ, p, v_x from [`sphgas::RiemannReference::l1`]; e has none).
pub fn field_l1(l1: &L1Errors, field: Field) -> Option<f64> {
    match field {
        Field::Density => Some(l1.density),
        Field::Pressure => Some(l1.pressure),
        Field::VelocityX => Some(l1.velocity),
        Field::Rotation { .. } | Field::RadialVelocity { .. } | Field::Energy => None,
    }
}

/// y bounds with a margin; a flat field gets a band around its value.
fn y_bounds(values: impl Iterator<Item = f64>) -> [f64; 2] {
    let (lo, hi) = min_max(values.filter(|v| v.is_finite()));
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

/// One set of points of the chart.
struct Layer {
    data: Vec<(f64, f64)>,
    style: Style,
    marker: Marker,
    graph: GraphType,
}

/// What the chart shows besides its title.
struct Plot {
    /// Drawn in order, the last on top.
    layers: Vec<Layer>,
    legend: Vec<Span<'static>>,
    x: [f64; 2],
    /// The x axis's name, if it is not x.
    x_name: Option<&'static str>,
}

/// The exact or reference curve: without colour it must still stand apart.
fn reference_layer(data: Vec<(f64, f64)>, theme: &Theme) -> Layer {
    Layer {
        data,
        style: theme.exact(),
        marker: if theme.color {
            Marker::Braille
        } else {
            Marker::Dot
        },
        graph: GraphType::Line,
    }
}

pub fn draw(f: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let field = app.field;
    let disk = app.scene.disk.as_ref();
    let radial = app.scene.radial.as_ref().filter(|_| disk.is_none());
    let vortex = app.scene.vortex.as_ref().filter(|_| disk.is_none());
    let against = match (disk, radial, vortex) {
        (Some(_), _, _) | (None, None, Some(_)) => "R",
        (None, Some(_), _) => "r",
        (None, None, None) => "x",
    };
    let mut block = Block::bordered().title(Span::styled(
        format!(" Profile: {}({against}) ", app.scene.symbol(field)),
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
    let right = match disk {
        Some(d) => Some(Span::styled(
            format!(" R_max {} ", sig(d.radius(), 3)),
            theme.dim(),
        )),
        None => app
            .l1
            .as_ref()
            .and_then(|l1| field_l1(l1, field))
            .map(|v| Span::styled(format!(" L1 {} ", sig(v, 3)), theme.exact())),
    };
    if let Some(span) = right {
        block = block.title(Line::from(span).alignment(Alignment::Right));
    }
    let inner = block.inner(area);
    // Braille cells are 2 dots wide.
    let columns = (inner.width as usize * 2).clamp(8, 800);
    let gamma = app.scene.gamma;
    let plot = match (disk, radial, vortex) {
        (Some(d), _, _) => radial_plot(s, field, d, columns, theme),
        (None, Some(r), _) => blast_plot(s, field, r, gamma, columns, theme),
        (None, None, Some(v)) => vortex_plot(s, field, v, gamma, columns, theme),
        (None, None, None) => x_plot(s, app, columns, inner.height, theme),
    };
    let ys = plot.layers.iter().flat_map(|l| l.data.iter().map(|p| p.1));
    let [y0, y1] = y_bounds(ys);
    let datasets = plot
        .layers
        .iter()
        .map(|l| {
            Dataset::default()
                .marker(l.marker)
                .graph_type(l.graph)
                .style(l.style)
                .data(&l.data)
        })
        .collect();
    let block = block.title_bottom(Line::from(plot.legend));
    let [lo, hi] = plot.x;
    let x_labels = [lo, 0.5 * (lo + hi), hi].map(|v| Span::styled(sig(v, 3), theme.label()));
    let y_labels = [y0, 0.5 * (y0 + y1), y1].map(|v| Span::styled(sig(v, 3), theme.label()));
    let mut x_axis = Axis::default()
        .bounds(plot.x)
        .labels(x_labels)
        .style(theme.dim());
    if let Some(name) = plot.x_name {
        x_axis = x_axis.title(Span::styled(name, theme.label()));
    }
    let chart = Chart::new(datasets)
        .block(block)
        .legend_position(None)
        .x_axis(x_axis)
        .y_axis(
            Axis::default()
                .bounds([y0, y1])
                .labels(y_labels)
                .style(theme.dim()),
        );
    f.render_widget(chart, area);
}

/// The field against x: particles in 1D, binned mean and band in 2D/3D,
/// and the exact solution of a Riemann problem.
fn x_plot(s: &Snapshot, app: &App, columns: usize, height: u16, theme: &Theme) -> Plot {
    let field = app.field;
    let (lo, hi) = (app.scene.lo[0], app.scene.hi[0]);
    let mut layers = Vec::new();
    if s.dimension == 1 {
        layers.push(Layer {
            data: (0..s.len()).map(|k| (s.x(k, 0), field.of(s, k))).collect(),
            style: theme.particles(),
            marker: Marker::Braille,
            graph: GraphType::Scatter,
        });
    } else {
        let bins = bin_along_x(s, field, lo, hi, columns / 2);
        // The band as columns of dots from min to max.
        let [y0, y1] = y_bounds(bins.bins.iter().flat_map(|b| [b.2, b.3]));
        let dy = (y1 - y0) / (height.max(1) as f64 * 4.0);
        let band: Vec<(f64, f64)> = bins
            .bins
            .iter()
            .flat_map(|&(x, _, min, max)| {
                let n = ((max - min) / dy).ceil().clamp(0.0, 400.0) as usize;
                (0..=n).map(move |k| (x, min + (max - min) * k as f64 / n.max(1) as f64))
            })
            .collect();
        if !band.is_empty() {
            layers.push(Layer {
                data: band,
                style: theme.band(),
                marker: Marker::Braille,
                graph: GraphType::Scatter,
            });
        }
        layers.push(Layer {
            data: bins.bins.iter().map(|b| (b.0, b.1)).collect(),
            style: theme.particles(),
            marker: Marker::Braille,
            graph: GraphType::Line,
        });
    }
    let mut legend = vec![Span::styled(
        if s.dimension == 1 {
            " · particles"
        } else {
            " — mean, band min–max"
        },
        theme.particles(),
    )];
    if let Some(e) = &app.exact {
        let curve = exact_curve(&e.solution, field, app.scene.gamma, s.time, lo, hi, columns);
        layers.push(reference_layer(curve, theme));
        legend.push(Span::styled(" — exact ", theme.exact()));
    }
    Plot {
        layers,
        legend,
        x: [lo, hi],
        x_name: None,
    }
}

/// The field against r about a blast's or an implosion's centre: particles,
/// the shell mean, and the exact solution out to 1.5 times the shock radius.
fn blast_plot(
    s: &Snapshot,
    field: Field,
    reference: &RadialReference,
    gamma: f64,
    columns: usize,
    theme: &Theme,
) -> Plot {
    let centre = &reference.centre;
    let outer = (1.5 * reference.shock_radius(s.time)).max(1e-12);
    radial_against_exact(
        s,
        field,
        |s, k| distance(s, k, centre),
        outer,
        |r| field.of_exact(&reference.sample(r, s.time), gamma),
        (columns, "r"),
        theme,
    )
}

/// The field against R about a Gresho vortex's axis, with the vortex's
/// static profile (v_φ, p, and the ρ and e they give) out to 0.5.
fn vortex_plot(
    s: &Snapshot,
    field: Field,
    vortex: &GreshoReference,
    gamma: f64,
    columns: usize,
    theme: &Theme,
) -> Plot {
    let v = &vortex.vortex;
    radial_against_exact(
        s,
        field,
        |s, k| s.radius(k, vortex.centre),
        0.5,
        |r| {
            let state = State {
                density: v.density,
                velocity: v.velocity(r),
                pressure: v.pressure(r),
            };
            field.of_exact(&state, gamma)
        },
        (columns, "R"),
        theme,
    )
}

/// Particles within `outer` of the centre against their radius `r_of`, the
/// mean in [`ANNULI`] shells, and `exact(r)` as a line.
fn radial_against_exact(
    s: &Snapshot,
    field: Field,
    r_of: impl Fn(&Snapshot, usize) -> f64,
    outer: f64,
    exact: impl Fn(f64) -> Option<f64>,
    (columns, axis): (usize, &'static str),
    theme: &Theme,
) -> Plot {
    let particles: Vec<(f64, f64)> = (0..s.len())
        .map(|k| (r_of(s, k), field.of(s, k)))
        .filter(|p| p.0 <= outer)
        .collect();
    let mean = bin_by(s, field, &r_of, 0.0, outer, ANNULI);
    let exact: Vec<(f64, f64)> = samples(0.0, outer, columns)
        .skip(1)
        .filter_map(|r| Some((r, exact(r)?)))
        .collect();
    let mut layers = vec![
        Layer {
            data: particles,
            style: theme.band(),
            marker: Marker::Braille,
            graph: GraphType::Scatter,
        },
        Layer {
            data: mean.bins.iter().map(|b| (b.0, b.1)).collect(),
            style: theme.particles(),
            marker: Marker::Braille,
            graph: GraphType::Line,
        },
    ];
    let mut legend = vec![
        Span::styled(" · particles", theme.band()),
        Span::styled(" — mean", theme.particles()),
    ];
    if !exact.is_empty() {
        layers.push(reference_layer(exact, theme));
        legend.push(Span::styled(" — exact ", theme.exact()));
    }
    Plot {
        layers,
        legend,
        x: [0.0, outer],
        x_name: Some(axis),
    }
}

/// The field against R about the disk's centre: particles, the annulus
/// mean, and the initial Σ(R).
fn radial_plot(
    s: &Snapshot,
    field: Field,
    disk: &DiskReference,
    columns: usize,
    theme: &Theme,
) -> Plot {
    let p = radial_profile(s, field, disk, ANNULI, columns);
    let mut layers = vec![
        Layer {
            data: p.particles,
            style: theme.band(),
            marker: Marker::Braille,
            graph: GraphType::Scatter,
        },
        Layer {
            data: p.mean.bins.iter().map(|b| (b.0, b.1)).collect(),
            style: theme.particles(),
            marker: Marker::Braille,
            graph: GraphType::Line,
        },
    ];
    let mut legend = vec![
        Span::styled(" · particles", theme.band()),
        Span::styled(" — mean", theme.particles()),
    ];
    if let Some(curve) = p.reference {
        layers.push(reference_layer(curve, theme));
        legend.push(Span::styled(" — Σ₀/cosh(R/L) at t = 0 ", theme.exact()));
    }
    Plot {
        layers,
        legend,
        x: [0.0, p.outer],
        x_name: Some("R"),
    }
}
