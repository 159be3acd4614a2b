//! The keys of `sphgas watch`: the [`Action`] each one asks for, and the table
//! the help shows.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// What a key asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    TogglePause,
    Step,
    NextField,
    ToggleMap,
    Faster,
    Slower,
    Restart,
    WriteSnapshot,
    ToggleHelp,
    Quit,
}

/// The key bindings (shown by `?`).
pub const KEYS: [(&str, &str); 10] = [
    ("space", "pause / resume"),
    ("n", "one step (pauses)"),
    ("f", "next field: ρ, p, v_x (disk: v_φ), e"),
    ("m", "density map / profile (2D, 3D)"),
    ("+ -", "more / fewer steps per frame"),
    ("r", "restart from t = 0"),
    ("s", "write a snapshot CSV"),
    ("?", "this help"),
    ("q Esc", "quit"),
    ("Ctrl-C", "quit"),
];

/// The action of a key press; `None` for keys that do nothing. With the help
/// open, Esc closes it instead of quitting.
pub fn action_for_key(key: KeyEvent, help_open: bool) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return match key.code {
            KeyCode::Char('c') | KeyCode::Char('C') => Some(Action::Quit),
            _ => None,
        };
    }
    Some(match key.code {
        KeyCode::Char(' ') => Action::TogglePause,
        KeyCode::Char('n') => Action::Step,
        KeyCode::Char('f') => Action::NextField,
        KeyCode::Char('m') => Action::ToggleMap,
        KeyCode::Char('+') | KeyCode::Char('=') => Action::Faster,
        KeyCode::Char('-') | KeyCode::Char('_') => Action::Slower,
        KeyCode::Char('r') => Action::Restart,
        KeyCode::Char('s') => Action::WriteSnapshot,
        KeyCode::Char('?') | KeyCode::Char('h') => Action::ToggleHelp,
        KeyCode::Esc if help_open => Action::ToggleHelp,
        KeyCode::Char('q') | KeyCode::Esc => Action::Quit,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::crossterm::event::KeyEventState;

    fn key(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    #[test]
    fn keys_map_to_actions() {
        let cases = [
            (KeyCode::Char(' '), Action::TogglePause),
            (KeyCode::Char('n'), Action::Step),
            (KeyCode::Char('f'), Action::NextField),
            (KeyCode::Char('m'), Action::ToggleMap),
            (KeyCode::Char('+'), Action::Faster),
            (KeyCode::Char('='), Action::Faster),
            (KeyCode::Char('-'), Action::Slower),
            (KeyCode::Char('r'), Action::Restart),
            (KeyCode::Char('s'), Action::WriteSnapshot),
            (KeyCode::Char('?'), Action::ToggleHelp),
            (KeyCode::Char('q'), Action::Quit),
            (KeyCode::Esc, Action::Quit),
        ];
        for (code, action) in cases {
            assert_eq!(action_for_key(key(code), false), Some(action), "{code:?}");
        }
        let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
        assert_eq!(action_for_key(ctrl_c, false), Some(Action::Quit));
        assert_eq!(action_for_key(ctrl_c, true), Some(Action::Quit));
        // Esc closes the help first; q always quits.
        assert_eq!(
            action_for_key(key(KeyCode::Esc), true),
            Some(Action::ToggleHelp)
        );
        assert_eq!(
            action_for_key(key(KeyCode::Char('q')), true),
            Some(Action::Quit)
        );
        // Other keys and releases do nothing.
        assert_eq!(action_for_key(key(KeyCode::Char('x')), false), None);
        assert_eq!(action_for_key(key(KeyCode::Enter), false), None);
        let release = KeyEvent {
            code: KeyCode::Char('q'),
            modifiers: KeyModifiers::NONE,
            kind: KeyEventKind::Release,
            state: KeyEventState::NONE,
        };
        assert_eq!(action_for_key(release, false), None);
    }
}
