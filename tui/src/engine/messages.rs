//! What the screen and the engine thread exchange: [`Control`]s one way, an
//! [`Outbox`] of the latest [`Frame`], the Δt values and the [`Message`]s the
//! other way.

use crate::metrics::RunStats;
use sphgas::{Snapshot, Totals};

/// What the screen asks the engine to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    SetPaused(bool),
    /// One step (the engine stays paused).
    Step,
    /// At most this many steps between two hand-overs (`None`: as many as fit).
    SetStepsPerFrame(Option<u32>),
    /// Start again from the scene's initial state.
    Restart,
    /// Write the current state as CSV into the output directory.
    WriteSnapshot,
    Quit,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EngineState {
    Running,
    Paused,
    /// Reached t_end.
    Finished,
    /// A step failed; the state shown is the last good one.
    Failed,
}

impl EngineState {
    pub fn name(self) -> &'static str {
        match self {
            EngineState::Running => "running",
            EngineState::Paused => "paused",
            EngineState::Finished => "finished",
            EngineState::Failed => "FAILED",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Info,
    Warning,
    Error,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub level: Level,
    /// Simulation time the message refers to.
    pub time: f64,
    pub text: String,
}

/// The engine's state at one moment, as the screen needs it.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Counts restarts: a new number means a new run.
    pub run: u32,
    pub snapshot: Snapshot,
    pub totals: Totals,
    pub wall_count: usize,
    /// Steps of the simulation (`Simulation::steps`).
    pub steps: u64,
    pub time: f64,
    pub state: EngineState,
    pub stats: RunStats,
    /// Particles created and removed by the boundaries in this run.
    pub created: u64,
    pub removed: u64,
}

/// Everything the engine has left for the screen since it last looked.
#[derive(Debug, Default)]
pub struct Outbox {
    pub frame: Option<Frame>,
    /// Δt of every step since the last take (the most recent [`DT_KEEP`]).
    pub dts: Vec<f64>,
    pub messages: Vec<Message>,
}

/// How many Δt values the outbox keeps between two takes.
pub const DT_KEEP: usize = 4096;

impl Outbox {
    pub fn is_empty(&self) -> bool {
        self.frame.is_none() && self.dts.is_empty() && self.messages.is_empty()
    }
}
