//! What is measured of a run, by `run`, by the engine of `watch` and for the
//! Stats panel: the counts of a run ([`RunStats`]), relative changes, and the
//! measures of a scene's problem — the L1 error of a Riemann problem
//! ([`riemann`]) and a disk's angular momentum and mass inside its edge
//! ([`disk`]); the error measures `bench` and `measure` give any scene,
//! hard cases included ([`measures`]). Everything that depends on the
//! problem a scene poses is in this folder, so that it can be measured
//! differently in one place.

pub mod disk;
pub mod measures;
pub mod riemann;

use disk::DiskTotals;
use sphgas::{StepInfo, TimestepLimiter};

pub use sphgas::math::relative_change;

/// What a run did: its steps, what limited them and the wall time they took
/// (for the summary, and in every frame `watch` hands over).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Steps taken by this run.
    pub steps: u64,
    /// Wall seconds spent running (a paused `watch` does not count).
    pub wall: f64,
    /// Σ gas particles over the steps.
    pub particle_steps: u64,
    /// Steps limited by each criterion, indexed by `TimestepLimiter::index`.
    pub limiters: [u64; TimestepLimiter::ALL.len()],
    pub last: Option<StepInfo>,
    /// A disk scene's L_z and mass inside R_max at the start of the run.
    pub disk_start: Option<DiskTotals>,
}

impl RunStats {
    pub fn record(&mut self, info: &StepInfo) {
        self.steps += 1;
        self.particle_steps += info.particle_count as u64;
        self.limiters[info.limiter.index()] += 1;
        self.last = Some(*info);
    }
    pub fn steps_per_second(&self) -> f64 {
        self.steps as f64 / self.wall.max(1e-9)
    }
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particle_steps as f64 / self.wall.max(1e-9)
    }
}
