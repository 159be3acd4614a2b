//! The terminal of `sphgas watch`: raw mode and the alternate screen on
//! entry, and the way back out on every exit — a normal quit (the guard's
//! drop), Ctrl-C (a key in raw mode), SIGTERM/SIGINT/SIGHUP (flags the event
//! loop polls; a second signal ends the process at once), and a panic on any
//! thread (a hook that restores the terminal before the message is printed).

use ratatui::backend::CrosstermBackend;
use ratatui::crossterm::cursor::{Hide, Show};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{
    disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen,
};
use ratatui::Terminal;
use std::io::{Stdout, Write};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Once};

/// Whether the terminal is in raw mode on the alternate screen.
static ACTIVE: AtomicBool = AtomicBool::new(false);
/// Set by the panic hook: the screen loop must stop drawing.
static PANICKED: AtomicBool = AtomicBool::new(false);

/// Put the terminal back as it was; does nothing if it already is.
pub fn restore() {
    if ACTIVE.swap(false, Ordering::SeqCst) {
        let mut out = std::io::stdout();
        // The terminal may be gone (SIGHUP): nothing to do about errors here.
        let _ = execute!(out, LeaveAlternateScreen, Show);
        let _ = disable_raw_mode();
        let _ = out.flush();
    }
}

pub fn panicked() -> bool {
    PANICKED.load(Ordering::SeqCst)
}

fn install_panic_hook() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICKED.store(true, Ordering::SeqCst);
            restore();
            previous(info);
        }));
    });
}

/// Signals that ask `watch` to stop.
pub const STOP_SIGNALS: [i32; 3] = [
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGHUP,
];

/// The last stop signal received (0: none).
#[derive(Clone)]
pub struct Signals {
    received: Arc<AtomicUsize>,
    flag: Arc<AtomicBool>,
}

impl Signals {
    /// Catch the stop signals. A second one while the first is being handled
    /// ends the process at once (the terminal is restored by then).
    pub fn register() -> std::io::Result<Self> {
        let received = Arc::new(AtomicUsize::new(0));
        let flag = Arc::new(AtomicBool::new(false));
        for sig in STOP_SIGNALS {
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, flag.clone())?;
            signal_hook::flag::register(sig, flag.clone())?;
            signal_hook::flag::register_usize(sig, received.clone(), sig as usize)?;
        }
        Ok(Signals { received, flag })
    }

    /// The signal received, if any.
    pub fn received(&self) -> Option<i32> {
        if self.flag.load(Ordering::SeqCst) {
            Some(self.received.load(Ordering::SeqCst) as i32)
        } else {
            None
        }
    }
}

/// The terminal while `watch` owns it; dropping it restores the terminal.
pub struct Guard {
    pub terminal: Terminal<CrosstermBackend<Stdout>>,
}

impl Guard {
    pub fn enter() -> std::io::Result<Self> {
        install_panic_hook();
        enable_raw_mode()?;
        ACTIVE.store(true, Ordering::SeqCst);
        let setup = (|| {
            let mut out = std::io::stdout();
            execute!(out, EnterAlternateScreen, Hide)?;
            let mut terminal = Terminal::new(CrosstermBackend::new(out))?;
            terminal.clear()?;
            Ok(terminal)
        })();
        match setup {
            Ok(terminal) => Ok(Guard { terminal }),
            Err(e) => {
                restore();
                Err(e)
            }
        }
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        restore();
    }
}
