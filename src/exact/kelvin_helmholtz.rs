//! The Kelvin–Helmholtz instability of a sharp interface between two
//! incompressible layers (Chandrasekhar 1961, §101): densities ρ1 and ρ2
//! sliding past each other at relative speed Δv. A ripple of wavenumber k
//! grows as exp(σ t) with
//!
//! σ = k Δv √(ρ1 ρ2) / (ρ1 + ρ2),
//!
//! without gravity or surface tension. A smoothed layer (width δ) grows
//! more slowly, and not at all for k δ ≳ 1; McNally et al. (2012) quote
//! τ_KH = 1/σ for their layer anyway, as the time unit.

use crate::{Error, Result};

/// Two layers in shear and the wavenumber of the ripple.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearLayer {
    /// ρ1 and ρ2 (which is which does not matter).
    pub densities: [f64; 2],
    /// Δv, the speed of one layer relative to the other.
    pub shear_velocity: f64,
    /// k = 2π / wavelength.
    pub wavenumber: f64,
}

impl ShearLayer {
    /// Positive densities, shear speed and wavenumber (arguments
    /// `density`, `shear_velocity`, `wavenumber`).
    pub fn new(densities: [f64; 2], shear_velocity: f64, wavenumber: f64) -> Result<Self> {
        for (name, v) in [
            ("density", densities[0]),
            ("density", densities[1]),
            ("shear_velocity", shear_velocity),
            ("wavenumber", wavenumber),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::arg(name, format!("must be positive, got {v}")));
            }
        }
        Ok(ShearLayer {
            densities,
            shear_velocity,
            wavenumber,
        })
    }

    /// σ = k Δv √(ρ1 ρ2) / (ρ1 + ρ2), the linear growth rate.
    pub fn growth_rate(&self) -> f64 {
        let [r1, r2] = self.densities;
        self.wavenumber * self.shear_velocity * (r1 * r2).sqrt() / (r1 + r2)
    }

    /// τ_KH = 1/σ.
    pub fn growth_time(&self) -> f64 {
        1.0 / self.growth_rate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn equal_layers_grow_at_half_k_dv_and_the_rate_is_symmetric() {
        let equal = ShearLayer::new([1.0, 1.0], 1.0, 2.0 * PI).unwrap();
        assert!((equal.growth_rate() - PI).abs() < 1e-15, "k Δv / 2");
        // McNally et al. 2012: ρ 1 and 2, Δv = 1, k = 4π: σ = 4π √2/3.
        let mcnally = ShearLayer::new([1.0, 2.0], 1.0, 4.0 * PI).unwrap();
        assert!((mcnally.growth_rate() - 5.923843917).abs() < 1e-8);
        assert!((mcnally.growth_time() - 0.168809).abs() < 1e-6);
        let swapped = ShearLayer::new([2.0, 1.0], 1.0, 4.0 * PI).unwrap();
        assert_eq!(swapped.growth_rate(), mcnally.growth_rate());
        assert!(ShearLayer::new([1.0, 0.0], 1.0, 1.0).is_err());
        assert!(ShearLayer::new([1.0, 1.0], 1.0, -1.0).is_err());
    }
}
