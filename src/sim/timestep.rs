//! The time step of eqs. 22–24: Δt = K min(Δt1, Δt2) from the scheme's
//! criteria at the start of the step, shortened by the boundaries' own limit
//! (the Monaghan wall force's stiffness) and to land on a requested time.

use super::Sim;
use crate::hydro::TimestepCriteria;

/// Which criterion limited a time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimestepLimiter {
    /// Δt1 = min (h/|a|)^½ (eq. 23).
    Force,
    /// Δt2 = min h / (c + 1.2αc + 1.2β max|μ|) (eq. 24).
    Courant,
    /// Δt3 = |df/dr|^(−½) of the Monaghan wall force
    /// (see [`crate::boundary::MonaghanWalls::timestep`]).
    Wall,
    /// Shortened to land exactly on a requested time.
    Output,
    /// The energy limiter C_u E/(−dE/dt) (`SchemeConfig::energy_limiter`).
    Energy,
}

impl TimestepLimiter {
    /// Every limiter, in the order of [`TimestepLimiter::index`].
    pub const ALL: [TimestepLimiter; 5] = [
        TimestepLimiter::Force,
        TimestepLimiter::Courant,
        TimestepLimiter::Wall,
        TimestepLimiter::Output,
        TimestepLimiter::Energy,
    ];
    /// Position in [`TimestepLimiter::ALL`], for counting.
    pub fn index(self) -> usize {
        match self {
            TimestepLimiter::Force => 0,
            TimestepLimiter::Courant => 1,
            TimestepLimiter::Wall => 2,
            TimestepLimiter::Output => 3,
            TimestepLimiter::Energy => 4,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            TimestepLimiter::Force => "force",
            TimestepLimiter::Courant => "courant",
            TimestepLimiter::Wall => "wall",
            TimestepLimiter::Output => "output",
            TimestepLimiter::Energy => "energy",
        }
    }
}

/// Δt and its limiter from the scheme's criteria, the boundaries' limit
/// `dt_boundary` (before the Courant factor) and the Courant number `k`
/// (eq. 22); then the energy limiter's Δt as it is.
pub fn choose(
    criteria: &TimestepCriteria,
    dt_boundary: Option<f64>,
    k: f64,
) -> (f64, TimestepLimiter) {
    let (mut dt, mut limiter) = if criteria.dt_force < criteria.dt_courant {
        (k * criteria.dt_force, TimestepLimiter::Force)
    } else {
        (k * criteria.dt_courant, TimestepLimiter::Courant)
    };
    if let Some(dt3) = dt_boundary {
        if k * dt3 < dt {
            (dt, limiter) = (k * dt3, TimestepLimiter::Wall);
        }
    }
    if criteria.dt_energy < dt {
        (dt, limiter) = (criteria.dt_energy, TimestepLimiter::Energy);
    }
    (dt, limiter)
}

impl<const D: usize> Sim<D> {
    /// Δt from the rates at the start of the step, with the scheme's
    /// criteria (of a part of a distributed run: over its own rows, then
    /// over all parts).
    pub(super) fn timestep(&mut self) -> crate::Result<(f64, TimestepLimiter, TimestepCriteria)> {
        let (criteria, dt_boundary) = {
            let exec = self.exec();
            let criteria = self
                .scheme
                .timestep(exec, &self.particles, &self.rates, self.owned());
            // Over the positions of the gas, copies included: the copies'
            // originals are another part's, at the same positions.
            let dt_boundary = self.boundaries.timestep(exec, &self.particles, self.gas);
            (criteria, dt_boundary)
        };
        let (criteria, dt_boundary) = self.reduce_timestep(criteria, dt_boundary)?;
        let (dt, limiter) = choose(&criteria, dt_boundary, self.scheme.courant());
        Ok((dt, limiter, criteria))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn criteria(dt_force: f64, dt_courant: f64) -> TimestepCriteria {
        TimestepCriteria {
            dt_force,
            dt_courant,
            max_mu: 0.0,
            max_signal_speed: 1.0,
            dt_energy: f64::INFINITY,
        }
    }

    #[test]
    fn the_smallest_criterion_limits_and_is_named() {
        assert_eq!(
            choose(&criteria(1.0, 2.0), None, 0.5),
            (0.5, TimestepLimiter::Force)
        );
        assert_eq!(
            choose(&criteria(3.0, 2.0), None, 0.5),
            (1.0, TimestepLimiter::Courant)
        );
        assert_eq!(
            choose(&criteria(3.0, 2.0), Some(0.5), 0.5),
            (0.25, TimestepLimiter::Wall)
        );
        assert_eq!(
            choose(&criteria(3.0, 2.0), Some(4.0), 0.5),
            (1.0, TimestepLimiter::Courant)
        );
        // A tie goes to the Courant criterion, as eq. 22 reads min(Δt1, Δt2).
        assert_eq!(
            choose(&criteria(2.0, 2.0), None, 1.0).1,
            TimestepLimiter::Courant
        );
        let energy = TimestepCriteria {
            dt_energy: 0.1,
            ..criteria(3.0, 2.0)
        };
        assert_eq!(
            choose(&energy, Some(0.5), 0.5),
            (0.1, TimestepLimiter::Energy)
        );
        for (k, l) in TimestepLimiter::ALL.iter().enumerate() {
            assert_eq!(l.index(), k);
        }
    }
}
