//! Exact Riemann solver for the one-dimensional Euler equations of an ideal
//! gas, following E. F. Toro, *Riemann Solvers and Numerical Methods for Fluid
//! Dynamics*, chapter 4. Used as the reference solution when measuring SPH
//! errors on shock-tube problems.
//!
//! The star pressure `p*` is the root of Toro's pressure function (4.5)
//! `f(p) = f_L(p) + f_R(p) + Δu`, found by Newton–Raphson (4.44) started from
//! the adaptive PVRS / two-rarefaction / two-shock guess (4.46)–(4.49). The
//! solution is then sampled exactly along rays `ξ = (x − x0)/t` (Toro §4.5),
//! including vacuum generation (Toro §4.6).
//!
//! Conventions: at a discontinuity (and at `t == 0`) the state on the right of
//! it is returned, i.e. the sampled solution is right-continuous in `x`.

use std::fmt;

/// Relative change in `p*` at which the Newton iteration stops (Toro 4.45).
const PRESSURE_TOLERANCE: f64 = 1e-12;
/// Upper bound on Newton (or safeguarding bisection) steps.
const MAX_ITERATIONS: usize = 200;

/// Primitive state of an ideal gas on one side of a Riemann problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub density: f64,
    pub velocity: f64,
    pub pressure: f64,
}

/// Which wave family a sample point lies in (for plots / debugging).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    LeftState,
    LeftFan,
    LeftStar,
    RightStar,
    RightFan,
    RightState,
    Vacuum,
}

/// Initial data: `left` for `x < x0`, `right` for `x >= x0`, ideal gas with
/// adiabatic index `gamma`.
#[derive(Clone, Copy, Debug)]
pub struct RiemannProblem {
    pub left: State,
    pub right: State,
    pub gamma: f64,
    pub x0: f64,
}

/// Failure to set up or solve a Riemann problem.
#[derive(Debug, Clone, PartialEq)]
pub enum ExactError {
    /// The initial data are unphysical; the message names the quantity.
    InvalidState(String),
    /// Newton–Raphson for `p*` did not reach the tolerance.
    NotConverged {
        iterations: usize,
        last_pressure: f64,
    },
}

impl fmt::Display for ExactError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExactError::InvalidState(msg) => write!(f, "invalid Riemann problem: {msg}"),
            ExactError::NotConverged {
                iterations,
                last_pressure,
            } => write!(
                f,
                "exact Riemann solver: star pressure did not converge after \
                 {iterations} iterations (last p* = {last_pressure:e})"
            ),
        }
    }
}

impl std::error::Error for ExactError {}

/// Specific internal energy `e = p / ((γ − 1) ρ)`. Returns 0 for zero pressure
/// (so vacuum, `ρ = p = 0`, has `e = 0` rather than NaN).
pub fn specific_internal_energy(s: &State, gamma: f64) -> f64 {
    if s.pressure == 0.0 {
        0.0
    } else {
        crate::eos::IdealGas { gamma }.internal_energy(s.density, s.pressure)
    }
}

/// Combinations of γ used throughout (Toro 4.8 and §4.5).
#[derive(Clone, Copy, Debug)]
struct Gas {
    gamma: f64,
    /// (γ − 1)/(2γ)
    g1: f64,
    /// (γ + 1)/(2γ)
    g2: f64,
    /// 2γ/(γ − 1)
    g3: f64,
    /// 2/(γ − 1)
    g4: f64,
    /// 2/(γ + 1)
    g5: f64,
    /// (γ − 1)/(γ + 1)
    g6: f64,
    /// (γ − 1)/2
    g7: f64,
}

impl Gas {
    fn new(gamma: f64) -> Self {
        Gas {
            gamma,
            g1: (gamma - 1.0) / (2.0 * gamma),
            g2: (gamma + 1.0) / (2.0 * gamma),
            g3: 2.0 * gamma / (gamma - 1.0),
            g4: 2.0 / (gamma - 1.0),
            g5: 2.0 / (gamma + 1.0),
            g6: (gamma - 1.0) / (gamma + 1.0),
            g7: 0.5 * (gamma - 1.0),
        }
    }
}

/// One side's data with the constants of its pressure function precomputed:
/// sound speed `c`, `A_K = 2/((γ+1)ρ_K)`, `B_K = (γ−1)/(γ+1) p_K` (Toro 4.8).
#[derive(Clone, Copy, Debug)]
struct Side {
    rho: f64,
    u: f64,
    p: f64,
    c: f64,
    a: f64,
    b: f64,
}

impl Side {
    fn new(gas: &Gas, s: State) -> Self {
        Side {
            rho: s.density,
            u: s.velocity,
            p: s.pressure,
            c: (gas.gamma * s.pressure / s.density).sqrt(),
            a: gas.g5 / s.density,
            b: gas.g6 * s.pressure,
        }
    }

    /// `f_K(p)` and `f_K'(p)` (Toro 4.6, 4.7, 4.37): shock branch for
    /// `p > p_K`, rarefaction branch otherwise.
    fn pressure_function(&self, gas: &Gas, p: f64) -> (f64, f64) {
        if p > self.p {
            let q = (self.a / (p + self.b)).sqrt();
            let f = (p - self.p) * q;
            let df = q * (1.0 - 0.5 * (p - self.p) / (p + self.b));
            (f, df)
        } else if self.p == 0.0 {
            // Cold gas at p = 0: f_K(0) = 0.
            (0.0, f64::INFINITY)
        } else {
            let r = p / self.p;
            let f = gas.g4 * self.c * (r.powf(gas.g1) - 1.0);
            let df = r.powf(-gas.g2) / (self.rho * self.c);
            (f, df)
        }
    }

    /// Density behind the wave of this side when the star pressure is `p`:
    /// shock adiabat (Toro 4.19/4.33) or isentrope (4.23/4.32).
    fn star_density(&self, gas: &Gas, p: f64) -> f64 {
        if p > self.p {
            self.rho * (p + gas.g6 * self.p) / (gas.g6 * p + self.p)
        } else if p == self.p {
            self.rho
        } else {
            self.rho * (p / self.p).powf(1.0 / gas.gamma)
        }
    }

    /// Mass flux through a shock into this side, `Q_K = √((p* + B_K)/A_K)`
    /// (Toro 4.20); the shock moves at `u_K ∓ Q_K/ρ_K`.
    fn shock_mass_flux(&self, p: f64) -> f64 {
        ((p + self.b) / self.a).sqrt()
    }
}

impl RiemannProblem {
    pub fn new(left: State, right: State, gamma: f64, x0: f64) -> Self {
        RiemannProblem {
            left,
            right,
            gamma,
            x0,
        }
    }

    fn validate(&self) -> Result<(), ExactError> {
        let bad = |msg: String| Err(ExactError::InvalidState(msg));
        if !self.gamma.is_finite() || self.gamma <= 1.0 {
            return bad(format!("gamma must be finite and > 1 (got {})", self.gamma));
        }
        if !self.x0.is_finite() {
            return bad(format!("x0 must be finite (got {})", self.x0));
        }
        for (side, s) in [("left", &self.left), ("right", &self.right)] {
            if !s.density.is_finite() || s.density <= 0.0 {
                return bad(format!(
                    "{side} density must be finite and > 0 (got {})",
                    s.density
                ));
            }
            if !s.velocity.is_finite() {
                return bad(format!(
                    "{side} velocity must be finite (got {})",
                    s.velocity
                ));
            }
            if !s.pressure.is_finite() || s.pressure < 0.0 {
                return bad(format!(
                    "{side} pressure must be finite and >= 0 (got {})",
                    s.pressure
                ));
            }
        }
        Ok(())
    }

    /// Solve for the star region and the wave speeds.
    ///
    /// Validates the data (γ > 1, ρ > 0, p ≥ 0, everything finite). If the
    /// pressure positivity condition (Toro 4.40) fails, i.e.
    /// `u_R − u_L ≥ 2(c_L + c_R)/(γ − 1)`, two rarefactions separated by vacuum
    /// are generated (Toro §4.6.3).
    pub fn solve(&self) -> Result<RiemannSolution, ExactError> {
        self.validate()?;
        let gas = Gas::new(self.gamma);
        let l = Side::new(&gas, self.left);
        let r = Side::new(&gas, self.right);
        let du = r.u - l.u;
        // f(0) = Δu − 2(c_L + c_R)/(γ − 1); f(0) ≥ 0 means no positive root.
        let du_crit = gas.g4 * (l.c + r.c);

        let mut sol = RiemannSolution {
            gas,
            left: self.left,
            right: self.right,
            x0: self.x0,
            c_left: l.c,
            c_right: r.c,
            p_star: 0.0,
            u_star: 0.0,
            rho_star_left: 0.0,
            rho_star_right: 0.0,
            speeds: [0.0; 5],
            left_shock: false,
            right_shock: false,
            vacuum: false,
        };

        if du > du_crit || (du == du_crit && du_crit > 0.0) {
            // Vacuum generation: fronts move at u_L + 2c_L/(γ−1) and
            // u_R − 2c_R/(γ−1) (Toro §4.6.3).
            let front_l = l.u + gas.g4 * l.c;
            let front_r = r.u - gas.g4 * r.c;
            sol.vacuum = true;
            sol.u_star = 0.5 * (front_l + front_r);
            sol.speeds = [l.u - l.c, front_l, sol.u_star, front_r, r.u + r.c];
            return Ok(sol);
        }

        let p_star = if du == du_crit {
            // Both sides cold (p = 0) and co-moving: nothing happens.
            0.0
        } else {
            find_star_pressure(&gas, &l, &r, du, MAX_ITERATIONS)?
        };
        let (fl, _) = l.pressure_function(&gas, p_star);
        let (fr, _) = r.pressure_function(&gas, p_star);
        let u_star = 0.5 * (l.u + r.u) + 0.5 * (fr - fl); // Toro 4.9

        sol.p_star = p_star;
        sol.u_star = u_star;
        sol.rho_star_left = l.star_density(&gas, p_star);
        sol.rho_star_right = r.star_density(&gas, p_star);
        sol.left_shock = p_star > l.p;
        sol.right_shock = p_star > r.p;

        let (head_l, tail_l) = if sol.left_shock {
            let s = l.u - l.shock_mass_flux(p_star) / l.rho; // Toro 4.52
            (s, s)
        } else {
            let c_star = l.c * ratio_pow(p_star, l.p, gas.g1);
            (l.u - l.c, u_star - c_star) // Toro 4.55
        };
        let (tail_r, head_r) = if sol.right_shock {
            let s = r.u + r.shock_mass_flux(p_star) / r.rho; // Toro 4.59
            (s, s)
        } else {
            let c_star = r.c * ratio_pow(p_star, r.p, gas.g1);
            (u_star + c_star, r.u + r.c) // Toro 4.62
        };
        sol.speeds = [head_l, tail_l, u_star, tail_r, head_r];
        Ok(sol)
    }
}

/// `(p/p_K)^e`, with `0/0` read as 1 (cold gas that stays cold).
fn ratio_pow(p: f64, p_k: f64, e: f64) -> f64 {
    if p == p_k {
        1.0
    } else {
        (p / p_k).powf(e)
    }
}

/// Starting value for Newton (Toro §4.3.2, 4.46–4.49): PVRS if the pressure
/// ratio is small and PVRS lies between p_L and p_R, the two-rarefaction
/// guess if PVRS is below both, the two-shock guess otherwise.
fn initial_guess(gas: &Gas, l: &Side, r: &Side, du: f64) -> f64 {
    const Q_USER: f64 = 2.0;
    let p_pv = (0.5 * (l.p + r.p) - 0.125 * du * (l.rho + r.rho) * (l.c + r.c)).max(0.0);
    let p_min = l.p.min(r.p);
    let p_max = l.p.max(r.p);
    let guess = if p_max <= Q_USER * p_min && p_min <= p_pv && p_pv <= p_max {
        p_pv
    } else if p_pv < p_min {
        // Two-rarefaction approximation (exact if both waves are fans).
        let num = l.c + r.c - gas.g7 * du;
        let den = l.c / l.p.powf(gas.g1) + r.c / r.p.powf(gas.g1);
        (num / den).powf(gas.g3)
    } else {
        // Two-shock approximation, linearised about p_pv.
        let p0 = p_pv.max(PRESSURE_TOLERANCE * p_max);
        let gl = (l.a / (p0 + l.b)).sqrt();
        let gr = (r.a / (p0 + r.b)).sqrt();
        (gl * l.p + gr * r.p - du) / (gl + gr)
    };
    if guess.is_finite() && guess > 0.0 {
        guess
    } else {
        // Degenerate data (e.g. two cold streams colliding): any positive
        // value will do, the safeguarded iteration below brackets the root.
        (0.5 * (l.p + r.p))
            .max(0.125 * (l.rho + r.rho) * du * du)
            .max(f64::MIN_POSITIVE)
    }
}

/// Newton–Raphson for the root of f(p) = f_L + f_R + Δu (Toro 4.44). f is
/// increasing and concave with f(0) < 0 here, so the root is unique and
/// positive. For extreme data (pressure ratios of many decades, γ → 1) the
/// plain step is safeguarded: the root is kept bracketed, a Newton step in
/// ln p is used where plain Newton would leave the bracket or crawl, and
/// bisection in ln p is taken whenever the steps stop halving. A root below
/// the smallest normal double is returned as 0.
fn find_star_pressure(
    gas: &Gas,
    l: &Side,
    r: &Side,
    du: f64,
    max_iterations: usize,
) -> Result<f64, ExactError> {
    let mut p = initial_guess(gas, l, r, du);
    let mut lo = 0.0_f64; // f(lo) < 0
    let mut hi = f64::INFINITY; // f(hi) > 0
                                // |Δ ln p| of the previous two steps.
    let (mut step_1, mut step_2) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..max_iterations {
        let (fl, dfl) = l.pressure_function(gas, p);
        let (fr, dfr) = r.pressure_function(gas, p);
        let f = fl + fr + du;
        if f == 0.0 {
            return Ok(p);
        }
        if f < 0.0 {
            lo = lo.max(p);
        } else {
            hi = hi.min(p);
            if p < f64::MIN_POSITIVE {
                // 0 < p* < 2.2e-308: indistinguishable from vacuum onset.
                return Ok(0.0);
            }
        }
        let df = dfl + dfr;
        let newton = p - f / df;
        let log_newton = p * (-f / (p * df)).exp();
        let inside = |q: f64| q > lo && q < hi;
        // Left of the root both steps go right and plain Newton undershoots
        // (concavity), so try the longer one first; right of the root plain
        // Newton may jump below zero, the ln p step cannot.
        let first = if f < 0.0 {
            newton.max(log_newton)
        } else {
            newton
        };
        let candidate = [first, newton, log_newton].into_iter().find(|&q| inside(q));
        // Bisection in ln p needs a positive lower end: below the smallest
        // normal double the root counts as 0 anyway.
        let lo_pos = lo.max(f64::MIN_POSITIVE);
        let next = match candidate {
            Some(q) if hi.is_infinite() || (q / p).ln().abs() <= 0.5 * step_2 => q,
            _ if hi.is_finite() => lo_pos.sqrt() * hi.sqrt(),
            _ => 16.0 * p,
        };
        step_2 = step_1;
        step_1 = (next / p).ln().abs();
        let change = 2.0 * (next - p).abs() / (next + p); // Toro 4.45
        p = next;
        if change < PRESSURE_TOLERANCE {
            return Ok(p);
        }
    }
    Err(ExactError::NotConverged {
        iterations: max_iterations,
        last_pressure: p,
    })
}

/// Solved problem: star region and wave speeds.
#[derive(Clone, Copy, Debug)]
pub struct RiemannSolution {
    gas: Gas,
    left: State,
    right: State,
    x0: f64,
    c_left: f64,
    c_right: f64,
    p_star: f64,
    u_star: f64,
    rho_star_left: f64,
    rho_star_right: f64,
    speeds: [f64; 5],
    left_shock: bool,
    right_shock: bool,
    vacuum: bool,
}

impl RiemannSolution {
    /// Where the two states met at t = 0.
    pub fn x0(&self) -> f64 {
        self.x0
    }

    /// The initial state on the left.
    pub fn left(&self) -> State {
        self.left
    }

    /// The initial state on the right.
    pub fn right(&self) -> State {
        self.right
    }

    /// `p*`; 0 when vacuum is generated.
    pub fn star_pressure(&self) -> f64 {
        self.p_star
    }

    /// `u*`. With vacuum generation there is no single star velocity; the
    /// mean of the two vacuum-front speeds is returned.
    pub fn star_velocity(&self) -> f64 {
        self.u_star
    }

    /// Density between the left wave and the contact (0 for vacuum).
    pub fn star_density_left(&self) -> f64 {
        self.rho_star_left
    }

    /// Density between the contact and the right wave (0 for vacuum).
    pub fn star_density_right(&self) -> f64 {
        self.rho_star_right
    }

    /// Speeds of the waves: (left wave head, left wave tail, contact, right
    /// wave tail, right wave head) — for a shock, head == tail == shock speed.
    /// With vacuum generation the two tails are the vacuum fronts and the
    /// middle entry is their mean.
    pub fn wave_speeds(&self) -> [f64; 5] {
        self.speeds
    }

    pub fn left_is_shock(&self) -> bool {
        self.left_shock
    }

    pub fn right_is_shock(&self) -> bool {
        self.right_shock
    }

    /// True if the data generate vacuum (Toro 4.40 violated).
    pub fn is_vacuum(&self) -> bool {
        self.vacuum
    }

    /// The state at position x and time t (t > 0; at t <= 0 the initial data,
    /// left for x < x0 and right for x >= x0).
    pub fn sample(&self, x: f64, t: f64) -> State {
        self.sample_region(x, t).0
    }

    /// As [`sample`](Self::sample), also reporting the region (Toro §4.5).
    /// Vacuum has ρ = p = 0 and, for continuity with the fans at the vacuum
    /// fronts, velocity ξ = (x − x0)/t.
    pub fn sample_region(&self, x: f64, t: f64) -> (State, Region) {
        if t <= 0.0 {
            return if x < self.x0 {
                (self.left, Region::LeftState)
            } else {
                (self.right, Region::RightState)
            };
        }
        let xi = (x - self.x0) / t;
        let [head_l, tail_l, contact, tail_r, head_r] = self.speeds;

        if self.vacuum {
            return if xi < head_l {
                (self.left, Region::LeftState)
            } else if xi < tail_l {
                (self.left_fan(xi), Region::LeftFan)
            } else if xi >= head_r {
                (self.right, Region::RightState)
            } else if xi > tail_r {
                (self.right_fan(xi), Region::RightFan)
            } else {
                let vacuum = State {
                    density: 0.0,
                    velocity: xi,
                    pressure: 0.0,
                };
                (vacuum, Region::Vacuum)
            };
        }

        if xi < contact {
            let star = State {
                density: self.rho_star_left,
                velocity: self.u_star,
                pressure: self.p_star,
            };
            if xi < head_l {
                (self.left, Region::LeftState)
            } else if self.left_shock || xi >= tail_l {
                (star, Region::LeftStar)
            } else {
                (self.left_fan(xi), Region::LeftFan)
            }
        } else {
            let star = State {
                density: self.rho_star_right,
                velocity: self.u_star,
                pressure: self.p_star,
            };
            if xi >= head_r {
                (self.right, Region::RightState)
            } else if self.right_shock || xi <= tail_r {
                (star, Region::RightStar)
            } else {
                (self.right_fan(xi), Region::RightFan)
            }
        }
    }

    /// State inside the left rarefaction at ξ = x/t (Toro 4.56).
    fn left_fan(&self, xi: f64) -> State {
        let g = &self.gas;
        let (s, c0) = (&self.left, self.c_left);
        let c = (g.g5 * (c0 + g.g7 * (s.velocity - xi))).max(0.0);
        let ratio = c / c0;
        State {
            density: s.density * ratio.powf(g.g4),
            velocity: g.g5 * (c0 + g.g7 * s.velocity + xi),
            pressure: s.pressure * ratio.powf(g.g3),
        }
    }

    /// State inside the right rarefaction at ξ = x/t (Toro 4.63).
    fn right_fan(&self, xi: f64) -> State {
        let g = &self.gas;
        let (s, c0) = (&self.right, self.c_right);
        let c = (g.g5 * (c0 - g.g7 * (s.velocity - xi))).max(0.0);
        let ratio = c / c0;
        State {
            density: s.density * ratio.powf(g.g4),
            velocity: g.g5 * (-c0 + g.g7 * s.velocity + xi),
            pressure: s.pressure * ratio.powf(g.g3),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(density: f64, velocity: f64, pressure: f64) -> State {
        State {
            density,
            velocity,
            pressure,
        }
    }

    fn solve(l: State, r: State, gamma: f64) -> RiemannSolution {
        RiemannProblem::new(l, r, gamma, 0.0).solve().unwrap()
    }

    /// |actual − expected| within half a unit of the `digits`-th significant
    /// digit of `expected` (a tabulated, rounded value).
    fn assert_sig(actual: f64, expected: f64, digits: i32, what: &str) {
        let unit = 10f64.powi(expected.abs().log10().floor() as i32 - digits + 1);
        assert!(
            (actual - expected).abs() <= 0.5 * unit * (1.0 + 1e-9),
            "{what}: got {actual}, expected {expected} to {digits} digits"
        );
    }

    fn assert_rel(a: f64, b: f64, tol: f64, what: &str) {
        let scale = a.abs().max(b.abs()).max(1e-300);
        assert!((a - b).abs() <= tol * scale, "{what}: {a} vs {b}");
    }

    /// Toro's five tests (γ = 1.4), Table 4.3.
    fn toro(n: usize) -> (State, State) {
        match n {
            1 => (st(1.0, 0.0, 1.0), st(0.125, 0.0, 0.1)),
            2 => (st(1.0, -2.0, 0.4), st(1.0, 2.0, 0.4)),
            3 => (st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01)),
            4 => (st(1.0, 0.0, 0.01), st(1.0, 0.0, 100.0)),
            5 => (
                st(5.99924, 19.5975, 460.894),
                st(5.99242, -6.19633, 46.0950),
            ),
            _ => unreachable!(),
        }
    }

    fn seed() -> RiemannSolution {
        solve(st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.1), 5.0 / 3.0)
    }

    #[test]
    fn toro_test_1() {
        let (l, r) = toro(1);
        let s = solve(l, r, 1.4);
        assert_sig(s.star_pressure(), 0.30313, 5, "p*");
        assert_sig(s.star_velocity(), 0.92745, 5, "u*");
        assert_sig(s.star_density_left(), 0.42632, 5, "rho*L");
        assert_sig(s.star_density_right(), 0.26557, 5, "rho*R");
        assert!(!s.left_is_shock() && s.right_is_shock());
    }

    #[test]
    fn toro_test_2() {
        let (l, r) = toro(2);
        let s = solve(l, r, 1.4);
        assert!(
            (s.star_pressure() - 0.00189).abs() < 1e-5,
            "{}",
            s.star_pressure()
        );
        assert!(s.star_velocity().abs() < 1e-5, "{}", s.star_velocity());
        assert!((s.star_density_left() - 0.02185).abs() < 1e-5);
        assert!((s.star_density_right() - 0.02185).abs() < 1e-5);
        assert!(!s.left_is_shock() && !s.right_is_shock() && !s.is_vacuum());
    }

    #[test]
    fn toro_test_3() {
        let (l, r) = toro(3);
        let s = solve(l, r, 1.4);
        assert_sig(s.star_pressure(), 460.894, 5, "p*");
        assert_sig(s.star_velocity(), 19.5975, 5, "u*");
        assert_sig(s.star_density_left(), 0.57506, 5, "rho*L");
        assert_sig(s.star_density_right(), 5.99924, 5, "rho*R");
        assert!(!s.left_is_shock() && s.right_is_shock());
    }

    #[test]
    fn toro_test_4() {
        let (l, r) = toro(4);
        let s = solve(l, r, 1.4);
        assert_sig(s.star_pressure(), 46.0950, 5, "p*");
        assert_sig(s.star_velocity(), -6.19633, 5, "u*");
        assert_sig(s.star_density_left(), 5.99242, 5, "rho*L");
        assert_sig(s.star_density_right(), 0.57511, 5, "rho*R");
        assert!(s.left_is_shock() && !s.right_is_shock());
    }

    #[test]
    fn toro_test_5() {
        let (l, r) = toro(5);
        let s = solve(l, r, 1.4);
        assert_sig(s.star_pressure(), 1691.64, 5, "p*");
        assert_sig(s.star_velocity(), 8.68975, 5, "u*");
        assert_sig(s.star_density_left(), 14.2823, 5, "rho*L");
        assert_sig(s.star_density_right(), 31.0426, 5, "rho*R");
        assert!(s.left_is_shock() && s.right_is_shock());
    }

    #[test]
    fn seed_problem() {
        let s = seed();
        assert_sig(s.star_pressure(), 0.5112, 4, "p*");
        assert_sig(s.star_velocity(), 0.4863, 4, "u*");
        assert_sig(s.star_density_left(), 0.6686, 4, "rho*L");
        assert_sig(s.star_density_right(), 2.354, 4, "rho*R");
        let w = s.wave_speeds();
        assert_sig(w[0], -1.291, 4, "rarefaction head");
        assert_sig(w[2], 0.486, 3, "contact");
        assert_sig(w[3], 0.846, 3, "shock");
        assert_eq!(w[3], w[4]);
        assert!(w[0] < w[1] && w[1] < w[2] && w[2] < w[3]);
        assert!(!s.left_is_shock() && s.right_is_shock());
        // Regions in order along the tube at t = 0.2.
        let t = 0.2;
        let regions: Vec<Region> = [-0.5, -0.2, 0.05, 0.12, 0.5]
            .iter()
            .map(|&x| s.sample_region(x, t).1)
            .collect();
        assert_eq!(
            regions,
            [
                Region::LeftState,
                Region::LeftFan,
                Region::LeftStar,
                Region::RightStar,
                Region::RightState
            ]
        );
    }

    /// p* is a root of f: both sides give the same u* (Toro 4.5, 4.9).
    #[test]
    fn star_pressure_is_root() {
        for (l, r, g) in [
            (toro(1).0, toro(1).1, 1.4),
            (toro(2).0, toro(2).1, 1.4),
            (toro(3).0, toro(3).1, 1.4),
            (toro(4).0, toro(4).1, 1.4),
            (toro(5).0, toro(5).1, 1.4),
            (st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.1), 5.0 / 3.0),
            (st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.0), 1.4),
            (st(1.0, 0.0, 1e6), st(0.01, 0.0, 1e-6), 1.4),
        ] {
            let s = solve(l, r, g);
            let gas = Gas::new(g);
            let (fl, _) = Side::new(&gas, l).pressure_function(&gas, s.star_pressure());
            let (fr, _) = Side::new(&gas, r).pressure_function(&gas, s.star_pressure());
            let scale = l.velocity.abs() + r.velocity.abs() + fl.abs() + fr.abs();
            assert!(
                (l.velocity - fl - (r.velocity + fr)).abs() <= 1e-11 * scale,
                "{l:?} {r:?}"
            );
        }
    }

    #[test]
    fn far_field_and_initial_data() {
        for n in 1..=5 {
            let (l, r) = toro(n);
            let s = RiemannProblem::new(l, r, 1.4, 0.3).solve().unwrap();
            assert_eq!(s.sample_region(-1e3, 1.0), (l, Region::LeftState));
            assert_eq!(s.sample_region(1e3, 1.0), (r, Region::RightState));
            assert_eq!(s.sample(0.2999, 0.0), l);
            assert_eq!(s.sample(0.3, 0.0), r);
            assert_eq!(s.sample(0.3001, 0.0), r);
        }
    }

    /// Inside a fan: u ± 2c/(γ−1) and p/ρ^γ are constant, and ξ = u ∓ c.
    #[test]
    fn fan_invariants() {
        let cases = [
            (toro(1), 1.4),
            (toro(2), 1.4),
            (toro(3), 1.4),
            (toro(4), 1.4),
            ((st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.1)), 5.0 / 3.0),
        ];
        let mut fans_seen = 0;
        for ((l, r), g) in cases {
            let s = solve(l, r, g);
            let w = s.wave_speeds();
            let c = |q: &State| (g * q.pressure / q.density).sqrt();
            for (k, (head, tail), far, sign, region) in [
                (0, (w[0], w[1]), l, 1.0, Region::LeftFan),
                (1, (w[4], w[3]), r, -1.0, Region::RightFan),
            ] {
                if (k == 0 && s.left_is_shock()) || (k == 1 && s.right_is_shock()) {
                    continue;
                }
                let riemann = far.velocity + sign * 2.0 * c(&far) / (g - 1.0);
                let entropy = far.pressure / far.density.powf(g);
                for i in 1..10 {
                    let xi = head + (tail - head) * (i as f64) / 10.0;
                    let (q, reg) = s.sample_region(xi, 1.0);
                    assert_eq!(reg, region);
                    fans_seen += 1;
                    let inv = q.velocity + sign * 2.0 * c(&q) / (g - 1.0);
                    assert_rel(inv, riemann, 1e-10, "Riemann invariant");
                    assert_rel(q.pressure / q.density.powf(g), entropy, 1e-10, "entropy");
                    assert_rel(q.velocity - sign * c(&q), xi, 1e-10, "characteristic");
                }
                // The fan joins the star state continuously at its tail.
                let q = s.sample(tail, 1.0);
                assert_rel(q.pressure, s.star_pressure(), 1e-10, "tail pressure");
                assert_rel(q.velocity, s.star_velocity(), 1e-10, "tail velocity");
            }
        }
        assert_eq!(fans_seen, 9 * 6);
    }

    /// Mass and momentum fluxes are continuous in the shock frame.
    #[test]
    fn rankine_hugoniot() {
        let cases = [
            (toro(1), 1.4),
            (toro(3), 1.4),
            (toro(4), 1.4),
            (toro(5), 1.4),
            ((st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.1)), 5.0 / 3.0),
            ((st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.0)), 1.4),
        ];
        let mut shocks_seen = 0;
        for ((l, r), g) in cases {
            let sol = solve(l, r, g);
            let w = sol.wave_speeds();
            for (is_shock, speed) in [(sol.left_is_shock(), w[0]), (sol.right_is_shock(), w[4])] {
                if !is_shock {
                    continue;
                }
                shocks_seen += 1;
                let eps = 1e-9 * (1.0 + speed.abs());
                let a = sol.sample(speed - eps, 1.0);
                let b = sol.sample(speed + eps, 1.0);
                assert!(a.density != b.density);
                let mass = |q: &State| q.density * (q.velocity - speed);
                let mom = |q: &State| q.density * (q.velocity - speed).powi(2) + q.pressure;
                let energy = |q: &State| {
                    let v = q.velocity - speed;
                    mass(q) * (0.5 * v * v + g / (g - 1.0) * q.pressure / q.density)
                };
                assert_rel(mass(&a), mass(&b), 1e-10, "mass flux");
                assert_rel(mom(&a), mom(&b), 1e-10, "momentum flux");
                assert_rel(energy(&a), energy(&b), 1e-10, "energy flux");
            }
        }
        assert_eq!(shocks_seen, 7);
    }

    #[test]
    fn contact_continuity() {
        for n in 1..=5 {
            let (l, r) = toro(n);
            let s = solve(l, r, 1.4);
            let uc = s.wave_speeds()[2];
            let eps = 1e-9 * (1.0 + uc.abs());
            let (a, ra) = s.sample_region(uc - eps, 1.0);
            let (b, rb) = s.sample_region(uc + eps, 1.0);
            assert_eq!((ra, rb), (Region::LeftStar, Region::RightStar));
            assert_rel(a.pressure, b.pressure, 1e-14, "pressure");
            assert_rel(a.velocity, b.velocity, 1e-14, "velocity");
            assert_eq!(a.density, s.star_density_left());
            assert_eq!(b.density, s.star_density_right());
        }
    }

    /// Swapping sides and negating velocities mirrors the solution in x.
    #[test]
    fn mirror_symmetry() {
        let mirror = |q: State| st(q.density, -q.velocity, q.pressure);
        for ((l, r), g) in [
            (toro(1), 1.4),
            (toro(3), 1.4),
            (toro(5), 1.4),
            ((st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.1)), 5.0 / 3.0),
            ((st(1.0, 0.3, 2.0), st(0.5, -0.7, 0.4)), 1.4),
        ] {
            let a = RiemannProblem::new(l, r, g, 0.25).solve().unwrap();
            let b = RiemannProblem::new(mirror(r), mirror(l), g, -0.25)
                .solve()
                .unwrap();
            assert_rel(a.star_pressure(), b.star_pressure(), 1e-13, "p*");
            assert_rel(a.star_velocity(), -b.star_velocity(), 1e-13, "u*");
            assert_rel(a.star_density_left(), b.star_density_right(), 1e-13, "rho*");
            assert_eq!(a.left_is_shock(), b.right_is_shock());
            let (wa, wb) = (a.wave_speeds(), b.wave_speeds());
            for k in 0..5 {
                assert_rel(wa[k], -wb[4 - k], 1e-13, "wave speed");
            }
            let t = 0.1;
            for i in 0..=200 {
                let x = 0.25 + (i as f64 - 100.0) * 0.0137;
                let qa = a.sample(x, t);
                let qb = mirror(b.sample(-x, t));
                // Skip points sitting exactly on a discontinuity.
                let xi = (x - 0.25) / t;
                if wa.iter().any(|w| (w - xi).abs() < 1e-9) {
                    continue;
                }
                assert_rel(qa.density, qb.density, 1e-12, "density");
                assert_rel(qa.pressure, qb.pressure, 1e-12, "pressure");
                assert!((qa.velocity - qb.velocity).abs() <= 1e-12 * (1.0 + qa.velocity.abs()));
            }
        }
    }

    #[test]
    fn vacuum_generation() {
        let g = 1.4;
        let (l, r) = (st(1.0, -4.0, 0.4), st(1.0, 4.0, 0.4));
        let s = RiemannProblem::new(l, r, g, 0.5).solve().unwrap();
        assert!(s.is_vacuum());
        assert!(!s.left_is_shock() && !s.right_is_shock());
        assert_eq!(s.star_pressure(), 0.0);
        let (q, reg) = s.sample_region(0.5, 1.0);
        assert_eq!(reg, Region::Vacuum);
        assert_eq!((q.density, q.pressure), (0.0, 0.0));
        // Fronts at u ± 2c/(γ−1), c = √(γ p/ρ).
        let c = (g * 0.4f64).sqrt();
        let w = s.wave_speeds();
        assert_rel(w[0], -4.0 - c, 1e-14, "left head");
        assert_rel(w[1], -4.0 + 5.0 * c, 1e-14, "left front");
        assert_rel(w[3], 4.0 - 5.0 * c, 1e-14, "right front");
        assert_rel(w[4], 4.0 + c, 1e-14, "right head");
        // Density drops to zero continuously at the fronts.
        let near = s.sample(0.5 + w[1] - 1e-6, 1.0);
        assert!(near.density > 0.0 && near.density < 1e-5);
        assert_eq!(s.sample_region(0.5 + w[1] - 1e-3, 1.0).1, Region::LeftFan);
        assert_eq!(s.sample_region(0.5 + w[3] + 1e-3, 1.0).1, Region::RightFan);
        assert_eq!(s.sample_region(0.5 + w[1] + 1e-3, 1.0).1, Region::Vacuum);
        assert_eq!(s.sample(-100.0, 1.0), l);
        assert_eq!(s.sample(100.0, 1.0), r);
        assert_eq!(specific_internal_energy(&q, g), 0.0);
        // Just below the critical Δu = 2(c_L + c_R)/(γ−1) there is no vacuum.
        let du = 0.999 * 2.0 * 5.0 * c;
        let s = solve(st(1.0, -du / 2.0, 0.4), st(1.0, du / 2.0, 0.4), g);
        assert!(!s.is_vacuum() && s.star_pressure() > 0.0);
    }

    #[test]
    fn cold_gas() {
        // Two cold streams colliding: p* = (γ+1)ρu²/2 exactly.
        let s = solve(st(1.0, 1.0, 0.0), st(1.0, -1.0, 0.0), 1.4);
        assert_rel(s.star_pressure(), 1.2, 1e-12, "p*");
        assert!(s.star_velocity().abs() < 1e-12);
        assert_rel(s.star_density_left(), 6.0, 1e-12, "rho*");
        // Strong shock into a cold gas compresses by (γ+1)/(γ−1).
        let s = solve(st(1.0, 0.0, 1.0), st(1.0, 0.0, 0.0), 1.4);
        assert_rel(s.star_density_right(), 6.0, 1e-12, "rho*R");
        // Cold, co-moving: nothing happens.
        let s = solve(st(1.0, 0.5, 0.0), st(2.0, 0.5, 0.0), 1.4);
        assert_eq!(s.star_pressure(), 0.0);
        assert_eq!(s.sample(-0.1, 1.0), st(1.0, 0.5, 0.0));
        assert_eq!(s.sample(1.1, 1.0), st(2.0, 0.5, 0.0));
    }

    #[test]
    fn invalid_input() {
        let ok = st(1.0, 0.0, 1.0);
        let msg = |p: RiemannProblem| match p.solve() {
            Err(ExactError::InvalidState(m)) => m,
            other => panic!("expected InvalidState, got {other:?}"),
        };
        assert!(msg(RiemannProblem::new(ok, ok, 1.0, 0.0)).contains("gamma"));
        assert!(msg(RiemannProblem::new(ok, ok, 0.5, 0.0)).contains("gamma"));
        assert!(msg(RiemannProblem::new(ok, ok, f64::NAN, 0.0)).contains("gamma"));
        let m = msg(RiemannProblem::new(st(-1.0, 0.0, 1.0), ok, 1.4, 0.0));
        assert!(m.contains("left density"), "{m}");
        let m = msg(RiemannProblem::new(ok, st(0.0, 0.0, 1.0), 1.4, 0.0));
        assert!(m.contains("right density"), "{m}");
        let m = msg(RiemannProblem::new(ok, st(f64::NAN, 0.0, 1.0), 1.4, 0.0));
        assert!(m.contains("right density"), "{m}");
        let m = msg(RiemannProblem::new(st(1.0, f64::NAN, 1.0), ok, 1.4, 0.0));
        assert!(m.contains("left velocity"), "{m}");
        let m = msg(RiemannProblem::new(ok, st(1.0, 0.0, -0.1), 1.4, 0.0));
        assert!(m.contains("right pressure"), "{m}");
        let m = msg(RiemannProblem::new(
            ok,
            st(1.0, 0.0, f64::INFINITY),
            1.4,
            0.0,
        ));
        assert!(m.contains("right pressure"), "{m}");
        assert!(msg(RiemannProblem::new(ok, ok, 1.4, f64::NAN)).contains("x0"));
        let e = RiemannProblem::new(ok, ok, 1.0, 0.0).solve().unwrap_err();
        assert!(e.to_string().contains("gamma"));
    }

    #[test]
    fn iteration_limit_is_reported() {
        let (l, r) = toro(3);
        let gas = Gas::new(1.4);
        let (sl, sr) = (Side::new(&gas, l), Side::new(&gas, r));
        match find_star_pressure(&gas, &sl, &sr, 0.0, 1) {
            Err(e @ ExactError::NotConverged { iterations: 1, .. }) => {
                assert!(e.to_string().contains("did not converge"))
            }
            other => panic!("expected NotConverged, got {other:?}"),
        }
        let p = find_star_pressure(&gas, &sl, &sr, 0.0, MAX_ITERATIONS).unwrap();
        assert_sig(p, 460.894, 5, "p*");
    }

    /// Extreme data (huge pressure/density ratios, γ close to 1, root near
    /// vacuum onset) still converge, to a bracketed root.
    #[test]
    fn extreme_data_converge() {
        let cases = [
            (st(5.26e-4, 0.1224, 1.09e-6), st(2.61e5, 10.74, 0.0), 1.0036),
            (st(2.19e5, 90.26, 3.97e-7), st(4.64e4, -0.2565, 0.0), 2.0628),
            (
                st(0.01016, -37.93, 7.633e-5),
                st(0.09295, 8.766, 1.126e-3),
                1.0084,
            ),
            (
                st(17.49, -0.6597, 13.31),
                st(1.799e-5, 600.7, 1.803e-6),
                1.0039,
            ),
            (st(1.0, 0.0, 1e10), st(1.0, 0.0, 1e-10), 1.4),
            (st(1e-8, 0.0, 1e-10), st(1e8, 0.0, 1e10), 5.0 / 3.0),
        ];
        for (l, r, g) in cases {
            let s = solve(l, r, g);
            let p = s.star_pressure();
            assert!(p.is_finite() && p >= 0.0, "{l:?} {r:?}");
            if p > 1e-200 {
                let gas = Gas::new(g);
                let f = |q: f64| {
                    let (fl, _) = Side::new(&gas, l).pressure_function(&gas, q);
                    let (fr, _) = Side::new(&gas, r).pressure_function(&gas, q);
                    fl + fr + r.velocity - l.velocity
                };
                assert!(f(p * (1.0 - 1e-11)) <= 0.0 && f(p * (1.0 + 1e-11)) >= 0.0);
            }
            for x in [-10.0, -0.5, 0.0, 0.5, 10.0] {
                let q = s.sample(x, 1.0);
                assert!(q.density.is_finite() && q.velocity.is_finite() && q.pressure.is_finite());
            }
        }
    }

    #[test]
    fn internal_energy() {
        assert_rel(
            specific_internal_energy(&st(0.5, 3.0, 0.2), 1.4),
            1.0,
            1e-15,
            "e",
        );
    }
}
