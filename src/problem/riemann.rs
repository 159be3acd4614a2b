//! The shock-tube problem: two uniform states meeting at x0 along x, its
//! exact solution (Toro, [`crate::exact::riemann`]), and the L1 errors a run
//! is judged by.

use crate::diagnostics::Snapshot;
use crate::exact::RiemannSolution;

/// L1 errors of density, pressure and x-velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct L1Errors {
    pub density: f64,
    pub pressure: f64,
    pub velocity: f64,
    /// Particles in the window.
    pub count: usize,
}

/// A shock tube's reference: the exact solution and the window of x over
/// which L1 errors are taken (the tube away from its ends).
#[derive(Clone, Copy, Debug)]
pub struct RiemannReference {
    pub solution: RiemannSolution,
    pub window: (f64, f64),
}

impl RiemannReference {
    /// The default window of a tube [lo, hi] along x: its middle 80 %,
    /// centre ± 0.4 (hi − lo) — [−0.4, 0.4] for the seed's tube [−0.5, 0.5],
    /// which keeps its walls out.
    pub fn default_window(lo: f64, hi: f64) -> (f64, f64) {
        let (centre, half) = (0.5 * (lo + hi), 0.4 * (hi - lo));
        (centre - half, centre + half)
    }

    /// L1 = mean over the gas particles with x in the window of
    /// |f_i − f_exact(x_i, t)|, for ρ, p and v_x.
    pub fn l1(&self, snapshot: &Snapshot) -> L1Errors {
        let mut e = L1Errors::default();
        for k in 0..snapshot.len() {
            let x = snapshot.x(k, 0);
            if x < self.window.0 || x > self.window.1 {
                continue;
            }
            let s = self.solution.sample(x, snapshot.time);
            e.density += (snapshot.density[k] - s.density).abs();
            e.pressure += (snapshot.pressure[k] - s.pressure).abs();
            e.velocity += (snapshot.v(k, 0) - s.velocity).abs();
            e.count += 1;
        }
        if e.count > 0 {
            let n = e.count as f64;
            e.density /= n;
            e.pressure /= n;
            e.velocity /= n;
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::{RiemannProblem, State};

    #[test]
    fn the_seed_tube_window_is_its_middle_and_the_exact_state_has_no_error() {
        assert_eq!(RiemannReference::default_window(-0.5, 0.5), (-0.4, 0.4));
        let (a, b) = RiemannReference::default_window(0.0, 2.0);
        assert!((a - 0.2).abs() < 1e-15 && (b - 1.8).abs() < 1e-15);
        let left = State {
            density: 1.0,
            velocity: 0.0,
            pressure: 1.0,
        };
        let right = State {
            density: 0.125,
            velocity: 0.0,
            pressure: 0.1,
        };
        let solution = RiemannProblem::new(left, right, 1.4, 0.0).solve().unwrap();
        let reference = RiemannReference {
            solution,
            window: (-0.4, 0.4),
        };
        // Particles sampled from the exact solution, one outside the window.
        let xs = [-0.45, -0.3, -0.1, 0.05, 0.2, 0.35];
        let t = 0.2;
        let exact: Vec<State> = xs.iter().map(|&x| solution.sample(x, t)).collect();
        let mut s = Snapshot {
            dimension: 1,
            time: t,
            id: (0..xs.len() as u64).collect(),
            position: xs.to_vec(),
            velocity: exact.iter().map(|s| s.velocity).collect(),
            density: exact.iter().map(|s| s.density).collect(),
            pressure: exact.iter().map(|s| s.pressure).collect(),
            ..Default::default()
        };
        let e = reference.l1(&s);
        assert_eq!(
            (e.count, e.density, e.pressure, e.velocity),
            (5, 0.0, 0.0, 0.0)
        );
        // An error of 0.5 in one density in the window is 0.1 in the mean;
        // outside the window it does not count.
        s.density[1] += 0.5;
        s.density[0] += 7.0;
        assert!((reference.l1(&s).density - 0.1).abs() < 1e-15);
    }
}
