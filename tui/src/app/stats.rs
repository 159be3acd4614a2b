//! The numbers of the Stats panel, derived from the [`App`]: conservation
//! drift since the start of the run, rates over the recent hand-overs, ETA,
//! and a disk's rows.

use super::App;
use crate::engine::messages::EngineState;
use crate::metrics::relative_change;
use sphgas::{L1Errors, TimestepLimiter, Totals};
use std::collections::VecDeque;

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

impl App {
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
                .map(|start| now.angular_momentum_drift(&start)),
            mass_within: disk.mass_fraction(&now),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::tests::{disk_scene_info, frame_of, stepped_app};
    use crate::engine::messages::Outbox;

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
    fn stats_of_a_real_run() {
        let app = stepped_app(200, 5);
        let s = app.stats().unwrap();
        assert_eq!(s.step, 5);
        assert_eq!(s.particles, 200);
        assert!(s.walls > 0);
        assert!(s.time > 0.0 && s.t_end == 0.3);
        assert_eq!(s.courant, 0.6); // the leapfrog's default
        assert!(s.dt.unwrap() > 0.0);
        let limiter = s.limiter.unwrap();
        let (d1, d2) = (s.dt_force.unwrap(), s.dt_courant.unwrap());
        // dt = K min(Δt1, Δt2), and the limiter names the smaller.
        assert!((s.dt.unwrap() - s.courant * d1.min(d2)).abs() <= 1e-12 * s.dt.unwrap());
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
