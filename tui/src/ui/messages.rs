//! The Messages panel: the engine's warnings and errors and the results of
//! actions, newest at the bottom.

use super::{sig, Theme};
use crate::app::App;
use crate::engine::messages::Level;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};
use ratatui::Frame;

pub fn draw(f: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let block = Block::bordered().title(Span::styled(" Messages ", theme.title()));
    let height = block.inner(area).height as usize;
    let lines: Vec<Line> = app
        .messages
        .iter()
        .skip(app.messages.len().saturating_sub(height))
        .map(|m| {
            let (tag, style) = match m.level {
                Level::Info => ("", theme.value()),
                Level::Warning => ("warning: ", theme.warning()),
                Level::Error => ("error: ", theme.error()),
            };
            Line::from(vec![
                Span::styled(format!("t={:<8} ", sig(m.time, 4)), theme.dim()),
                Span::styled(format!("{tag}{}", m.text), style),
            ])
        })
        .collect();
    let paragraph = if lines.is_empty() {
        Paragraph::new(Span::styled("no messages", theme.dim()))
    } else {
        Paragraph::new(lines)
    };
    f.render_widget(paragraph.block(block), area);
}
