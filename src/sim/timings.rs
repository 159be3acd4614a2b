//! Where a run's time goes, kept by the engine itself: wall seconds per
//! stage of the step and counts of the work done (force evaluations,
//! density passes, Newton iterations on h), so that `run --timings` and
//! `bench` print a breakdown without a profiler. Reading the clock costs
//! tens of nanoseconds a stage, nothing against a pass over the particles.

use std::time::Instant;

/// The stages of a step, each timed on its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Rebuilding the cell list (counting sort by cell).
    Cells,
    /// Per-particle pair lists from the cell list (with the sums of the
    /// first density pass, which the scheme takes in the same walk).
    Pairs,
    /// The density pass: ρ and h (the Newton iterations after the first,
    /// whose sums the walk of the lists took), and the equation of state.
    Density,
    /// The scheme's force pass: the rates of eqs. 7–9.
    Rates,
    /// Every boundary hook: wall forces, after density, after the step.
    Boundaries,
}

/// Cumulative wall seconds per stage and work counts since the simulation
/// was built. `total` is the time inside `step` and `prepare`; `other` (see
/// [`Timings::other`]) is what the stages do not cover: saving the state,
/// the integrator's updates, the time step, the external potential, reordering.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    pub cells: f64,
    pub pairs: f64,
    pub density: f64,
    pub rates: f64,
    pub boundaries: f64,
    /// Wall seconds inside `step` and `prepare` (the stages included).
    pub total: f64,
    /// Force passes (evaluations of the rates).
    pub force_evaluations: u64,
    /// Pair-list builds.
    pub pair_builds: u64,
    /// Density passes (a pass repeats when h outgrows the pair lists).
    pub density_passes: u64,
    /// Newton iterations on h summed over particles and passes (each one
    /// a sum over the particle's neighbours).
    pub newton_iterations: u64,
    /// Particles that took part in those passes, summed over passes: the
    /// mean iterations per particle per pass is the ratio.
    pub density_particles: u64,
    /// Entries of the pair lists (every particle's neighbours, itself
    /// included), summed over builds.
    pub pair_entries: u64,
    /// Pair-list entries the force passes went through, summed over passes.
    pub force_entries: u64,
}

impl Timings {
    /// The time in `step` that no stage accounts for.
    pub fn other(&self) -> f64 {
        (self.total - self.cells - self.pairs - self.density - self.rates - self.boundaries)
            .max(0.0)
    }

    /// Mean Newton iterations on h per particle per density pass (0 when
    /// h is not solved).
    pub fn newton_per_particle(&self) -> f64 {
        if self.density_particles == 0 {
            0.0
        } else {
            self.newton_iterations as f64 / self.density_particles as f64
        }
    }

    /// Wall nanoseconds per pair-list entry of the list builds (the cell
    /// walk, with the first density sums taken in it) and of the force
    /// passes: the cost of a pair, on however many threads ran them (0
    /// before any).
    pub fn ns_per_entry(&self) -> (f64, f64) {
        let per = |s: f64, n: u64| if n == 0 { 0.0 } else { 1e9 * s / n as f64 };
        (
            per(self.pairs, self.pair_entries),
            per(self.rates, self.force_entries),
        )
    }

    /// The stages by name with their seconds, in step order, `other` last.
    pub fn stages(&self) -> [(&'static str, f64); 6] {
        [
            ("cells", self.cells),
            ("pairs", self.pairs),
            ("density", self.density),
            ("rates", self.rates),
            ("boundaries", self.boundaries),
            ("other", self.other()),
        ]
    }

    /// The seconds and work since `earlier` (a reading of the same
    /// simulation): e.g. those of the steps alone, without preparing.
    pub fn since(&self, earlier: &Timings) -> Timings {
        Timings {
            cells: self.cells - earlier.cells,
            pairs: self.pairs - earlier.pairs,
            density: self.density - earlier.density,
            rates: self.rates - earlier.rates,
            boundaries: self.boundaries - earlier.boundaries,
            total: self.total - earlier.total,
            force_evaluations: self.force_evaluations - earlier.force_evaluations,
            pair_builds: self.pair_builds - earlier.pair_builds,
            density_passes: self.density_passes - earlier.density_passes,
            newton_iterations: self.newton_iterations - earlier.newton_iterations,
            density_particles: self.density_particles - earlier.density_particles,
            pair_entries: self.pair_entries - earlier.pair_entries,
            force_entries: self.force_entries - earlier.force_entries,
        }
    }

    pub(crate) fn add(&mut self, stage: Stage, since: Instant) {
        let s = since.elapsed().as_secs_f64();
        match stage {
            Stage::Cells => self.cells += s,
            Stage::Pairs => self.pairs += s,
            Stage::Density => self.density += s,
            Stage::Rates => self.rates += s,
            Stage::Boundaries => self.boundaries += s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn other_is_what_the_stages_leave_and_never_negative() {
        let t = Timings {
            cells: 1.0,
            pairs: 2.0,
            density: 3.0,
            rates: 4.0,
            boundaries: 0.5,
            total: 11.0,
            ..Timings::default()
        };
        assert!((t.other() - 0.5).abs() < 1e-12);
        let names: Vec<_> = t.stages().iter().map(|s| s.0).collect();
        assert_eq!(
            names,
            ["cells", "pairs", "density", "rates", "boundaries", "other"]
        );
        let skew = Timings {
            rates: 2.0,
            total: 1.0,
            ..Timings::default()
        };
        assert_eq!(skew.other(), 0.0);
        assert_eq!(Timings::default().newton_per_particle(), 0.0);
        assert_eq!(Timings::default().ns_per_entry(), (0.0, 0.0));
        let per = Timings {
            pairs: 2e-6,
            pair_entries: 1000,
            rates: 3e-6,
            force_entries: 500,
            ..Timings::default()
        };
        let (build, rates) = per.ns_per_entry();
        assert!((build - 2.0).abs() < 1e-9 && (rates - 6.0).abs() < 1e-9);
    }
}
