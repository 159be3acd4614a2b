//! Ideal-gas equation of state (seed eq. 10).

use crate::{Error, Result};

/// p = (γ − 1) ρ E, c = √(γ p / ρ), for an adiabatic index γ > 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdealGas {
    pub gamma: f64,
}

impl IdealGas {
    /// The gas of adiabatic index `gamma`; refuses γ ≤ 1 or non-finite (argument `gamma`).
    pub fn new(gamma: f64) -> Result<Self> {
        if gamma.is_finite() && gamma > 1.0 {
            Ok(IdealGas { gamma })
        } else {
            Err(Error::arg(
                "gamma",
                format!("must be finite and > 1, got {gamma}"),
            ))
        }
    }
    /// Pressure from density and specific internal energy (eq. 10).
    #[inline(always)]
    pub fn pressure(&self, density: f64, internal_energy: f64) -> f64 {
        (self.gamma - 1.0) * density * internal_energy
    }
    /// Adiabatic sound speed.
    #[inline(always)]
    pub fn sound_speed(&self, density: f64, pressure: f64) -> f64 {
        (self.gamma * pressure / density).sqrt()
    }
    /// Adiabatic sound speed from the specific internal energy alone,
    /// √(γ (γ − 1) E).
    #[inline(always)]
    pub fn sound_speed_of_energy(&self, internal_energy: f64) -> f64 {
        (self.gamma * (self.gamma - 1.0) * internal_energy).sqrt()
    }
    /// Specific internal energy from density and pressure (inverse of eq. 10).
    #[inline(always)]
    pub fn internal_energy(&self, density: f64, pressure: f64) -> f64 {
        pressure / ((self.gamma - 1.0) * density)
    }
    /// Density from pressure and specific internal energy (inverse of eq. 10).
    #[inline(always)]
    pub fn density(&self, pressure: f64, internal_energy: f64) -> f64 {
        pressure / ((self.gamma - 1.0) * internal_energy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_and_its_inverses_agree() {
        let gas = IdealGas::new(1.4).unwrap();
        let (rho, e) = (0.125, 2.0);
        let p = gas.pressure(rho, e);
        assert!((p - 0.1).abs() < 1e-15);
        assert!((gas.internal_energy(rho, p) - e).abs() < 1e-15);
        assert!((gas.density(p, e) - rho).abs() < 1e-15);
        let c = gas.sound_speed(rho, p);
        assert!((gas.sound_speed_of_energy(e) - c).abs() < 1e-15);
        assert!(IdealGas::new(1.0).is_err());
        assert!(IdealGas::new(f64::NAN).is_err());
    }
}
