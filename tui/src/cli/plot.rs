//! A case's figure as SVG with `plotters` (text as SVG text: no fonts
//! needed): the exact solution as a line, particles as dots over it,
//! published values as crosses.

use plotters::prelude::*;
use sphgas::problem::suite::Plot;
use std::path::Path;

pub fn write_svg(plot: &Plot, path: &Path) -> Result<(), String> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let all = || {
        plot.particles
            .iter()
            .chain(&plot.reference)
            .chain(&plot.markers)
            .filter(|p| p[0].is_finite() && p[1].is_finite() && (!plot.log_y || p[1] > 0.0))
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in all() {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.1, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    let mut chart = ChartBuilder::on(&root);
    chart
        .caption(&plot.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60);
    let particles = plot.particles.iter().map(|p| (p[0], p[1]));
    let reference = plot.reference.iter().map(|p| (p[0], p[1]));
    let markers = plot.markers.iter().map(|p| (p[0], p[1]));
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut c = $chart;
            c.configure_mesh()
                .x_desc(&plot.x_label)
                .y_desc(&plot.y_label)
                .draw()
                .map_err(|e| e.to_string())?;
            if !plot.reference.is_empty() {
                c.draw_series(LineSeries::new(reference, red.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label("exact")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red));
            }
            c.draw_series(particles.map(|p| Circle::new(p, 2, blue.filled())))
                .map_err(|e| e.to_string())?
                .label("particles")
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, blue.filled()));
            if !plot.markers.is_empty() {
                c.draw_series(markers.map(|p| Cross::new(p, 6, BLACK.stroke_width(2))))
                    .map_err(|e| e.to_string())?
                    .label("published")
                    .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK));
            }
            c.configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| e.to_string())?;
        }};
    }
    let pad = 0.03 * (x1 - x0);
    if plot.log_y {
        draw!(chart
            .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 * 0.8..y1 * 1.25).log_scale())
            .map_err(|e| e.to_string())?);
    } else {
        let ypad = 0.05 * (y1 - y0);
        draw!(chart
            .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 - ypad)..(y1 + ypad))
            .map_err(|e| e.to_string())?);
    }
    root.present().map_err(|e| e.to_string())
}
