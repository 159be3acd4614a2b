//! The terminal of `sphgas watch`: raw mode and the alternate screen on
//! entry, and the way back out on every exit — a normal quit (the guard's
//! drop), Ctrl-C (a key in raw mode), SIGTERM/SIGINT/SIGHUP (flags the event
//! loop polls; a second signal ends the process at once), a terminal that
//! hangs up without a signal (the loop polls for that too), and a panic on any
//! thread (a hook that restores the terminal before the message is printed).

use ratatui::backend::CrosstermBackend;
use ratatui::crossterm::cursor::{Hide, Show};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{
    disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen,
};
use ratatui::Terminal;
use std::io::{Stdout, Write};
use std::mem::ManuallyDrop;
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

/// Whether the terminal has hung up: its other end is gone (SSH dropped,
/// terminal window or tmux pane closed). That does not always come with a
/// SIGHUP (a process under `sh -c` may get none), and crossterm then reads
/// end-of-file in a busy loop, so the event loop asks at every tick.
pub fn hung_up() -> bool {
    let mut fd = libc::pollfd {
        fd: libc::STDOUT_FILENO,
        events: 0,
        revents: 0,
    };
    // SAFETY: one valid pollfd, no wait.
    let n = unsafe { libc::poll(&mut fd, 1, 0) };
    n > 0 && fd.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0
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
    /// Never dropped: ratatui's drop shows the cursor and, on a terminal
    /// that has hung up, prints the failure to a stderr that is gone too.
    /// [`restore`] shows the cursor.
    pub terminal: ManuallyDrop<Terminal<CrosstermBackend<Stdout>>>,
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
            Ok(terminal) => Ok(Guard {
                terminal: ManuallyDrop::new(terminal),
            }),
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
