//! `sphgas watch`: the live monitor. The engine steps in its own thread
//! ([`crate::engine`]); this thread owns the terminal, turns keys into
//! actions on the [`App`] and redraws at a fixed rate from the engine's
//! latest hand-over. Without a terminal, or with `--headless`, it is `run`.

use super::checkpoint::CHECKPOINT_FILE;
use super::run::{fits_in_memory, new_record, run_source, stopped_by};
use super::summary::write_summary;
use super::RunOptions;
use crate::app::keys::action_for_key;
use crate::app::{App, SceneInfo};
use crate::engine::messages::{Control, EngineState};
use crate::engine::worker::{EngineConfig, Worker};
use crate::failure::Failure;
use crate::metrics::riemann;
use crate::scene::{build_sim, SceneSource};
use crate::terminal::{self, Guard, Signals};
use crate::ui;
use clap::Args;
use ratatui::backend::Backend;
use ratatui::crossterm::event::{self, Event};
use ratatui::Terminal;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// The engine hands over at most this often while running…
pub const HANDOVER: Duration = Duration::from_millis(100);
/// …and the screen redraws at this rate (when something changed).
pub const REDRAW: Duration = Duration::from_millis(100);

#[derive(Args, Debug)]
pub struct WatchArgs {
    /// Scene file (TOML); without one, the seed's 1D shock tube (built in).
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub options: RunOptions,
    /// Behave like `run` even in a terminal.
    #[arg(long)]
    pub headless: bool,
    /// Quit when the run reaches t_end (or fails) and print the summary, as `run` does.
    #[arg(long)]
    pub exit_at_end: bool,
    /// Start paused (space starts, n steps).
    #[arg(long)]
    pub paused: bool,
    /// For the tests: panic once the first frame is drawn.
    #[arg(long, hide = true)]
    pub panic_after_first_frame: bool,
}

/// How the screen loop ended.
#[derive(Debug, PartialEq, Eq)]
enum Ended {
    Quit,
    AtEnd,
    Signal(i32),
    /// The terminal went away.
    HungUp,
    /// Some thread panicked (the hook has restored the terminal).
    Panicked,
    /// The engine thread is gone.
    EngineGone,
}

fn io_failure(what: &str) -> impl Fn(std::io::Error) -> Failure + '_ {
    move |e| Failure {
        message: format!("{what}: {e}"),
        bad_input: false,
    }
}

/// Run `watch`; returns the exit code.
pub fn watch(args: &WatchArgs) -> Result<u8, Failure> {
    let source = SceneSource::from_arg(args.scene.as_deref());
    if args.headless || !std::io::stdout().is_terminal() {
        return run_source(&source, &args.options, &Default::default());
    }
    // Everything that can be bad input fails here, before the screen changes.
    let options = &args.options;
    let scene = source.load(options.particles, options.t_end)?;
    fits_in_memory(&scene)?;
    let exact = riemann::exact_solution(&scene)?;
    let sim = build_sim(&scene, options.threads)?;
    let record = new_record(&source, options, &Default::default(), &scene, sim.as_ref())?;

    let color = std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    let mut app = App::new(SceneInfo::of(&scene), exact, color);
    app.paused = args.paused;
    app.interval = HANDOVER;
    let threads = options.threads;
    let rebuild = scene.clone();
    let config = EngineConfig {
        build: Box::new(move || build_sim(&rebuild, threads)),
        t_end: scene.t_end,
        output_dir: options.output_dir(&source),
        formats: options.formats(),
        scene: scene.name.clone().unwrap_or_default(),
        interval: HANDOVER,
        start_paused: args.paused,
    };
    let signals = Signals::register().map_err(io_failure("signal handlers"))?;
    let worker = Worker::spawn(sim, config).map_err(io_failure("engine thread"))?;

    let ended = match Guard::enter() {
        Ok(mut guard) => {
            let ended = event_loop(&mut guard.terminal, &mut app, &worker, &signals, args);
            drop(guard);
            ended
        }
        Err(e) => Err(e),
    };
    let screen_cpu = thread_cpu_seconds();
    // The terminal is itself again: stop the engine and report.
    worker.send(Control::Quit);
    let outcome = worker.thread.join();
    let ended = ended.map_err(|e| Failure {
        message: format!("terminal: {e}"),
        bad_input: false,
    });
    let Ok(mut outcome) = outcome else {
        return Err(Failure {
            message: "the engine thread panicked".into(),
            bad_input: false,
        });
    };
    let ended = ended?;
    if ended == Ended::Panicked {
        return Err(Failure {
            message: "a thread panicked".into(),
            bad_input: false,
        });
    }
    // The terminal may be gone (SIGHUP): a summary that cannot be written is no error.
    let _ = write_summary(
        &mut std::io::stdout().lock(),
        &scene,
        outcome.sim.as_ref(),
        threads,
        &outcome.stats,
        if outcome.wrote_snapshot {
            options.output_dir(&source)
        } else {
            None
        }
        .as_deref(),
        app.exact.as_ref(),
    );
    let _ = writeln!(
        std::io::stdout(),
        "watching         {} hand-overs took {:.3} s of the engine thread ({:.1} % of the run); \
         the screen thread used {:.2} s of CPU",
        outcome.handovers,
        outcome.handover_seconds,
        100.0 * outcome.handover_seconds / outcome.stats.wall.max(1e-9),
        screen_cpu
    );
    let signal = match ended {
        Ended::Signal(sig) => Some(sig),
        Ended::HungUp => Some(signal_hook::consts::SIGHUP),
        _ => None,
    };
    if let Some(signal) = signal {
        // As `run` does: the state kept in a checkpoint (and a snapshot)
        // in the output directory, to resume with `sphgas run --restart`.
        let output = options.output_dir(&source);
        if let Some(dir) = &output {
            std::fs::create_dir_all(dir).map_err(|e| Failure {
                message: format!("{}: {e}", dir.display()),
                bad_input: false,
            })?;
        }
        let checkpoint = output.as_ref().map(|d| d.join(CHECKPOINT_FILE));
        let formats = options.formats();
        let name = scene.name.clone().unwrap_or_default();
        let output = output.as_deref().map(|d| (d, &formats[..], name.as_str()));
        return stopped_by(
            signal,
            outcome.sim.as_mut(),
            &record,
            checkpoint.as_deref(),
            output,
        );
    }
    match ended {
        _ if outcome.state == EngineState::Failed => Err(Failure {
            message: outcome.error.unwrap_or_else(|| "the run failed".into()),
            bad_input: false,
        }),
        Ended::EngineGone => Err(Failure {
            message: "the engine thread stopped".into(),
            bad_input: false,
        }),
        _ => Ok(0),
    }
}

fn event_loop<B: Backend>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    worker: &Worker,
    signals: &Signals,
    args: &WatchArgs,
) -> std::io::Result<Ended> {
    let input = spawn_input()?;
    let mut next_draw = Instant::now();
    let mut dirty = true;
    loop {
        if let Some(sig) = signals.received() {
            return Ok(Ended::Signal(sig));
        }
        if terminal::panicked() {
            return Ok(Ended::Panicked);
        }
        if terminal::hung_up() {
            return Ok(Ended::HungUp);
        }
        if Instant::now() >= next_draw {
            let outbox = worker.take();
            if !outbox.is_empty() {
                app.receive(outbox);
                dirty = true;
            }
            if dirty {
                terminal.draw(|f| ui::draw(f, app))?;
                dirty = false;
            }
            next_draw = Instant::now() + REDRAW;
            if args.panic_after_first_frame && app.frame.is_some() {
                panic!("--panic-after-first-frame");
            }
            if args.exit_at_end
                && matches!(
                    app.state(),
                    Some(EngineState::Finished | EngineState::Failed)
                )
            {
                return Ok(Ended::AtEnd);
            }
            if worker.thread.is_finished() {
                return Ok(Ended::EngineGone);
            }
        }
        let timeout = next_draw
            .saturating_duration_since(Instant::now())
            .min(Duration::from_millis(50));
        let event = match input.recv_timeout(timeout) {
            Ok(event) => Some(event?),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => {
                return Err(std::io::Error::other("the input thread stopped"))
            }
        };
        if let Some(event) = event {
            match event {
                Event::Key(key) => {
                    if let Some(action) = action_for_key(key, app.help) {
                        for control in app.update(action) {
                            worker.send(control);
                        }
                        // Answer a key at once, not at the next tick.
                        dirty = true;
                        next_draw = Instant::now();
                    }
                }
                Event::Resize(..) => {
                    dirty = true;
                    next_draw = Instant::now();
                }
                _ => {}
            }
        }
        if app.quit {
            return Ok(Ended::Quit);
        }
    }
}

/// Terminal events, read in their own thread. The screen loop never blocks
/// in crossterm: once the terminal hangs up, crossterm's reader loops on
/// end-of-file without returning, and the loop must still see the hang-up
/// (and end the process, and with it this thread).
fn spawn_input() -> std::io::Result<Receiver<std::io::Result<Event>>> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("sphgas-input".into())
        .spawn(move || loop {
            let event = event::read();
            let failed = event.is_err();
            if tx.send(event).is_err() || failed {
                break;
            }
        })?;
    Ok(rx)
}

/// CPU seconds used by the calling thread.
fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid timespec to write into.
    if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}
