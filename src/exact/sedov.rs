//! The Sedov–Taylor point blast: energy E released at a point (ν = 3), on
//! a line (ν = 2) or on a plane (ν = 1) in a cold gas of uniform density
//! ρ0. The flow is self-similar: the shock is at R(t) = ξ0 (E t²/ρ0)^(1/(ν+2))
//! and inside it, with λ = r/R and Ṙ = 2R/((ν+2)t),
//! u = Ṙ f(λ), ρ = ρ0 g(λ), p = ρ0 Ṙ² h(λ).
//!
//! f, g, h solve the similarity form of the Euler equations (continuity,
//! momentum, and entropy along particle paths), integrated here by RK4 in
//! ln λ from the strong-shock state at λ = 1 inwards. Near the centre g
//! vanishes like λ^(ν/(γ−1)) and the integration loses its accuracy, so
//! below the λ where g has fallen by [`CENTRE_DENSITY`] the centre's
//! asymptotic solution takes over: f = λ/γ, h constant. The energy
//! E = α ρ0 R^(ν+2)/t² fixes α, and ξ0 = α^(−1/(ν+2)) (for γ = 5/3:
//! ξ0 = 1.1517 in 3D, 1.1538 in 2D).

use super::State;
use crate::Result;
use std::f64::consts::PI;

/// Step in ln λ of the integration.
const STEP: f64 = 1e-3;
/// g/g(1) below which the centre's asymptotic solution is used.
const CENTRE_DENSITY: f64 = 1e-7;

/// The similarity solution for one γ and dimension.
#[derive(Clone, Debug)]
pub struct SedovTaylor {
    gamma: f64,
    dimension: usize,
    alpha: f64,
    /// (λ, f, g, h), λ decreasing from 1.
    table: Vec<[f64; 4]>,
}

impl SedovTaylor {
    /// The solution for adiabatic index `gamma` (> 1) in `dimension` 1, 2 or 3.
    pub fn new(gamma: f64, dimension: usize) -> Result<Self> {
        super::check_gas(gamma, dimension)?;
        let nu = dimension as f64;
        // R ∝ t^δ; k = (δ − 1)/δ = −ν/2.
        let k = -0.5 * nu;
        // y = (f, ln g, ln h) as functions of s = ln λ.
        let rhs = |s: f64, y: [f64; 3]| -> [f64; 3] {
            let l = s.exp();
            let (f, g, h) = (y[0], y[1].exp(), y[2].exp());
            let w = f - l;
            let c2 = gamma * h / g;
            let df = (c2 * (nu - 1.0) * f / l + 2.0 * k * h / g - k * f * w) / (w * w - c2);
            let dlg = (-(nu - 1.0) * f / l - df) / w;
            let dlh = gamma * dlg - 2.0 * k / w;
            [l * df, l * dlg, l * dlh]
        };
        let g1 = (gamma + 1.0) / (gamma - 1.0);
        let mut y = [2.0 / (gamma + 1.0), g1.ln(), (2.0 / (gamma + 1.0)).ln()];
        let mut s = 0.0;
        let row = |s: f64, y: &[f64; 3]| [s.exp(), y[0], y[1].exp(), y[2].exp()];
        let mut table = vec![row(s, &y)];
        // ∫ [½ g f² + h/(γ−1)] λ^(ν−1) dλ by the trapezoid rule in s.
        let integrand = |r: &[f64; 4]| {
            let [l, f, g, h] = *r;
            (0.5 * g * f * f + h / (gamma - 1.0)) * l.powf(nu)
        };
        let mut integral = 0.0;
        while table.last().expect("one row")[2] > CENTRE_DENSITY * g1 {
            let ds = -STEP;
            let add = |y: [f64; 3], k: [f64; 3], c: f64| {
                [y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2]]
            };
            let k1 = rhs(s, y);
            let k2 = rhs(s + 0.5 * ds, add(y, k1, 0.5 * ds));
            let k3 = rhs(s + 0.5 * ds, add(y, k2, 0.5 * ds));
            let k4 = rhs(s + ds, add(y, k3, ds));
            for i in 0..3 {
                y[i] += ds / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            s += ds;
            let next = row(s, &y);
            integral += 0.5 * STEP * (integrand(table.last().expect("one row")) + integrand(&next));
            table.push(next);
        }
        // The centre [0, λc]: h constant, g → 0 (kinetic energy negligible).
        let [lc, _, _, hc] = *table.last().expect("one row");
        integral += hc / (gamma - 1.0) * lc.powf(nu) / nu;
        let sigma = match dimension {
            1 => 2.0,
            2 => 2.0 * PI,
            _ => 4.0 * PI,
        };
        let alpha = sigma * 4.0 / ((nu + 2.0) * (nu + 2.0)) * integral;
        Ok(SedovTaylor {
            gamma,
            dimension,
            alpha,
            table,
        })
    }

    /// α of E = α ρ0 R^(ν+2)/t².
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// ξ0 = α^(−1/(ν+2)).
    pub fn xi0(&self) -> f64 {
        self.alpha.powf(-1.0 / (self.dimension as f64 + 2.0))
    }

    /// R(t) for energy `energy` in gas of density `density`.
    pub fn shock_radius(&self, energy: f64, density: f64, t: f64) -> f64 {
        let nu = self.dimension as f64;
        self.xi0() * (energy * t * t / density).powf(1.0 / (nu + 2.0))
    }

    /// (f, g, h) at λ ≤ 1.
    fn profile(&self, lambda: f64) -> [f64; 3] {
        let last = self.table.last().expect("one row");
        if lambda <= last[0] {
            // The centre: f = λ/γ, h constant, g ∝ λ^(ν/(γ−1)).
            let p = self.dimension as f64 / (self.gamma - 1.0);
            return [
                lambda / self.gamma,
                last[2] * (lambda / last[0]).powf(p),
                last[3],
            ];
        }
        // The table is in decreasing λ: the first row at or below λ.
        let k = self.table.partition_point(|r| r[0] > lambda).max(1);
        let (a, b) = (&self.table[k - 1], &self.table[k]);
        let t = (lambda.ln() - a[0].ln()) / (b[0].ln() - a[0].ln());
        // Linear in ln λ for f and h, in ln g for g (which varies as a power).
        [
            a[1] + t * (b[1] - a[1]),
            (a[2].ln() + t * (b[2].ln() - a[2].ln())).exp(),
            a[3] + t * (b[3] - a[3]),
        ]
    }

    /// Density, radial velocity and pressure at distance `r` from the
    /// centre at time `t` > 0 (the undisturbed cold gas beyond the shock).
    pub fn sample(&self, energy: f64, density: f64, r: f64, t: f64) -> State {
        let radius = self.shock_radius(energy, density, t);
        let lambda = r / radius;
        if lambda > 1.0 {
            return State {
                density,
                velocity: 0.0,
                pressure: 0.0,
            };
        }
        let speed = 2.0 * radius / ((self.dimension as f64 + 2.0) * t);
        let [f, g, h] = self.profile(lambda);
        State {
            density: density * g,
            velocity: speed * f,
            pressure: density * speed * speed * h,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xi0_and_alpha_match_the_published_constants() {
        // Sedov (1959), Kamm & Timmes (2007): γ = 1.4 spherical α = 0.851;
        // γ = 5/3: ξ0 = 1.1517 (3D), 1.1538 (2D).
        for (gamma, dimension) in [
            (1.4, 1),
            (1.4, 2),
            (1.4, 3),
            (5.0 / 3.0, 1),
            (5.0 / 3.0, 2),
            (5.0 / 3.0, 3),
        ] {
            let s = SedovTaylor::new(gamma, dimension).unwrap();
            println!(
                "γ = {gamma:.4}, {dimension}D: α = {:.5}, ξ0 = {:.5}",
                s.alpha(),
                s.xi0()
            );
        }
        let s = SedovTaylor::new(1.4, 3).unwrap();
        assert!((s.alpha() - 0.851).abs() < 5e-4, "α = {}", s.alpha());
        assert!((s.xi0() - 1.0328).abs() < 1e-4, "ξ0 = {}", s.xi0());
        let s = SedovTaylor::new(5.0 / 3.0, 3).unwrap();
        assert!((s.xi0() - 1.1517).abs() < 1e-4, "ξ0 = {}", s.xi0());
        let s = SedovTaylor::new(5.0 / 3.0, 2).unwrap();
        assert!((s.xi0() - 1.1538).abs() < 1e-4, "ξ0 = {}", s.xi0());
        assert!(SedovTaylor::new(1.0, 3).is_err());
        assert!(SedovTaylor::new(1.4, 4).is_err());
    }

    #[test]
    fn the_profile_starts_at_the_strong_shock_and_holds_the_energy() {
        for (gamma, dimension) in [(5.0 / 3.0, 3), (5.0 / 3.0, 2), (1.4, 1)] {
            let s = SedovTaylor::new(gamma, dimension).unwrap();
            let (e, rho0, t) = (2.0, 0.5, 0.3);
            let radius = s.shock_radius(e, rho0, t);
            let speed = 2.0 * radius / ((dimension as f64 + 2.0) * t);
            // Just behind the shock: the strong-shock jump.
            let behind = s.sample(e, rho0, radius * (1.0 - 1e-9), t);
            let jump = (gamma + 1.0) / (gamma - 1.0);
            assert!(
                (behind.density / (rho0 * jump) - 1.0).abs() < 1e-6,
                "{behind:?}"
            );
            assert!((behind.velocity / (2.0 * speed / (gamma + 1.0)) - 1.0).abs() < 1e-6);
            assert!(
                (behind.pressure / (2.0 * rho0 * speed * speed / (gamma + 1.0)) - 1.0).abs() < 1e-6
            );
            let ahead = s.sample(e, rho0, radius * 1.001, t);
            assert_eq!(
                (ahead.density, ahead.velocity, ahead.pressure),
                (rho0, 0.0, 0.0)
            );
            // The sampled profile holds E: ∫ (½ρu² + p/(γ−1)) dV over the blast.
            let n = 20_000;
            let shell = |r: f64| match dimension {
                1 => 2.0,
                2 => 2.0 * PI * r,
                _ => 4.0 * PI * r * r,
            };
            let total: f64 = (0..n)
                .map(|i| {
                    let r = (i as f64 + 0.5) / n as f64 * radius;
                    let q = s.sample(e, rho0, r, t);
                    (0.5 * q.density * q.velocity * q.velocity + q.pressure / (gamma - 1.0))
                        * shell(r)
                        * radius
                        / n as f64
                })
                .sum();
            assert!(
                (total / e - 1.0).abs() < 1e-3,
                "{dimension}D γ = {gamma}: E = {total}"
            );
            // At the centre the gas moves with u = r/(γ t)·(2/(ν+2))·... i.e. f = λ/γ.
            let centre = s.sample(e, rho0, 1e-4 * radius, t);
            assert!(
                (centre.velocity / (speed * 1e-4 / gamma) - 1.0).abs() < 1e-3,
                "{centre:?}"
            );
        }
    }
}
