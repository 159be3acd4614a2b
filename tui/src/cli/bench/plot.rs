//! `bench.svg`: the error against the median wall seconds, both on log
//! scales, one line with markers per tool and scheme, each point labelled
//! with its particle count; drawn with `plotters` as `suite`'s figures are
//! (text as SVG text: no fonts needed).

use super::table::Row;
use plotters::prelude::*;
use sphgas::problem::suite::short;
use std::path::Path;

/// Line colours, one per tool and scheme in turn.
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// One line of the figure: a tool's scheme, its points (wall, error,
/// particles) by increasing wall time.
struct Line {
    label: String,
    ours: bool,
    points: Vec<(f64, f64, usize)>,
}

/// The rows with a positive error and wall time, grouped by tool and
/// scheme in the order they first appear.
fn lines(rows: &[Row]) -> Vec<Line> {
    let mut lines: Vec<(String, String, Line)> = Vec::new();
    for r in rows {
        let Some(error) = r.error.filter(|e| e.is_finite() && *e > 0.0) else {
            continue;
        };
        if !(r.wall_median.is_finite() && r.wall_median > 0.0) {
            continue;
        }
        let k = match lines
            .iter()
            .position(|(t, s, _)| *t == r.tool && *s == r.scheme)
        {
            Some(k) => k,
            None => {
                lines.push((
                    r.tool.clone(),
                    r.scheme.clone(),
                    Line {
                        label: format!("{}: {}", r.tool, r.scheme),
                        ours: r.tool == "sphgas",
                        points: Vec::new(),
                    },
                ));
                lines.len() - 1
            }
        };
        lines[k].2.points.push((r.wall_median, error, r.particles));
    }
    lines
        .into_iter()
        .map(|(_, _, mut l)| {
            l.points.sort_by(|a, b| a.0.total_cmp(&b.0));
            l
        })
        .collect()
}

/// A log axis's range: whole decades around `lo..hi` (a decade is where
/// the axis has its labels), never empty.
fn log_range(lo: f64, hi: f64) -> std::ops::Range<f64> {
    if lo > hi {
        return 0.1..1.0;
    }
    let decade = |x: f64, round: fn(f64) -> f64| 10f64.powi(round(x.log10()) as i32);
    let (lo, hi) = (decade(lo / 1.2, f64::floor), decade(hi * 1.2, f64::ceil));
    // Just below the decade, so that round-off in its logarithm keeps its label.
    lo * (1.0 - 1e-9)..hi.max(10.0 * lo)
}

/// Write the figure of `rows` (every row of bench.csv) to `path`; `title`
/// heads it, `measure` names the error axis.
pub fn write_svg(rows: &[Row], title: &str, measure: &str, path: &Path) -> Result<(), String> {
    let lines = lines(rows);
    let all = || lines.iter().flat_map(|l| l.points.iter());
    let (x0, x1) = all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(log_range(x0, x1).log_scale(), log_range(y0, y1).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("wall seconds of the stepping (median of the repeats)")
        .y_desc(measure)
        .x_label_formatter(&|x| short(*x))
        .y_label_formatter(&|y| short(*y))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, line) in lines.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let points = line.points.iter().map(|p| (p.0, p.1));
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(line.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        // Our runs as dots, a peer's as triangles; each labelled with its particles.
        macro_rules! points {
            ($marker:expr) => {
                chart
                    .draw_series(line.points.iter().map(|&(x, y, n)| {
                        EmptyElement::at((x, y))
                            + $marker
                            + Text::new(n.to_string(), (6, -14), ("sans-serif", 12).into_font())
                    }))
                    .map_err(|e| e.to_string())?
            };
        }
        if line.ours {
            points!(Circle::new((0, 0), 4, colour.filled()));
        } else {
            points!(TriangleMarker::new((0, 0), 6, colour.filled()));
        }
    }
    if !lines.is_empty() {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(tool: &str, scheme: &str, wall: f64, error: Option<f64>, n: usize) -> Row {
        Row {
            tool: tool.into(),
            scheme: scheme.into(),
            wall_median: wall,
            error,
            particles: n,
            ..Row::default()
        }
    }

    #[test]
    fn one_line_per_tool_and_scheme_without_unplottable_points() {
        let rows = [
            row("sphgas", "default", 0.4, Some(0.02), 200),
            row("sphgas", "default", 0.1, Some(0.04), 100),
            row("sphgas", "c4", 0.2, Some(0.03), 100),
            row("pysph", "default", 1.0, Some(0.035), 100),
            row("sphgas", "c4", 0.5, None, 200),
            row("sphgas", "c4", 0.5, Some(0.0), 400),
        ];
        let near = |r: std::ops::Range<f64>, lo: f64, hi: f64| {
            (r.start / lo - 1.0).abs() < 1e-8 && r.start <= lo && r.end == hi
        };
        assert!(near(log_range(0.031, 0.13), 0.01, 1.0));
        assert!(near(log_range(0.5, 0.5), 0.1, 1.0));
        let l = lines(&rows);
        let labels: Vec<&str> = l.iter().map(|l| l.label.as_str()).collect();
        assert_eq!(labels, ["sphgas: default", "sphgas: c4", "pysph: default"]);
        assert_eq!(l[0].points, [(0.1, 0.04, 100), (0.4, 0.02, 200)]);
        assert_eq!(l[1].points.len(), 1);
        assert!(l[0].ours && !l[2].ours);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bench.svg");
        write_svg(&rows, "seed tube", "L1(rho)", &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        for text in [
            "seed tube",
            "L1(rho)",
            "sphgas: c4",
            "pysph: default",
            "\n200\n",
        ] {
            assert!(svg.contains(text), "{text} not in the figure");
        }
        // Nothing to plot still gives a figure.
        write_svg(&[], "empty", "error", &path).unwrap();
        assert!(std::fs::read_to_string(&path).unwrap().contains("empty"));
    }
}
