//! The Gresho–Chan vortex (Gresho & Chan 1990; the form of Liska & Wendroff
//! 2003): a steady rotation whose centrifugal force the pressure gradient
//! balances, dp/dr = ρ v_φ²/r. With peak speed v0 at r = 0.2:
//!
//! - v_φ = 5 v0 r for r < 0.2, v0 (2 − 5r) for 0.2 ≤ r < 0.4, 0 beyond;
//! - p = p0 + ρ v0² · 12.5 r² for r < 0.2,
//!   p0 + ρ v0² (4 − 20r + 12.5 r² + 4 ln 5r) for 0.2 ≤ r < 0.4,
//!   p0 + ρ v0² (4 ln 2 − 2) beyond.
//!
//! The standard vortex has ρ = 1, v0 = 1, p0 = 5 (so p = 3 + 4 ln 2 outside).

use crate::{Error, Result};

/// The vortex's inner radius (peak speed) and outer radius (at rest beyond).
pub const INNER_RADIUS: f64 = 0.2;
pub const OUTER_RADIUS: f64 = 0.4;

/// A Gresho–Chan vortex of uniform density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GreshoVortex {
    /// v0, the rotation speed at r = 0.2 (counter-clockwise).
    pub peak_velocity: f64,
    /// p0, the pressure at the centre.
    pub central_pressure: f64,
    /// ρ, uniform.
    pub density: f64,
}

impl Default for GreshoVortex {
    /// The standard vortex: v0 = 1, p0 = 5, ρ = 1.
    fn default() -> Self {
        GreshoVortex {
            peak_velocity: 1.0,
            central_pressure: 5.0,
            density: 1.0,
        }
    }
}

impl GreshoVortex {
    /// A vortex of peak speed `peak_velocity` (> 0), central pressure
    /// `central_pressure` and density `density` (> 0). Refuses a vortex
    /// whose pressure is not positive everywhere (argument `central_pressure`).
    pub fn new(peak_velocity: f64, central_pressure: f64, density: f64) -> Result<Self> {
        for (name, v) in [("peak_velocity", peak_velocity), ("density", density)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::arg(name, format!("must be positive, got {v}")));
            }
        }
        if !(central_pressure.is_finite() && central_pressure > 0.0) {
            return Err(Error::arg(
                "central_pressure",
                format!("must be positive, got {central_pressure}"),
            ));
        }
        Ok(GreshoVortex {
            peak_velocity,
            central_pressure,
            density,
        })
    }

    /// v_φ at distance `r` from the centre.
    pub fn velocity(&self, r: f64) -> f64 {
        self.peak_velocity
            * if r < INNER_RADIUS {
                5.0 * r
            } else if r < OUTER_RADIUS {
                2.0 - 5.0 * r
            } else {
                0.0
            }
    }

    /// p at distance `r` from the centre (rises monotonically outwards).
    pub fn pressure(&self, r: f64) -> f64 {
        let r = r.min(OUTER_RADIUS);
        let rise = if r < INNER_RADIUS {
            12.5 * r * r
        } else {
            4.0 - 20.0 * r + 12.5 * r * r + 4.0 * (5.0 * r).ln()
        };
        self.central_pressure + self.density * self.peak_velocity.powi(2) * rise
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_vortex_has_its_published_values_and_is_continuous() {
        let v = GreshoVortex::default();
        assert_eq!(v.velocity(0.1), 0.5);
        assert_eq!(v.velocity(0.2), 1.0);
        assert!((v.velocity(0.3) - 0.5).abs() < 1e-15);
        assert_eq!(v.velocity(0.45), 0.0);
        assert_eq!(v.pressure(0.0), 5.0);
        assert!((v.pressure(0.1) - 5.125).abs() < 1e-15);
        assert!((v.pressure(0.2) - 5.5).abs() < 1e-15);
        assert!((v.pressure(0.4) - (3.0 + 4.0 * 2f64.ln())).abs() < 1e-14);
        assert!((v.pressure(0.7) - (3.0 + 4.0 * 2f64.ln())).abs() < 1e-14);
        for r in [INNER_RADIUS, OUTER_RADIUS] {
            let (below, above) = (v.pressure(r - 1e-12), v.pressure(r + 1e-12));
            assert!((below - above).abs() < 1e-10, "p jumps at {r}");
            let (below, above) = (v.velocity(r - 1e-12), v.velocity(r + 1e-12));
            assert!((below - above).abs() < 1e-10, "v jumps at {r}");
        }
    }

    #[test]
    fn the_pressure_gradient_balances_the_centrifugal_force() {
        let v = GreshoVortex::new(0.3, 1.0, 2.0).unwrap();
        for r in [0.05, 0.15, 0.25, 0.35, 0.5] {
            let dr = 1e-6;
            let dpdr = (v.pressure(r + dr) - v.pressure(r - dr)) / (2.0 * dr);
            let force = v.density * v.velocity(r).powi(2) / r;
            assert!((dpdr - force).abs() < 1e-8, "r = {r}: {dpdr} vs {force}");
        }
        assert!(GreshoVortex::new(0.0, 5.0, 1.0).is_err());
        assert!(GreshoVortex::new(1.0, -1.0, 1.0).is_err());
    }
}
