//! The view of `sphgas watch`: pure functions from the [`App`] state to a
//! ratatui frame. Layout at 80×24 and up:
//!
//! ```text
//! ┌ Profile: ρ(x) ───────────────────┐┌ Stats ───────────────┐
//! │ particles, exact solution        ││ t, step, dt, …       │
//! └──────────────────────────────────┘└──────────────────────┘
//! ┌ Messages ──────────────────────────────────────────────────┐
//! └────────────────────────────────────────────────────────────┘
//!  RUNNING  steps/frame …  ? help  q quit  …
//! ```
//!
//! From [`MIN_WIDTH`]×[`MIN_HEIGHT`] to 80×24 the panels shrink (the Stats
//! panel drops its last rows); below, only a message saying the size needed.

mod help;
mod map;
mod messages;
mod profile;
mod stats;

use crate::app::{App, View};
use crate::engine::messages::EngineState;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

/// The smallest terminal drawn; below it only a message.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;

/// Styles, or none at all with NO_COLOR.
#[derive(Clone, Copy, Debug)]
pub struct Theme {
    pub color: bool,
}

impl Theme {
    fn pick(&self, style: Style) -> Style {
        if self.color {
            style
        } else {
            Style::default()
        }
    }
    pub fn title(&self) -> Style {
        self.pick(
            Style::default()
                .fg(Color::Cyan)
                .add_modifier(Modifier::BOLD),
        )
    }
    pub fn label(&self) -> Style {
        self.pick(Style::default().fg(Color::Gray))
    }
    pub fn value(&self) -> Style {
        self.pick(Style::default().fg(Color::White))
    }
    pub fn dim(&self) -> Style {
        self.pick(Style::default().fg(Color::DarkGray))
    }
    pub fn particles(&self) -> Style {
        self.pick(Style::default().fg(Color::LightCyan))
    }
    pub fn band(&self) -> Style {
        self.pick(Style::default().fg(Color::Blue))
    }
    pub fn exact(&self) -> Style {
        self.pick(Style::default().fg(Color::LightRed))
    }
    pub fn warning(&self) -> Style {
        self.pick(Style::default().fg(Color::Yellow))
    }
    pub fn error(&self) -> Style {
        self.pick(
            Style::default()
                .fg(Color::LightRed)
                .add_modifier(Modifier::BOLD),
        )
    }
    pub fn state(&self, state: Option<EngineState>) -> Style {
        let bg = match state {
            Some(EngineState::Running) => Color::Green,
            Some(EngineState::Paused) => Color::Yellow,
            Some(EngineState::Finished) => Color::Blue,
            Some(EngineState::Failed) => Color::Red,
            None => Color::DarkGray,
        };
        self.pick(
            Style::default()
                .fg(Color::Black)
                .bg(bg)
                .add_modifier(Modifier::BOLD),
        )
    }
}

/// Width of the Stats panel for a terminal `width` wide.
fn stats_width(width: u16) -> u16 {
    if width >= 110 {
        40
    } else if width >= 80 {
        32
    } else {
        30
    }
}

/// Draw the whole screen.
pub fn draw(f: &mut Frame, app: &App) {
    let area = f.area();
    let theme = Theme { color: app.color };
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(f, area);
        return;
    }
    let messages_height = (area.height / 6).clamp(3, 10);
    let [top, messages, status] = Layout::vertical([
        Constraint::Min(0),
        Constraint::Length(messages_height),
        Constraint::Length(1),
    ])
    .areas(area);
    let [main, side] = Layout::horizontal([
        Constraint::Min(0),
        Constraint::Length(stats_width(area.width)),
    ])
    .areas(top);
    match app.view {
        View::Map if app.scene.dimension >= 2 => map::draw(f, main, app, &theme),
        _ => profile::draw(f, main, app, &theme),
    }
    stats::draw(f, side, app, &theme);
    messages::draw(f, messages, app, &theme);
    status_bar(f, status, app, &theme);
    if app.help {
        help::draw(f, area, &theme);
    }
}

/// The message drawn instead of the screen in a terminal below the minimum.
pub fn too_small_text(width: u16, height: u16) -> String {
    format!(
        "sphgas watch needs a terminal of at least {MIN_WIDTH}×{MIN_HEIGHT} \
         (80×24 shows everything); this one is {width}×{height}. q quits."
    )
}

fn too_small(f: &mut Frame, area: Rect) {
    let text = too_small_text(area.width, area.height);
    f.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
}

fn status_bar(f: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let state = app.state();
    let badge = format!(
        " {} ",
        state.map_or("starting", |s| s.name()).to_uppercase()
    );
    let spf = match app.steps_per_frame {
        Some(n) => format!(" {n} steps/frame "),
        None => " full speed ".to_string(),
    };
    let mut spans = vec![
        Span::styled(badge, theme.state(state)),
        Span::styled(spf, theme.value()),
    ];
    for (key, what) in [
        ("?", "help"),
        ("q", "quit"),
        ("space", "pause"),
        ("n", "step"),
        ("f", "field"),
        ("m", "map"),
        ("+/-", "speed"),
        ("r", "restart"),
        ("s", "save"),
    ] {
        spans.push(Span::styled(format!(" {key}"), theme.title()));
        spans.push(Span::styled(format!(" {what}"), theme.label()));
    }
    f.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// The smallest and the largest of `values` (∞ and −∞ if there are none).
pub fn min_max(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// A number in about `digits` significant figures, short.
pub fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (digits as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.prec$e}", prec = digits.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests;
