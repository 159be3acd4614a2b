//! The `?` help: keys, what "steps per frame" means, the sizes.

use super::{Theme, MIN_HEIGHT, MIN_WIDTH};
use crate::app::keys::KEYS;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Wrap};
use ratatui::Frame;

pub fn lines(theme: &Theme) -> Vec<Line<'static>> {
    let mut lines: Vec<Line> = KEYS
        .iter()
        .map(|(key, what)| {
            Line::from(vec![
                Span::styled(format!(" {key:<8}"), theme.title()),
                Span::styled(what.to_string(), theme.value()),
            ])
        })
        .collect();
    lines.push(Line::raw(""));
    lines.push(Line::styled(
        " The engine runs at full speed and hands a snapshot to the screen \
         10 times a second. + and - cap the steps it takes between two \
         hand-overs (steps per frame: 1, 2, 5 … 1000, then full speed again) \
         to watch a run slowly.",
        theme.label(),
    ));
    lines.push(Line::styled(
        format!(
            " Snapshots (s) go to the output directory (--output, default \
             out/<scene>). Needs {MIN_WIDTH}×{MIN_HEIGHT}; 80×24 shows everything."
        ),
        theme.label(),
    ));
    lines
}

pub fn draw(f: &mut Frame, area: Rect, theme: &Theme) {
    let width = area.width.min(64);
    let height = area.height.min(KEYS.len() as u16 + 9);
    let popup = Rect {
        x: area.x + (area.width - width) / 2,
        y: area.y + (area.height - height) / 2,
        width,
        height,
    };
    f.render_widget(Clear, popup);
    f.render_widget(
        Paragraph::new(lines(theme))
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(Span::styled(" Keys (? closes) ", theme.title()))),
        popup,
    );
}
