//! Ideal-gas equation of state (seed eq. 10).

/// p = (γ − 1) ρ E, c = √(γ p / ρ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdealGas {
    pub gamma: f64,
}

impl IdealGas {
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
    /// Specific internal energy from density and pressure (inverse of eq. 10).
    #[inline(always)]
    pub fn internal_energy(&self, density: f64, pressure: f64) -> f64 {
        pressure / ((self.gamma - 1.0) * density)
    }
}
