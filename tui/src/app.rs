//! State of `sphgas watch` and its update: keys become [`Action`]s, actions
//! change the [`App`] and yield [`Control`]s for the engine, and the engine's
//! hand-overs are folded in by [`App::receive`]. No terminal here: every
//! function is plain and tested as such.

use crate::engine::messages::{Control, EngineState, Frame, Level, Message, Outbox};
use crate::metrics::disk::{DiskInfo, DiskTotals};
use crate::metrics::{relative_change, riemann};
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use sphgas::exact::{specific_internal_energy, RiemannSolution, State};
use sphgas::{L1Errors, Scene, Snapshot, TimestepLimiter, Totals};
use std::collections::VecDeque;
use std::time::Duration;

/// What the screen needs to know about the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInfo {
    pub name: String,
    pub dimension: usize,
    pub t_end: f64,
    /// Courant number K of eq. 22.
    pub courant: f64,
    pub gamma: f64,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// The `[disk]`, if any: the Profile view is then radial.
    pub disk: Option<DiskInfo>,
}

impl SceneInfo {
    pub fn of(scene: &Scene) -> Self {
        SceneInfo {
            name: scene.name.clone().unwrap_or_else(|| "(unnamed)".into()),
            dimension: scene.dimension,
            t_end: scene.t_end,
            courant: scene.scheme.courant,
            gamma: scene.gas.gamma,
            lo: scene.domain.lo.clone(),
            hi: scene.domain.hi.clone(),
            disk: DiskInfo::of(scene),
        }
    }

    /// The field's symbol: the density of a 2D disk is its surface density Σ.
    pub fn symbol(&self, field: Field) -> &'static str {
        match field {
            Field::Density if self.disk.is_some() && self.dimension == 2 => "Σ",
            _ => field.symbol(),
        }
    }

    /// The fields `f` cycles through: a disk shows v_φ where others show v_x.
    pub fn fields(&self) -> [Field; 4] {
        match &self.disk {
            Some(d) => [
                Field::Density,
                Field::Pressure,
                Field::Rotation { centre: d.centre },
                Field::Energy,
            ],
            None => Field::ALL,
        }
    }
}

/// The quantity drawn against x or R (and in the map).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field {
    Density,
    Pressure,
    VelocityX,
    /// v_φ about `centre` in the x–y plane (disk scenes, instead of v_x).
    Rotation {
        centre: [f64; 2],
    },
    Energy,
}

impl Field {
    pub const ALL: [Field; 4] = [
        Field::Density,
        Field::Pressure,
        Field::VelocityX,
        Field::Energy,
    ];

    /// The field after this one in `fields` (the first if it is not there).
    pub fn next(self, fields: &[Field]) -> Field {
        let k = fields.iter().position(|&f| f == self);
        fields[k.map_or(0, |k| (k + 1) % fields.len())]
    }
    pub fn symbol(self) -> &'static str {
        match self {
            Field::Density => "ρ",
            Field::Pressure => "p",
            Field::VelocityX => "v_x",
            Field::Rotation { .. } => "v_φ",
            Field::Energy => "e",
        }
    }
    /// The value of particle `k` of a snapshot.
    pub fn of(self, s: &Snapshot, k: usize) -> f64 {
        match self {
            Field::Density => s.density[k],
            Field::Pressure => s.pressure[k],
            Field::VelocityX => s.v(k, 0),
            Field::Rotation { centre } => s.rotation_speed(k, centre),
            Field::Energy => s.internal_energy[k],
        }
    }
    /// The value in an exact (1D Riemann) state; v_φ has none.
    pub fn of_exact(self, s: &State, gamma: f64) -> Option<f64> {
        Some(match self {
            Field::Density => s.density,
            Field::Pressure => s.pressure,
            Field::VelocityX => s.velocity,
            Field::Rotation { .. } => return None,
            Field::Energy => specific_internal_energy(s, gamma),
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The field against x.
    Profile,
    /// The field over the x–y plane (2D/3D).
    Map,
}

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

/// The caps `+` and `-` step through; beyond the last, no cap.
pub const STEPS_PER_FRAME: [u32; 10] = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000];

/// One more step of `+`.
pub fn faster(cap: Option<u32>) -> Option<u32> {
    let n = cap?;
    STEPS_PER_FRAME.iter().copied().find(|&l| l > n)
}

/// One step of `-`; from no cap, the largest cap below what the engine does
/// now (`measured` steps per frame), so the first `-` is felt.
pub fn slower(cap: Option<u32>, measured: Option<f64>) -> Option<u32> {
    let below = |n: f64| {
        STEPS_PER_FRAME
            .iter()
            .rev()
            .copied()
            .find(|&l| (l as f64) < n)
            .unwrap_or(1)
    };
    Some(match cap {
        Some(n) => below(n as f64),
        None => below(measured.unwrap_or(f64::INFINITY)),
    })
}

/// Drift of the conserved totals since the start of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drift {
    /// (M − M0)/M0.
    pub mass: f64,
    /// |P − P0|: the seed tube starts at rest, so absolute.
    pub momentum: f64,
    /// (E − E0)/E0.
    pub energy: f64,
}

pub fn drift(start: &Totals, now: &Totals) -> Drift {
    let dp = (0..3)
        .map(|a| (now.momentum[a] - start.momentum[a]).powi(2))
        .sum::<f64>()
        .sqrt();
    Drift {
        mass: relative_change(start.mass, now.mass),
        momentum: dp,
        energy: relative_change(start.energy(), now.energy()),
    }
}

/// One hand-over, for the running rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub wall: f64,
    pub time: f64,
    pub steps: u64,
    pub particle_steps: u64,
}

/// Rates over the recent hand-overs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    pub steps_per_second: f64,
    pub particle_steps_per_second: f64,
    /// Simulated time per wall second.
    pub sim_time_per_second: f64,
}

/// Rates are taken over about this much running time.
pub const RATE_WINDOW: f64 = 3.0;

/// Rates from the oldest to the newest sample; `None` until time has run.
pub fn rates(samples: &VecDeque<Sample>) -> Option<Rates> {
    let (a, b) = (samples.front()?, samples.back()?);
    let dw = b.wall - a.wall;
    if dw <= 1e-6 {
        return None;
    }
    Some(Rates {
        steps_per_second: (b.steps - a.steps) as f64 / dw,
        particle_steps_per_second: (b.particle_steps - a.particle_steps) as f64 / dw,
        sim_time_per_second: (b.time - a.time) / dw,
    })
}

/// Wall seconds to t_end at the current rate.
pub fn eta(time: f64, t_end: f64, rates: Option<&Rates>) -> Option<f64> {
    let r = rates?;
    if time >= t_end {
        return Some(0.0);
    }
    (r.sim_time_per_second > 0.0).then(|| (t_end - time) / r.sim_time_per_second)
}

/// `h:mm:ss`, `m:ss` or `12.3 s`.
pub fn format_duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "—".into();
    }
    if seconds < 60.0 {
        return format!("{seconds:.1} s");
    }
    let s = seconds.round() as u64;
    let (h, m, s) = (s / 3600, (s / 60) % 60, s % 60);
    if h > 0 {
        format!("{h}:{m:02}:{s:02}")
    } else {
        format!("{m}:{s:02}")
    }
}

/// Everything the Stats panel shows, derived from the state.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    pub time: f64,
    pub t_end: f64,
    pub step: u64,
    pub state: EngineState,
    pub dt: Option<f64>,
    pub limiter: Option<TimestepLimiter>,
    pub dt_force: Option<f64>,
    pub dt_courant: Option<f64>,
    pub courant: f64,
    pub max_mu: Option<f64>,
    pub max_signal_speed: Option<f64>,
    pub particles: usize,
    pub walls: usize,
    pub created: u64,
    pub removed: u64,
    pub drift: Option<Drift>,
    pub rates: Option<Rates>,
    pub eta: Option<f64>,
    pub l1: Option<L1Errors>,
    pub steps_per_frame: Option<u32>,
    pub disk: Option<DiskStats>,
}

/// The Stats panel's rows of a disk scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskStats {
    /// (L_z − L_z0)/|L_z0| since the start of the run.
    pub angular_momentum: Option<f64>,
    /// Share of the disk's initial mass still inside R_max.
    pub mass_within: f64,
}

/// Warn once per run when |ΔE/E| passes this.
pub const ENERGY_DRIFT_WARNING: f64 = 1e-3;
/// Messages kept.
pub const MESSAGES_KEPT: usize = 200;
/// Δt values kept for the sparkline.
pub const DT_HISTORY: usize = 1024;

pub struct App {
    pub scene: SceneInfo,
    pub exact: Option<RiemannSolution>,
    /// False with NO_COLOR.
    pub color: bool,
    pub field: Field,
    pub view: View,
    pub help: bool,
    /// What the user asked for; the engine's state is in the frame.
    pub paused: bool,
    pub steps_per_frame: Option<u32>,
    /// The engine's hand-over interval (for the steps a frame holds).
    pub interval: Duration,
    /// The latest hand-over.
    pub frame: Option<Frame>,
    /// Totals at the start of the run.
    pub start: Option<Totals>,
    /// L_z and mass inside R_max (disk scenes) at the start of the run and now.
    pub disk_start: Option<DiskTotals>,
    pub disk_now: Option<DiskTotals>,
    pub l1: Option<L1Errors>,
    pub dt_history: VecDeque<f64>,
    pub samples: VecDeque<Sample>,
    pub messages: VecDeque<Message>,
    pub quit: bool,
    energy_warned: bool,
}

impl App {
    pub fn new(scene: SceneInfo, exact: Option<RiemannSolution>, color: bool) -> Self {
        App {
            scene,
            exact,
            color,
            field: Field::Density,
            view: View::Profile,
            help: false,
            paused: false,
            steps_per_frame: None,
            interval: Duration::from_millis(100),
            frame: None,
            start: None,
            disk_start: None,
            disk_now: None,
            l1: None,
            dt_history: VecDeque::new(),
            samples: VecDeque::new(),
            messages: VecDeque::new(),
            quit: false,
            energy_warned: false,
        }
    }

    /// The engine's state, once it has handed over a frame.
    pub fn state(&self) -> Option<EngineState> {
        self.frame.as_ref().map(|f| f.state)
    }

    fn note(&mut self, level: Level, text: impl Into<String>) {
        let time = self.frame.as_ref().map_or(0.0, |f| f.time);
        self.push_message(Message {
            level,
            time,
            text: text.into(),
        });
    }

    fn push_message(&mut self, m: Message) {
        if self.messages.len() >= MESSAGES_KEPT {
            self.messages.pop_front();
        }
        self.messages.push_back(m);
    }

    fn over(&self) -> bool {
        matches!(
            self.state(),
            Some(EngineState::Finished | EngineState::Failed)
        )
    }

    /// Apply an action; returns what the engine must be told.
    pub fn update(&mut self, action: Action) -> Vec<Control> {
        match action {
            Action::TogglePause => {
                if self.over() {
                    self.note(Level::Info, "the run is over: r restarts it");
                    return vec![];
                }
                self.paused = !self.paused;
                vec![Control::SetPaused(self.paused)]
            }
            Action::Step => {
                if self.over() {
                    self.note(Level::Info, "the run is over: r restarts it");
                    return vec![];
                }
                self.paused = true;
                vec![Control::Step]
            }
            Action::NextField => {
                self.field = self.field.next(&self.scene.fields());
                vec![]
            }
            Action::ToggleMap => {
                if self.scene.dimension < 2 {
                    self.note(Level::Info, "the map needs a 2D or 3D scene");
                } else {
                    self.view = match self.view {
                        View::Profile => View::Map,
                        View::Map => View::Profile,
                    };
                }
                vec![]
            }
            Action::Faster => {
                self.steps_per_frame = faster(self.steps_per_frame);
                vec![Control::SetStepsPerFrame(self.steps_per_frame)]
            }
            Action::Slower => {
                let measured =
                    rates(&self.samples).map(|r| r.steps_per_second * self.interval.as_secs_f64());
                self.steps_per_frame = slower(self.steps_per_frame, measured);
                vec![Control::SetStepsPerFrame(self.steps_per_frame)]
            }
            Action::Restart => vec![Control::Restart],
            Action::WriteSnapshot => vec![Control::WriteSnapshot],
            Action::ToggleHelp => {
                self.help = !self.help;
                vec![]
            }
            Action::Quit => {
                self.quit = true;
                vec![Control::Quit]
            }
        }
    }

    /// Fold in what the engine handed over.
    pub fn receive(&mut self, outbox: Outbox) {
        for m in outbox.messages {
            self.push_message(m);
        }
        let Some(frame) = outbox.frame else {
            // Δt values always come with a frame (they are pushed before it).
            self.push_dts(&outbox.dts);
            return;
        };
        let new_run = self.frame.as_ref().map_or(true, |f| f.run != frame.run);
        if new_run {
            self.start = Some(frame.totals);
            self.dt_history.clear();
            self.samples.clear();
            self.energy_warned = false;
        }
        self.disk_now = self.scene.disk.as_ref().map(|d| d.totals(&frame.snapshot));
        if new_run {
            self.disk_start = self.disk_now;
        }
        self.push_dts(&outbox.dts);
        self.l1 = self.exact.as_ref().map(|e| riemann::l1(&frame.snapshot, e));
        let sample = Sample {
            wall: frame.stats.wall,
            time: frame.time,
            steps: frame.stats.steps,
            particle_steps: frame.stats.particle_steps,
        };
        if self.samples.back().map_or(true, |s| sample.wall > s.wall) {
            self.samples.push_back(sample);
        }
        while self.samples.len() > 2 && sample.wall - self.samples[1].wall >= RATE_WINDOW {
            self.samples.pop_front();
        }
        if let Some(start) = &self.start {
            let d = drift(start, &frame.totals);
            if !self.energy_warned && d.energy.abs() > ENERGY_DRIFT_WARNING {
                self.energy_warned = true;
                self.frame = Some(frame);
                self.note(
                    Level::Warning,
                    format!(
                        "total energy drifted by {:.2e} (relative) since t = 0",
                        d.energy
                    ),
                );
                return;
            }
        }
        self.frame = Some(frame);
    }

    fn push_dts(&mut self, dts: &[f64]) {
        for &dt in dts {
            if self.dt_history.len() >= DT_HISTORY {
                self.dt_history.pop_front();
            }
            self.dt_history.push_back(dt);
        }
    }

    /// The numbers of the Stats panel (`None` before the first frame).
    pub fn stats(&self) -> Option<Stats> {
        let f = self.frame.as_ref()?;
        let last = f.stats.last;
        let r = rates(&self.samples);
        Some(Stats {
            time: f.time,
            t_end: self.scene.t_end,
            step: f.steps,
            state: f.state,
            dt: last.map(|i| i.dt),
            limiter: last.map(|i| i.limiter),
            dt_force: last.map(|i| i.dt_force),
            dt_courant: last.map(|i| i.dt_courant),
            courant: self.scene.courant,
            max_mu: last.map(|i| i.max_mu),
            max_signal_speed: last.map(|i| i.max_signal_speed),
            particles: f.snapshot.len(),
            walls: f.wall_count,
            created: f.created,
            removed: f.removed,
            drift: self.start.as_ref().map(|s| drift(s, &f.totals)),
            rates: r,
            eta: eta(f.time, self.scene.t_end, r.as_ref()),
            l1: self.l1,
            steps_per_frame: self.steps_per_frame,
            disk: self.disk_stats(),
        })
    }

    fn disk_stats(&self) -> Option<DiskStats> {
        let (disk, now) = (self.scene.disk.as_ref()?, self.disk_now?);
        Some(DiskStats {
            angular_momentum: self
                .disk_start
                .map(|s| relative_change(s.angular_momentum, now.angular_momentum)),
            mass_within: disk.mass_fraction(&now),
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::metrics::RunStats;
    use crate::scene::tests::small_scene;
    use ratatui::crossterm::event::KeyEventState;
    use sphgas::Simulation;

    fn key(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    /// The frame the engine would hand over of `sim` (run 0).
    pub fn sim_frame(sim: &dyn Simulation, stats: RunStats, state: EngineState) -> Frame {
        Frame {
            run: 0,
            snapshot: sim.snapshot(),
            totals: sim.totals(),
            wall_count: sim.wall_count(),
            steps: sim.steps(),
            time: sim.time(),
            state,
            stats,
            created: 0,
            removed: 0,
        }
    }

    /// An App fed with frames of a real 1D run stepped `steps` times.
    pub fn stepped_app(n: usize, steps: u64) -> App {
        let scene = small_scene(n);
        let exact = crate::metrics::riemann::exact_solution(&scene).unwrap();
        let mut sim = crate::scene::build_sim(&scene, 1).unwrap();
        let mut app = App::new(SceneInfo::of(&scene), exact, true);
        app.receive(Outbox {
            frame: Some(sim_frame(
                sim.as_ref(),
                RunStats::default(),
                EngineState::Running,
            )),
            ..Default::default()
        });
        let mut stats = RunStats::default();
        let mut dts = vec![];
        for _ in 0..steps {
            let info = sim.step_until(scene.t_end).unwrap();
            stats.record(&info);
            dts.push(info.dt);
        }
        stats.wall = 0.5;
        app.receive(Outbox {
            frame: Some(sim_frame(sim.as_ref(), stats, EngineState::Running)),
            dts,
            messages: vec![Message {
                level: Level::Warning,
                time: sim.time(),
                text: "a test warning".into(),
            }],
        });
        app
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

    #[test]
    fn pause_step_restart_snapshot_quit() {
        let mut app = stepped_app(100, 3);
        assert_eq!(
            app.update(Action::TogglePause),
            vec![Control::SetPaused(true)]
        );
        assert!(app.paused);
        assert_eq!(
            app.update(Action::TogglePause),
            vec![Control::SetPaused(false)]
        );
        assert!(!app.paused);
        assert_eq!(app.update(Action::Step), vec![Control::Step]);
        assert!(app.paused, "n pauses");
        assert_eq!(app.update(Action::Restart), vec![Control::Restart]);
        assert!(app.paused, "a restart keeps the pause");
        assert_eq!(
            app.update(Action::WriteSnapshot),
            vec![Control::WriteSnapshot]
        );
        assert!(!app.quit);
        assert_eq!(app.update(Action::Quit), vec![Control::Quit]);
        assert!(app.quit);
    }

    #[test]
    fn a_finished_run_ignores_pause_and_step() {
        let mut app = stepped_app(100, 1);
        app.frame.as_mut().unwrap().state = EngineState::Finished;
        let before = app.messages.len();
        assert!(app.update(Action::TogglePause).is_empty());
        assert!(app.update(Action::Step).is_empty());
        assert_eq!(app.messages.len(), before + 2);
        assert!(app.messages.back().unwrap().text.contains("r restarts"));
        assert_eq!(app.update(Action::Restart), vec![Control::Restart]);
    }

    #[test]
    fn fields_cycle_and_map_needs_2d() {
        let mut app = stepped_app(100, 1);
        let mut seen = vec![app.field];
        for _ in 0..4 {
            assert!(app.update(Action::NextField).is_empty());
            seen.push(app.field);
        }
        assert_eq!(
            seen,
            [
                Field::Density,
                Field::Pressure,
                Field::VelocityX,
                Field::Energy,
                Field::Density
            ]
        );
        assert!(app.update(Action::ToggleMap).is_empty());
        assert_eq!(app.view, View::Profile, "1D has no map");
        assert!(app.messages.back().unwrap().text.contains("2D or 3D"));
        app.scene.dimension = 2;
        app.update(Action::ToggleMap);
        assert_eq!(app.view, View::Map);
        app.update(Action::ToggleMap);
        assert_eq!(app.view, View::Profile);
    }

    /// The galactic disk example's SceneInfo (its disk: Σ₀ = 1, L = 1,
    /// R_max = 5 about the origin).
    pub fn disk_scene_info() -> SceneInfo {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../examples/scenes/galactic_disk.toml");
        SceneInfo::of(&Scene::from_file(&path).unwrap())
    }

    /// A frame of run `run` holding `snapshot` (totals of its mass only).
    pub fn frame_of(snapshot: Snapshot, run: u32) -> Frame {
        Frame {
            run,
            totals: Totals {
                mass: snapshot.mass.iter().sum(),
                ..Default::default()
            },
            wall_count: 0,
            steps: 0,
            time: snapshot.time,
            state: EngineState::Paused,
            stats: RunStats::default(),
            created: 0,
            removed: 0,
            snapshot,
        }
    }

    #[test]
    fn a_disk_cycles_through_v_phi_and_calls_its_density_sigma() {
        let mut info = disk_scene_info();
        assert_eq!(info.symbol(Field::Density), "Σ");
        assert_eq!(info.symbol(Field::Pressure), "p");
        let mut app = App::new(info.clone(), None, true);
        let mut seen = vec![app.field];
        for _ in 0..4 {
            app.update(Action::NextField);
            seen.push(app.field);
        }
        let rotation = Field::Rotation { centre: [0.0, 0.0] };
        assert_eq!(
            seen,
            [
                Field::Density,
                Field::Pressure,
                rotation,
                Field::Energy,
                Field::Density
            ]
        );
        assert_eq!(rotation.symbol(), "v_φ");
        // A 3D disk's density is a volume density.
        info.dimension = 3;
        assert_eq!(info.symbol(Field::Density), "ρ");
        // Without a disk, v_x and ρ as before.
        let tube = SceneInfo::of(&small_scene(100));
        assert_eq!(tube.fields(), Field::ALL);
        assert_eq!(tube.symbol(Field::Density), "ρ");
    }

    #[test]
    fn disk_stats_follow_l_z_and_the_mass_inside_r_max() {
        use crate::metrics::disk::tests::snapshot;
        // Four particles of mass 0.5 turning at v_φ = 1 on R = 2 about the
        // origin: L_z = 4 · 0.5 · 2 · 1 = 4.
        let ring = |v: f64, out: f64| {
            snapshot(&[
                [2.0 + out, 0.0, 0.0, v, 0.5, 1.0],
                [0.0, 2.0, -v, 0.0, 0.5, 1.0],
                [-2.0, 0.0, 0.0, -v, 0.5, 1.0],
                [0.0, -2.0, v, 0.0, 0.5, 1.0],
            ])
        };
        let mut app = App::new(disk_scene_info(), None, true);
        assert_eq!(app.stats(), None);
        app.receive(Outbox {
            frame: Some(frame_of(ring(1.0, 0.0), 0)),
            ..Default::default()
        });
        let disk_mass = app.scene.disk.as_ref().unwrap().profile.total_mass();
        let d = app.stats().unwrap().disk.unwrap();
        assert_eq!(d.angular_momentum, Some(0.0));
        assert!((d.mass_within - 2.0 / disk_mass).abs() < 1e-15);
        // The first particle moves out to R = 6 at v_y = 1.1 and the others
        // speed up too: L_z = 0.5 (6 · 1.1 + 3 · 2 · 1.1) = 6.6.
        app.receive(Outbox {
            frame: Some(frame_of(ring(1.1, 4.0), 0)),
            ..Default::default()
        });
        assert_eq!(app.disk_start.unwrap().angular_momentum, 4.0);
        let d = app.stats().unwrap().disk.unwrap();
        assert!((d.angular_momentum.unwrap() - 0.65).abs() < 1e-12, "{d:?}");
        assert!((d.mass_within - 1.5 / disk_mass).abs() < 1e-15);
        // A restart measures from its own start.
        app.receive(Outbox {
            frame: Some(frame_of(ring(1.1, 4.0), 1)),
            ..Default::default()
        });
        assert_eq!(
            app.stats().unwrap().disk.unwrap().angular_momentum,
            Some(0.0)
        );
        // No disk, no disk rows.
        assert_eq!(stepped_app(100, 1).stats().unwrap().disk, None);
    }

    #[test]
    fn help_toggles() {
        let mut app = stepped_app(100, 1);
        assert!(app.update(Action::ToggleHelp).is_empty());
        assert!(app.help);
        app.update(Action::ToggleHelp);
        assert!(!app.help);
    }

    #[test]
    fn steps_per_frame_levels() {
        assert_eq!(faster(None), None);
        assert_eq!(faster(Some(1)), Some(2));
        assert_eq!(faster(Some(3)), Some(5));
        assert_eq!(faster(Some(1000)), None);
        assert_eq!(slower(Some(1000), None), Some(500));
        assert_eq!(slower(Some(2), None), Some(1));
        assert_eq!(slower(Some(1), None), Some(1));
        // From no cap: just below what the engine does now.
        assert_eq!(slower(None, Some(180.0)), Some(100));
        assert_eq!(slower(None, Some(2.4)), Some(2));
        assert_eq!(slower(None, Some(0.5)), Some(1));
        assert_eq!(slower(None, None), Some(1000));

        let mut app = stepped_app(100, 2);
        // 2 steps in 0.5 s of running: 4 steps/s, 0.4 steps per 100 ms frame.
        assert_eq!(
            app.update(Action::Slower),
            vec![Control::SetStepsPerFrame(Some(1))]
        );
        assert_eq!(
            app.update(Action::Faster),
            vec![Control::SetStepsPerFrame(Some(2))]
        );
        for _ in 0..20 {
            app.update(Action::Faster);
        }
        assert_eq!(app.steps_per_frame, None);
    }

    #[test]
    fn stats_of_a_real_run() {
        let app = stepped_app(200, 5);
        let s = app.stats().unwrap();
        assert_eq!(s.step, 5);
        assert_eq!(s.particles, 200);
        assert!(s.walls > 0);
        assert!(s.time > 0.0 && s.t_end == 0.3);
        assert_eq!(s.courant, 0.3);
        assert!(s.dt.unwrap() > 0.0);
        let limiter = s.limiter.unwrap();
        let (d1, d2) = (s.dt_force.unwrap(), s.dt_courant.unwrap());
        // dt = K min(Δt1, Δt2), and the limiter names the smaller.
        assert!((s.dt.unwrap() - 0.3 * d1.min(d2)).abs() <= 1e-12 * s.dt.unwrap());
        assert_eq!(
            limiter,
            if d1 < d2 {
                TimestepLimiter::Force
            } else {
                TimestepLimiter::Courant
            }
        );
        assert!(s.max_signal_speed.unwrap() > 1.0);
        let d = s.drift.unwrap();
        assert!(d.mass.abs() < 1e-13 && d.energy.abs() < 1e-4, "{d:?}");
        // The walls push the gas: dP/dt = p_left − p_right = 0.9 until the
        // waves reach them, so the momentum "drift" is physics here.
        let expected = 0.9 * s.time;
        assert!(
            (d.momentum - expected).abs() < 0.2 * expected,
            "{d:?} vs {expected}"
        );
        let r = s.rates.unwrap();
        assert!((r.steps_per_second - 10.0).abs() < 1e-9, "5 steps in 0.5 s");
        assert!((r.particle_steps_per_second - 2000.0).abs() < 1e-6);
        assert!(s.eta.unwrap() > 0.0);
        let l1 = s.l1.unwrap();
        assert!(l1.count > 0 && l1.density > 0.0 && l1.density < 0.1);
        assert_eq!(app.dt_history.len(), 5);
        assert_eq!(app.messages.back().unwrap().text, "a test warning");
    }

    #[test]
    fn a_new_run_resets_the_history() {
        let mut app = stepped_app(100, 3);
        assert_eq!(app.dt_history.len(), 3);
        let mut frame = app.frame.clone().unwrap();
        frame.run = 1;
        frame.steps = 0;
        frame.stats = RunStats::default();
        frame.totals.internal_energy *= 2.0;
        app.receive(Outbox {
            frame: Some(frame),
            ..Default::default()
        });
        assert!(app.dt_history.is_empty());
        assert_eq!(app.samples.len(), 1);
        assert_eq!(app.stats().unwrap().drift.unwrap().energy, 0.0);
    }

    #[test]
    fn energy_drift_warns_once() {
        let mut app = stepped_app(100, 1);
        for _ in 0..2 {
            let mut frame = app.frame.clone().unwrap();
            frame.totals.internal_energy *= 1.01;
            frame.stats.wall += 0.1;
            app.receive(Outbox {
                frame: Some(frame),
                ..Default::default()
            });
        }
        let warnings = app
            .messages
            .iter()
            .filter(|m| m.text.contains("total energy drifted"))
            .count();
        assert_eq!(warnings, 1);
    }

    #[test]
    fn drift_rates_eta_and_durations() {
        let a = Totals {
            mass: 2.0,
            momentum: [0.0; 3],
            kinetic_energy: 0.0,
            internal_energy: 4.0,
            wall_energy: 0.0,
            potential_energy: 0.0,
        };
        let b = Totals {
            mass: 2.0,
            momentum: [3e-3, 4e-3, 0.0],
            kinetic_energy: 0.5,
            internal_energy: 3.5,
            wall_energy: 0.004,
            potential_energy: 0.0,
        };
        let d = drift(&a, &b);
        assert_eq!(d.mass, 0.0);
        assert!((d.momentum - 5e-3).abs() < 1e-15);
        assert!((d.energy - 1e-3).abs() < 1e-12);

        let mut s = VecDeque::new();
        assert_eq!(rates(&s), None);
        s.push_back(Sample {
            wall: 1.0,
            time: 0.1,
            steps: 100,
            particle_steps: 100_000,
        });
        assert_eq!(rates(&s), None);
        s.push_back(Sample {
            wall: 3.0,
            time: 0.2,
            steps: 300,
            particle_steps: 300_000,
        });
        let r = rates(&s).unwrap();
        assert_eq!(r.steps_per_second, 100.0);
        assert_eq!(r.particle_steps_per_second, 100_000.0);
        assert!((r.sim_time_per_second - 0.05).abs() < 1e-12);
        assert!((eta(0.2, 0.3, Some(&r)).unwrap() - 2.0).abs() < 1e-9);
        assert_eq!(eta(0.3, 0.3, Some(&r)), Some(0.0));
        assert_eq!(eta(0.2, 0.3, None), None);

        assert_eq!(format_duration(12.34), "12.3 s");
        assert_eq!(format_duration(62.0), "1:02");
        assert_eq!(format_duration(3725.0), "1:02:05");
        assert_eq!(format_duration(f64::INFINITY), "—");
    }
}
