//! The Gresho–Chan vortex: a steady rotation held by its pressure gradient
//! ([`crate::exact::GreshoVortex`]), on the regions' gas (2D, or a column
//! along z in 3D). It is judged by how well the gas keeps rotating at the
//! exact speed: L1 of v_φ, and the binned v_φ(R) for a plot.

use super::blast::Seed;
use crate::diagnostics::Snapshot;
use crate::eos::IdealGas;
use crate::exact::gresho::OUTER_RADIUS;
use crate::exact::GreshoVortex;
use crate::math::Vector;

/// A vortex about `centre` (x, y): the set-up and the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GreshoReference {
    pub vortex: GreshoVortex,
    pub centre: [f64; 2],
}

/// One annulus of a radial profile: its mid radius, the mean of the field
/// over its particles (None if it has none) and the exact value there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialBin {
    pub radius: f64,
    pub mean: Option<f64>,
    pub exact: f64,
}

impl GreshoReference {
    /// Set every particle rotating at v_φ(R) about the centre (v_z = 0) and
    /// give it the vortex's pressure p(R) through its internal energy
    /// (with its own density, by the gas law). R is the distance in the
    /// x–y plane, without periodic images.
    pub fn spin<const D: usize>(&self, gas: &mut [Seed<D>], eos: &IdealGas) {
        for s in gas.iter_mut() {
            let (dx, dy) = (
                s.position[0] - self.centre[0],
                s.position[1] - self.centre[1],
            );
            let r = dx.hypot(dy);
            let mut v = Vector::<D>::zeros();
            if r > 0.0 {
                let vphi = self.vortex.velocity(r);
                v[0] = -vphi * dy / r;
                v[1] = vphi * dx / r;
            }
            s.velocity = v;
            s.internal_energy = eos.internal_energy(s.density, self.vortex.pressure(r));
        }
    }

    /// L1(v_φ): the mean over the gas particles with R < 0.4 (the moving
    /// part of the vortex) of |v_φ − v_φ,exact(R)|. 0 if there are none.
    pub fn l1_rotation_speed(&self, s: &Snapshot) -> f64 {
        self.l1(s, |k, r| {
            (s.rotation_speed(k, self.centre) - self.vortex.velocity(r)).abs()
        })
    }

    /// L1(p): the mean over the same particles of |p − p_exact(R)|.
    pub fn l1_pressure(&self, s: &Snapshot) -> f64 {
        self.l1(s, |k, r| (s.pressure[k] - self.vortex.pressure(r)).abs())
    }

    fn l1(&self, s: &Snapshot, error: impl Fn(usize, f64) -> f64) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for k in 0..s.len() {
            let r = s.radius(k, self.centre);
            if r < OUTER_RADIUS {
                sum += error(k, r);
                n += 1;
            }
        }
        if n > 0 {
            sum / n as f64
        } else {
            0.0
        }
    }

    /// The mean v_φ in `bins` equal annuli out to `r_max`, with the exact
    /// v_φ at each annulus's mid radius.
    pub fn rotation_profile(&self, s: &Snapshot, r_max: f64, bins: usize) -> Vec<RadialBin> {
        s.radial_profile(self.centre, r_max, bins, |k| {
            s.rotation_speed(k, self.centre)
        })
        .into_iter()
        .enumerate()
        .map(|(b, mean)| {
            let radius = (b as f64 + 0.5) * r_max / bins as f64;
            RadialBin {
                radius,
                mean,
                exact: self.vortex.velocity(radius),
            }
        })
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 40 × 40 lattice on [−0.5, 0.5]² of unit density.
    fn lattice() -> Vec<Seed<2>> {
        (0..1600)
            .map(|k| Seed {
                position: Vector::<2>::new(
                    -0.4875 + 0.025 * (k % 40) as f64,
                    -0.4875 + 0.025 * (k / 40) as f64,
                ),
                velocity: Vector::<2>::zeros(),
                mass: 0.025 * 0.025,
                density: 1.0,
                internal_energy: 1.0,
            })
            .collect()
    }

    fn snapshot(gas: &[Seed<2>], eos: &IdealGas) -> Snapshot {
        Snapshot {
            dimension: 2,
            id: (0..gas.len() as u64).collect(),
            position: gas
                .iter()
                .flat_map(|s| s.position.iter().copied())
                .collect(),
            velocity: gas
                .iter()
                .flat_map(|s| s.velocity.iter().copied())
                .collect(),
            density: gas.iter().map(|s| s.density).collect(),
            pressure: gas
                .iter()
                .map(|s| eos.pressure(s.density, s.internal_energy))
                .collect(),
            mass: gas.iter().map(|s| s.mass).collect(),
            ..Default::default()
        }
    }

    #[test]
    fn the_set_up_is_the_exact_vortex_and_its_errors_are_zero() {
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let reference = GreshoReference {
            vortex: GreshoVortex::default(),
            centre: [0.0, 0.0],
        };
        let mut gas = lattice();
        reference.spin(&mut gas, &eos);
        let s = snapshot(&gas, &eos);
        assert!(reference.l1_rotation_speed(&s) < 1e-15);
        assert!(reference.l1_pressure(&s) < 1e-14);
        let fastest = (0..s.len())
            .map(|k| s.rotation_speed(k, [0.0, 0.0]))
            .fold(0.0, f64::max);
        assert!(fastest > 0.97 && fastest <= 1.0, "{fastest}");
        let profile = reference.rotation_profile(&s, 0.5, 10);
        assert_eq!(profile.len(), 10);
        assert!((profile[3].radius - 0.175).abs() < 1e-15);
        for bin in &profile {
            let mean = bin.mean.unwrap();
            assert!((mean - bin.exact).abs() < 0.05, "{bin:?}");
        }
        // A gas at rest is off by the mean v_φ inside R < 0.4.
        let mut rest = s.clone();
        rest.velocity.iter_mut().for_each(|v| *v = 0.0);
        let l1 = reference.l1_rotation_speed(&rest);
        assert!((l1 - 0.5).abs() < 0.02, "{l1}");
    }
}
