//! The engine thread: it steps the simulation at full speed and hands over
//! [`Frame`]s; [`Worker`] is the screen's handle on it.

use super::messages::{Control, EngineState, Frame, Level, Message, Outbox, DT_KEEP};
use crate::formats::{provenance, write_snapshot, Format};
use crate::metrics::RunStats;
use sphgas::{Simulation, StepInfo};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How a run is set up; `build` makes a fresh, prepared simulation (start and restart).
pub struct EngineConfig {
    pub build: Box<dyn Fn() -> Result<Box<dyn Simulation>, sphgas::Error> + Send>,
    pub t_end: f64,
    pub output_dir: Option<PathBuf>,
    /// The formats of the snapshots the `s` key writes.
    pub formats: Vec<Format>,
    /// The scene's name, for the snapshots' provenance.
    pub scene: String,
    /// Shortest time between two hand-overs while running.
    pub interval: Duration,
    pub start_paused: bool,
}

/// What the engine thread returns when it quits: the simulation as it was and
/// the statistics of its last run, for the summary.
pub struct Outcome {
    pub sim: Box<dyn Simulation>,
    pub stats: RunStats,
    pub state: EngineState,
    /// The error that stopped the last run, if any.
    pub error: Option<String>,
    /// Whether a snapshot file was written.
    pub wrote_snapshot: bool,
    /// Hand-overs made, and the engine thread's time spent on them (what
    /// watching costs the engine).
    pub handovers: u64,
    pub handover_seconds: f64,
}

pub struct Worker {
    pub controls: Sender<Control>,
    pub outbox: Arc<Mutex<Outbox>>,
    pub thread: JoinHandle<Outcome>,
}

impl Worker {
    /// Start the engine thread on `sim`, already built and prepared by `config.build`.
    pub fn spawn(sim: Box<dyn Simulation>, config: EngineConfig) -> std::io::Result<Worker> {
        let (controls, rx) = std::sync::mpsc::channel();
        let outbox = Arc::new(Mutex::new(Outbox::default()));
        let engine = Engine::new(sim, config, rx, outbox.clone());
        let thread = std::thread::Builder::new()
            .name("sphgas-engine".into())
            .spawn(move || engine.run())?;
        Ok(Worker {
            controls,
            outbox,
            thread,
        })
    }

    /// Take what the engine has left.
    pub fn take(&self) -> Outbox {
        std::mem::take(&mut *lock(&self.outbox))
    }

    pub fn send(&self, control: Control) {
        // If the engine is gone the screen finds out from the thread handle.
        let _ = self.controls.send(control);
    }
}

fn lock(outbox: &Mutex<Outbox>) -> std::sync::MutexGuard<'_, Outbox> {
    // A panic elsewhere must not take the hand-over down with it.
    outbox.lock().unwrap_or_else(|e| e.into_inner())
}

/// Warn about sudden Δt drops at most this often per run.
const DT_DROP_WARNINGS: u32 = 3;

struct Engine {
    config: EngineConfig,
    controls: Receiver<Control>,
    outbox: Arc<Mutex<Outbox>>,
    sim: Box<dyn Simulation>,
    run: u32,
    stats: RunStats,
    created: u64,
    removed: u64,
    state: EngineState,
    /// The user's pause, kept across restarts.
    paused: bool,
    steps_per_frame: Option<u32>,
    steps_in_frame: u32,
    /// Wall seconds of the run before `running_since`.
    wall_before: f64,
    running_since: Option<Instant>,
    next_handover: Instant,
    dt_warnings: u32,
    error: Option<String>,
    wrote_snapshot: bool,
    handovers: u64,
    handover_seconds: f64,
}

impl Engine {
    fn new(
        sim: Box<dyn Simulation>,
        config: EngineConfig,
        controls: Receiver<Control>,
        outbox: Arc<Mutex<Outbox>>,
    ) -> Self {
        let paused = config.start_paused;
        Engine {
            config,
            controls,
            outbox,
            sim,
            run: 0,
            stats: RunStats::default(),
            created: 0,
            removed: 0,
            state: EngineState::Paused,
            paused,
            steps_per_frame: None,
            steps_in_frame: 0,
            wall_before: 0.0,
            running_since: None,
            next_handover: Instant::now(),
            dt_warnings: 0,
            error: None,
            wrote_snapshot: false,
            handovers: 0,
            handover_seconds: 0.0,
        }
    }

    fn wall(&self) -> f64 {
        self.wall_before
            + self
                .running_since
                .map_or(0.0, |t| t.elapsed().as_secs_f64())
    }

    /// Move to `state`, keeping the wall clock of running time.
    fn set_state(&mut self, state: EngineState) {
        if state == EngineState::Running {
            if self.running_since.is_none() {
                self.running_since = Some(Instant::now());
            }
        } else if let Some(t) = self.running_since.take() {
            self.wall_before += t.elapsed().as_secs_f64();
        }
        self.state = state;
    }

    /// Running or paused as the user wants, unless the run is over.
    fn settle(&mut self) {
        if matches!(self.state, EngineState::Running | EngineState::Paused) {
            if self.sim.time() >= self.config.t_end {
                self.set_state(EngineState::Finished);
            } else if self.paused {
                self.set_state(EngineState::Paused);
            } else {
                self.set_state(EngineState::Running);
            }
        }
    }

    fn message(&self, level: Level, text: String) {
        lock(&self.outbox).messages.push(Message {
            level,
            time: self.sim.time(),
            text,
        });
    }

    fn handover(&mut self) {
        let started = Instant::now();
        let frame = Frame {
            run: self.run,
            snapshot: self.sim.snapshot(),
            totals: self.sim.totals(),
            wall_count: self.sim.wall_count(),
            steps: self.sim.steps(),
            time: self.sim.time(),
            state: self.state,
            stats: RunStats {
                wall: self.wall(),
                ..self.stats
            },
            created: self.created,
            removed: self.removed,
        };
        lock(&self.outbox).frame = Some(frame);
        self.steps_in_frame = 0;
        let now = Instant::now();
        self.next_handover = now + self.config.interval;
        self.handovers += 1;
        self.handover_seconds += (now - started).as_secs_f64();
    }

    fn step(&mut self) {
        let previous_dt = self.stats.last.map(|i| i.dt);
        match self.sim.step_until(self.config.t_end) {
            Ok(info) => self.record(&info, previous_dt),
            Err(e) => {
                let text = match &e {
                    sphgas::Error::Unstable { .. } => {
                        format!("{e}; run stopped, last good state shown (r restarts)")
                    }
                    _ => format!("{e}; run stopped (r restarts)"),
                };
                self.error = Some(e.to_string());
                self.message(Level::Error, text);
                self.set_state(EngineState::Failed);
            }
        }
        self.steps_in_frame += 1;
    }

    fn record(&mut self, info: &StepInfo, previous_dt: Option<f64>) {
        self.stats.record(info);
        self.created += info.created as u64;
        self.removed += info.removed as u64;
        {
            let mut out = lock(&self.outbox);
            if out.dts.len() >= DT_KEEP {
                out.dts.drain(..DT_KEEP / 2);
            }
            out.dts.push(info.dt);
        }
        if let Some(prev) = previous_dt {
            // A step shortened to land on t_end is no warning sign.
            if info.limiter != sphgas::TimestepLimiter::Output
                && info.dt < 0.1 * prev
                && self.dt_warnings < DT_DROP_WARNINGS
            {
                self.dt_warnings += 1;
                let more = if self.dt_warnings == DT_DROP_WARNINGS {
                    " (further dt warnings of this run suppressed)"
                } else {
                    ""
                };
                self.message(
                    Level::Warning,
                    format!(
                        "dt fell {:.0}× in one step: {prev:.3e} → {:.3e} ({} limited){more}",
                        prev / info.dt,
                        info.dt,
                        info.limiter.name()
                    ),
                );
            }
        }
        if info.time >= self.config.t_end {
            self.set_state(EngineState::Finished);
            self.message(
                Level::Info,
                format!(
                    "reached t_end = {} after {} steps in {:.2} s",
                    self.config.t_end,
                    self.stats.steps,
                    self.wall()
                ),
            );
        }
    }

    fn restart(&mut self) {
        match (self.config.build)() {
            Ok(sim) => {
                self.sim = sim;
                self.run += 1;
                self.stats = RunStats::default();
                self.created = 0;
                self.removed = 0;
                self.wall_before = 0.0;
                self.running_since = None;
                self.dt_warnings = 0;
                self.error = None;
                self.state = EngineState::Paused;
                lock(&self.outbox).dts.clear();
                self.message(Level::Info, "restarted from t = 0".into());
            }
            Err(e) => self.message(Level::Error, format!("restart failed: {e}")),
        }
    }

    fn write_snapshot(&mut self) {
        let Some(dir) = self.config.output_dir.clone() else {
            self.message(
                Level::Warning,
                "no snapshot written: files are off (--no-output)".into(),
            );
            return;
        };
        let stem = format!("watch_step{:07}", self.sim.steps());
        let formats = &self.config.formats;
        let result = std::fs::create_dir_all(&dir)
            .map_err(|e| format!("{}: {e}", dir.display()))
            .and_then(|()| {
                let from = provenance(&self.config.scene, self.sim.as_ref());
                write_snapshot(&dir, &stem, &self.sim.snapshot(), formats, &from)
                    .map_err(|e| e.to_string())
            });
        match result {
            Ok(files) => {
                self.wrote_snapshot = true;
                self.message(Level::Info, format!("wrote {files}"));
            }
            Err(e) => self.message(Level::Error, format!("snapshot not written: {e}")),
        }
    }

    /// Act on one control message; false means quit.
    fn handle(&mut self, control: Control) -> bool {
        match control {
            Control::SetPaused(p) => self.paused = p,
            Control::Step => {
                self.paused = true;
                self.settle();
                if self.state == EngineState::Paused {
                    self.set_state(EngineState::Running);
                    self.step();
                    self.settle();
                }
            }
            Control::SetStepsPerFrame(n) => self.steps_per_frame = n,
            Control::Restart => self.restart(),
            Control::WriteSnapshot => self.write_snapshot(),
            Control::Quit => return false,
        }
        self.settle();
        self.handover();
        true
    }

    fn frame_budget_left(&self) -> bool {
        self.steps_per_frame.is_none_or(|n| self.steps_in_frame < n)
    }

    fn run(mut self) -> Outcome {
        self.settle();
        self.handover();
        loop {
            let stepping = self.state == EngineState::Running && self.frame_budget_left();
            let control = if stepping {
                match self.controls.try_recv() {
                    Ok(c) => Some(c),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => break,
                }
            } else {
                // Paused, over, or this frame's steps done: wait for a control
                // message or the next hand-over.
                let wait = if self.state == EngineState::Running {
                    self.next_handover.saturating_duration_since(Instant::now())
                } else {
                    Duration::from_secs(3600)
                };
                match self.controls.recv_timeout(wait) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => break,
                }
            };
            if let Some(c) = control {
                if !self.handle(c) {
                    break;
                }
                continue;
            }
            if stepping {
                self.step();
                if self.state != EngineState::Running {
                    self.handover();
                    continue;
                }
            }
            if self.state == EngineState::Running && Instant::now() >= self.next_handover {
                self.handover();
            }
        }
        self.set_state(EngineState::Paused);
        let state = if self.error.is_some() {
            EngineState::Failed
        } else if self.sim.time() >= self.config.t_end {
            EngineState::Finished
        } else {
            EngineState::Paused
        };
        Outcome {
            sim: self.sim,
            stats: RunStats {
                wall: self.wall_before,
                ..self.stats
            },
            state,
            error: self.error,
            wrote_snapshot: self.wrote_snapshot,
            handovers: self.handovers,
            handover_seconds: self.handover_seconds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{build_sim, SceneSource};
    use sphgas::{Boundaries, Domain, IdealGas, SchemeConfig, Sim, Vector};

    /// A worker on the built-in 1D tube with `n` particles up to `t_end`.
    fn tube(n: usize, t_end: f64, paused: bool, output_dir: Option<PathBuf>) -> Worker {
        tube_in(n, t_end, paused, output_dir, vec![Format::Csv])
    }

    /// [`tube`] whose `s` key writes `formats`.
    fn tube_in(
        n: usize,
        t_end: f64,
        paused: bool,
        output_dir: Option<PathBuf>,
        formats: Vec<Format>,
    ) -> Worker {
        let scene = SceneSource::Builtin.load(Some(n), Some(t_end)).unwrap();
        let sim = build_sim(&scene, 1).unwrap();
        Worker::spawn(
            sim,
            EngineConfig {
                build: Box::new(move || build_sim(&scene, 1)),
                t_end,
                output_dir,
                formats,
                scene: "tube".into(),
                interval: Duration::from_millis(20),
                start_paused: paused,
            },
        )
        .unwrap()
    }

    /// What the screen would have seen.
    #[derive(Default)]
    struct Seen {
        frame: Option<Frame>,
        messages: Vec<Message>,
        dts: Vec<f64>,
    }

    /// Take hand-overs until `done` holds (10 s at most).
    #[track_caller]
    fn wait(worker: &Worker, seen: &mut Seen, done: impl Fn(&Seen) -> bool) {
        let start = Instant::now();
        loop {
            let out = worker.take();
            if out.frame.is_some() {
                seen.frame = out.frame;
            }
            seen.messages.extend(out.messages);
            seen.dts.extend(out.dts);
            if done(seen) {
                return;
            }
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "timed out; last frame: {:?}, messages: {:?}",
                seen.frame.as_ref().map(|f| (f.steps, f.state)),
                seen.messages
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    fn state(seen: &Seen) -> Option<(u64, EngineState)> {
        seen.frame.as_ref().map(|f| (f.steps, f.state))
    }

    fn quit(worker: Worker) -> Outcome {
        worker.send(Control::Quit);
        worker.thread.join().unwrap()
    }

    #[test]
    fn runs_to_t_end_at_full_speed() {
        let worker = tube(100, 0.02, false, None);
        let mut seen = Seen::default();
        wait(&worker, &mut seen, |s| {
            state(s).is_some_and(|(_, st)| st == EngineState::Finished)
        });
        let f = seen.frame.as_ref().unwrap();
        assert!((f.time - 0.02).abs() < 1e-15, "{}", f.time);
        assert_eq!(f.stats.steps, f.steps);
        assert_eq!(seen.dts.len() as u64, f.steps);
        assert!(f.stats.wall > 0.0 && f.stats.particle_steps == 100 * f.steps);
        assert_eq!(f.snapshot.len(), 100);
        assert!(seen
            .messages
            .iter()
            .any(|m| m.text.starts_with("reached t_end = 0.02")));
        let out = quit(worker);
        assert_eq!(out.state, EngineState::Finished);
        assert_eq!(out.sim.steps(), out.stats.steps);
        assert!(out.error.is_none() && !out.wrote_snapshot);
    }

    #[test]
    fn paused_steps_one_at_a_time_and_resumes() {
        // 1000 particles: long enough (≈ 1 s) to catch the run running.
        let worker = tube(1000, 0.3, true, None);
        let mut seen = Seen::default();
        wait(&worker, &mut seen, |s| {
            state(s) == Some((0, EngineState::Paused))
        });
        for k in 1..=3 {
            worker.send(Control::Step);
            wait(&worker, &mut seen, |s| {
                state(s) == Some((k, EngineState::Paused))
            });
        }
        std::thread::sleep(Duration::from_millis(60));
        wait(&worker, &mut seen, |s| {
            state(s) == Some((3, EngineState::Paused))
        });
        assert_eq!(seen.dts.len(), 3);
        worker.send(Control::SetPaused(false));
        wait(&worker, &mut seen, |s| {
            state(s).is_some_and(|(n, st)| n > 3 && st == EngineState::Running)
        });
        // n while running pauses after one more step.
        worker.send(Control::Step);
        wait(&worker, &mut seen, |s| {
            state(s).is_some_and(|(_, st)| st == EngineState::Paused)
        });
        let steps = seen.frame.as_ref().unwrap().steps;
        std::thread::sleep(Duration::from_millis(60));
        wait(&worker, &mut seen, |_| true);
        assert_eq!(
            seen.frame.as_ref().unwrap().steps,
            steps,
            "paused means paused"
        );
        quit(worker);
    }

    #[test]
    fn steps_per_frame_caps_the_steps_between_hand_overs() {
        // t_end 0.6: some 230 steps, room for the 100 after the cap.
        let worker = tube(100, 0.6, true, None);
        let mut seen = Seen::default();
        worker.send(Control::SetStepsPerFrame(Some(2)));
        worker.send(Control::SetPaused(false));
        std::thread::sleep(Duration::from_millis(300));
        wait(&worker, &mut seen, |s| state(s).is_some_and(|(n, _)| n > 0));
        let steps = seen.frame.as_ref().unwrap().steps;
        // 2 steps per 20 ms hand-over: about 30 in 300 ms, never the
        // thousands the engine does at full speed.
        assert!((4..=60).contains(&steps), "{steps} steps");
        worker.send(Control::SetStepsPerFrame(None));
        wait(&worker, &mut seen, |s| {
            state(s).is_some_and(|(n, _)| n > steps + 100)
        });
        quit(worker);
    }

    #[test]
    fn restart_starts_a_new_run_from_t_0() {
        let worker = tube(100, 0.3, false, None);
        let mut seen = Seen::default();
        wait(&worker, &mut seen, |s| {
            state(s).is_some_and(|(n, _)| n >= 5)
        });
        worker.send(Control::SetPaused(true));
        worker.send(Control::Restart);
        wait(&worker, &mut seen, |s| {
            s.frame.as_ref().is_some_and(|f| f.run == 1)
        });
        let f = seen.frame.as_ref().unwrap();
        assert_eq!((f.steps, f.time, f.state), (0, 0.0, EngineState::Paused));
        assert_eq!(f.stats, RunStats::default());
        assert!(seen
            .messages
            .iter()
            .any(|m| m.text == "restarted from t = 0"));
        quit(worker);
    }

    #[test]
    fn writes_snapshots_on_request() {
        let dir = tempfile::tempdir().unwrap();
        let out_dir = dir.path().join("snaps");
        let worker = tube(100, 0.3, true, Some(out_dir.clone()));
        let mut seen = Seen::default();
        worker.send(Control::Step);
        worker.send(Control::WriteSnapshot);
        wait(&worker, &mut seen, |s| {
            s.messages.iter().any(|m| m.text.starts_with("wrote "))
        });
        let path = out_dir.join("watch_step0000001.csv");
        let body = std::fs::read_to_string(&path).unwrap();
        let (comment, table) = body.split_once('\n').unwrap();
        assert!(
            comment.starts_with("# sphgas snapshot: t = ") && comment.contains(", dimension = 1"),
            "{comment}"
        );
        assert!(table.starts_with("id,x,vx,rho,p,e,m,h\n"));
        assert_eq!(table.lines().count(), 101);
        assert!(quit(worker).wrote_snapshot);

        let worker = tube(100, 0.3, true, None);
        worker.send(Control::WriteSnapshot);
        wait(&worker, &mut seen, |s| {
            s.messages.iter().any(|m| m.text.contains("--no-output"))
        });
        assert!(!quit(worker).wrote_snapshot);

        // --format csv,vtk: both files, both named.
        let both = dir.path().join("both");
        let worker = tube_in(
            100,
            0.3,
            true,
            Some(both.clone()),
            vec![Format::Csv, Format::Vtk],
        );
        let mut seen = Seen::default();
        worker.send(Control::WriteSnapshot);
        wait(&worker, &mut seen, |s| {
            s.messages.iter().any(|m| m.text.starts_with("wrote "))
        });
        let said = &seen
            .messages
            .iter()
            .find(|m| m.text.starts_with("wrote "))
            .unwrap()
            .text;
        assert!(
            said.contains("watch_step0000000.csv, ") && said.ends_with(".vtk"),
            "{said}"
        );
        let vtk = std::fs::read(both.join("watch_step0000000.vtk")).unwrap();
        assert_eq!(sphgas::io::read_vtk(&vtk).unwrap().points.len(), 300);
        assert!(both.join("watch_step0000000.csv").exists());
        assert!(quit(worker).wrote_snapshot);
    }

    /// The library's unstable case (tests/unstable.rs): a cold gas in fast
    /// homologous expansion drives the internal energy negative in one step.
    fn expanding_cold_gas() -> Result<Box<dyn Simulation>, sphgas::Error> {
        let mut sim = Sim::<1>::new(
            IdealGas::new(5.0 / 3.0)?,
            Domain::new(Vector::<1>::new(-1.0), Vector::<1>::new(1.0))?,
            Boundaries::default(),
            SchemeConfig::default(),
        )?;
        let n = 100;
        let dx = 2.0 / n as f64;
        for i in 0..n {
            let x = -1.0 + (i as f64 + 0.5) * dx;
            sim.add_gas(
                Vector::<1>::new(x),
                Vector::<1>::new(10.0 * x),
                dx,
                1.0,
                1e-6,
            )?;
        }
        sim.prepare()?;
        Ok(Box::new(sim))
    }

    #[test]
    fn an_unstable_step_stops_the_run_and_keeps_the_last_good_state() {
        let sim = expanding_cold_gas().unwrap();
        let before = sim.snapshot();
        let worker = Worker::spawn(
            sim,
            EngineConfig {
                build: Box::new(expanding_cold_gas),
                t_end: 1.0,
                output_dir: None,
                formats: vec![Format::Csv],
                scene: "tube".into(),
                interval: Duration::from_millis(20),
                start_paused: false,
            },
        )
        .unwrap();
        let mut seen = Seen::default();
        wait(&worker, &mut seen, |s| {
            state(s).is_some_and(|(_, st)| st == EngineState::Failed)
        });
        let f = seen.frame.as_ref().unwrap();
        assert_eq!(f.steps, 0);
        assert_eq!(f.snapshot, before, "the last good state is what is shown");
        let error = seen
            .messages
            .iter()
            .find(|m| m.level == Level::Error)
            .expect("an error message");
        assert!(
            error.text.contains("unstable step at t = 0")
                && error.text.contains("particle")
                && error.text.contains("internal_energy")
                && error.text.contains("run stopped"),
            "{}",
            error.text
        );
        // A failed run neither steps nor resumes; a restart fails the same way.
        worker.send(Control::Step);
        worker.send(Control::SetPaused(false));
        std::thread::sleep(Duration::from_millis(50));
        wait(&worker, &mut seen, |_| true);
        assert_eq!(state(&seen), Some((0, EngineState::Failed)));
        let out = quit(worker);
        assert_eq!(out.state, EngineState::Failed);
        assert!(out.error.unwrap().contains("internal_energy"));
    }
}
