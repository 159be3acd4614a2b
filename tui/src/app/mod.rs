//! State of `sphgas watch` and its update: keys become actions ([`keys`]),
//! actions change the [`App`] and yield [`Control`]s for the engine, and the
//! engine's hand-overs are folded in by [`App::receive`]; the numbers of the
//! Stats panel are derived from the state ([`stats`]). No terminal here: every
//! function is plain and tested as such.

pub mod field;
pub mod keys;
pub mod stats;

use crate::engine::messages::{Control, EngineState, Frame, Level, Message, Outbox};
use crate::metrics::disk::{DiskReference, DiskTotals};
use crate::metrics::riemann;
use field::Field;
use keys::Action;
use sphgas::problem::{GreshoReference, RadialReference};
use sphgas::RiemannReference;
use sphgas::{L1Errors, Scene, Totals};
use stats::{drift, rates, Sample, RATE_WINDOW};
use std::collections::VecDeque;
use std::time::Duration;

/// What the screen needs to know about the scene.
#[derive(Clone, Debug)]
pub struct SceneInfo {
    pub dimension: usize,
    pub t_end: f64,
    /// Courant number K of eq. 22.
    pub courant: f64,
    pub gamma: f64,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// The `[disk]`, if any: the Profile view is then radial.
    pub disk: Option<DiskReference>,
    /// A blast's or an implosion's exact solution: the Profile view is then
    /// against r, with the solution over it.
    pub radial: Option<RadialReference>,
    /// A Gresho vortex: the Profile view is then against R, with the
    /// vortex's static profile over it.
    pub vortex: Option<GreshoReference>,
}

impl SceneInfo {
    pub fn of(scene: &Scene) -> Self {
        SceneInfo {
            dimension: scene.dimension,
            t_end: scene.t_end,
            courant: scene.scheme.courant(),
            gamma: scene.gas.gamma,
            lo: scene.domain.lo.clone(),
            hi: scene.domain.hi.clone(),
            disk: DiskReference::of(scene),
            radial: scene.radial_reference().ok().flatten(),
            vortex: scene.gresho().ok().flatten(),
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
            None if self.vortex.is_some() => {
                let centre = self.vortex.as_ref().map_or([0.0; 2], |v| v.centre);
                [
                    Field::Density,
                    Field::Pressure,
                    Field::Rotation { centre },
                    Field::Energy,
                ]
            }
            None => match &self.radial {
                Some(r) => [
                    Field::Density,
                    Field::Pressure,
                    Field::RadialVelocity {
                        centre: std::array::from_fn(|a| r.centre.get(a).copied().unwrap_or(0.0)),
                    },
                    Field::Energy,
                ],
                None => Field::ALL,
            },
        }
    }
}

/// What the main panel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The field against x.
    Profile,
    /// The field over the x–y plane (2D/3D).
    Map,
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

/// Warn once per run when |ΔE/E| passes this.
pub const ENERGY_DRIFT_WARNING: f64 = 1e-3;
/// Messages kept.
pub const MESSAGES_KEPT: usize = 200;
/// Δt values kept for the sparkline.
pub const DT_HISTORY: usize = 1024;

/// The monitor: what it shows and what it has received from the engine.
pub struct App {
    pub scene: SceneInfo,
    pub exact: Option<RiemannReference>,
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
    pub fn new(scene: SceneInfo, exact: Option<RiemannReference>, color: bool) -> Self {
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
            Action::TogglePause | Action::Step if self.over() => {
                self.note(Level::Info, "the run is over: r restarts it");
                vec![]
            }
            Action::TogglePause => {
                self.paused = !self.paused;
                vec![Control::SetPaused(self.paused)]
            }
            Action::Step => {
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
        let new_run = self.frame.as_ref().is_none_or(|f| f.run != frame.run);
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
        if self.samples.back().is_none_or(|s| sample.wall > s.wall) {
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
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::metrics::RunStats;
    use crate::scene::tests::{example, small_scene};
    use sphgas::{Simulation, Snapshot};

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
        SceneInfo::of(&example("galactic_disk").load(None, None).unwrap())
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
}
