//! The Stats panel: time, step, Δt and its limiter, the numbers of eqs. 22–24,
//! particles, conservation drift (for a disk also of L_z, and the share of
//! its mass inside R_max), speed, ETA, L1 errors and a Δt sparkline.

use super::{min_max, sig, Theme};
use crate::app::stats::{format_duration, Stats};
use crate::app::App;
use crate::engine::messages::EngineState;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Sparkline};
use ratatui::Frame;

/// Label and value of each row, in the order shown (rows at the end are
/// dropped first when the panel is short).
pub fn rows(s: &Stats) -> Vec<(&'static str, String)> {
    let opt = |v: Option<f64>, digits| v.map_or("—".to_string(), |v| sig(v, digits));
    let mut rows = vec![
        ("t =", format!("{} / {}", sig(s.time, 5), s.t_end)),
        ("step", format!("{}  {}", s.step, s.state.name())),
        (
            "dt",
            match (s.dt, s.limiter) {
                (Some(dt), Some(l)) => format!("{} {}", sig(dt, 4), l.name()),
                _ => "—".into(),
            },
        ),
        (
            "Δt1 Δt2",
            format!("{} {}", opt(s.dt_force, 3), opt(s.dt_courant, 3)),
        ),
        ("K", sig(s.courant, 3)),
        ("max|μ_ij|", opt(s.max_mu, 4)),
        ("max v_sig", opt(s.max_signal_speed, 4)),
        (
            "particles",
            if s.created > 0 || s.removed > 0 {
                format!("{} (+{} −{})", s.particles, s.created, s.removed)
            } else {
                format!("{} + {} wall", s.particles, s.walls)
            },
        ),
    ];
    let d = s.drift;
    rows.push(("ΔM/M", opt(d.map(|d| d.mass), 2)));
    rows.push(("|ΔP|", opt(d.map(|d| d.momentum), 2)));
    rows.push(("ΔE/E", opt(d.map(|d| d.energy), 2)));
    if let Some(disk) = s.disk {
        rows.push(("ΔL_z/L_z", opt(disk.angular_momentum, 2)));
        rows.push(("M(<R_max)", format!("{:.4} of disk", disk.mass_within)));
    }
    rows.push((
        "steps/s",
        s.rates.map_or("—".into(), |r| sig(r.steps_per_second, 4)),
    ));
    rows.push((
        "p-steps/s",
        s.rates
            .map_or("—".into(), |r| sig(r.particle_steps_per_second, 3)),
    ));
    rows.push((
        "ETA",
        match s.state {
            EngineState::Finished => "done".into(),
            EngineState::Failed => "stopped".into(),
            EngineState::Paused => "paused".into(),
            EngineState::Running => s.eta.map_or("—".into(), format_duration),
        },
    ));
    if let Some(l1) = s.l1 {
        rows.push(("L1 ρ", sig(l1.density, 3)));
        rows.push((
            "L1 p v",
            format!("{} {}", sig(l1.pressure, 3), sig(l1.velocity, 3)),
        ));
    }
    rows
}

/// Label column width.
const LABEL: usize = 10;

pub fn draw(f: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let block = Block::bordered().title(Span::styled(" Stats ", theme.title()));
    let inner = block.inner(area);
    let Some(stats) = app.stats() else {
        f.render_widget(
            Paragraph::new("waiting for the engine…")
                .style(theme.dim())
                .block(block),
            area,
        );
        return;
    };
    let rows = rows(&stats);
    // The sparkline gets what the rows leave, at least one row, at most eight.
    let spark_height = inner
        .height
        .saturating_sub(rows.len() as u16)
        .clamp(1, 12)
        .min(inner.height.saturating_sub(1));
    let [text_area, spark_area] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(spark_height)]).areas(inner);
    let lines: Vec<Line> = rows
        .into_iter()
        .take(text_area.height as usize)
        .map(|(label, value)| {
            Line::from(vec![
                Span::styled(format!("{label:<LABEL$}"), theme.label()),
                Span::styled(value, theme.value()),
            ])
        })
        .collect();

    let width = spark_area.width as usize;
    let history: Vec<f64> = app
        .dt_history
        .iter()
        .skip(app.dt_history.len().saturating_sub(width))
        .copied()
        .collect();
    let block = if history.is_empty() {
        block
    } else {
        let (lo, hi) = min_max(history.iter().copied());
        block.title_bottom(Span::styled(
            format!(
                " dt {}…{}, {} steps ",
                sig(lo, 3),
                sig(hi, 3),
                history.len()
            ),
            theme.dim(),
        ))
    };
    f.render_widget(block, area);
    f.render_widget(Paragraph::new(lines), text_area);
    if spark_area.height > 0 && !history.is_empty() {
        f.render_widget(
            Sparkline::default()
                .data(sparkline_data(&history))
                .max(100)
                .style(theme.particles()),
            spark_area,
        );
    }
}

/// Δt values as bar heights 1..=100 between their min and max, so that a
/// few percent of change shows.
pub fn sparkline_data(dts: &[f64]) -> Vec<u64> {
    let (lo, hi) = min_max(dts.iter().copied());
    dts.iter()
        .map(|&v| {
            if hi > lo {
                1 + ((v - lo) / (hi - lo) * 99.0).round() as u64
            } else {
                50
            }
        })
        .collect()
}
