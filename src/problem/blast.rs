//! Set-ups on a lattice for the point-blast and implosion problems, whose
//! exact solutions are [`crate::exact::SedovTaylor`] and [`crate::exact::Noh`]:
//! Sedov's blast deposits energy in the gas around a point; Noh's implosion
//! sets the gas falling in towards it.

use crate::math::Vector;
use crate::{Error, Result};

/// One gas particle of a set-up before it is added to the simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seed<const D: usize> {
    pub position: Vector<D>,
    pub velocity: Vector<D>,
    pub mass: f64,
    pub density: f64,
    pub internal_energy: f64,
}

/// Sedov–Taylor: add `energy` as internal energy, the same per unit mass, to
/// the particles within `radius` of `centre`. Refuses a radius with no
/// particle inside (argument `radius`).
pub fn deposit<const D: usize>(
    gas: &mut [Seed<D>],
    energy: f64,
    radius: f64,
    centre: Vector<D>,
) -> Result<()> {
    let inside = |s: &Seed<D>| (s.position - centre).norm() <= radius;
    let mass: f64 = gas.iter().filter(|s| inside(s)).map(|s| s.mass).sum();
    if mass == 0.0 {
        return Err(Error::arg(
            "radius",
            format!("no gas particle within {radius} of the centre"),
        ));
    }
    for s in gas.iter_mut().filter(|s| inside(s)) {
        s.internal_energy += energy / mass;
    }
    Ok(())
}

/// Noh: every particle moves at `speed` towards `centre` (a particle on the
/// centre stays at rest).
pub fn implode<const D: usize>(gas: &mut [Seed<D>], speed: f64, centre: Vector<D>) {
    for s in gas.iter_mut() {
        let d = s.position - centre;
        let r = d.norm();
        s.velocity = if r > 0.0 {
            d * (-speed / r)
        } else {
            Vector::<D>::zeros()
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice() -> Vec<Seed<2>> {
        (0..100)
            .map(|k| Seed {
                position: Vector::<2>::new(
                    -0.45 + 0.1 * (k % 10) as f64,
                    -0.45 + 0.1 * (k / 10) as f64,
                ),
                velocity: Vector::<2>::zeros(),
                mass: 0.01,
                density: 1.0,
                internal_energy: 1e-6,
            })
            .collect()
    }

    #[test]
    fn the_blast_energy_goes_to_the_particles_around_the_centre() {
        let mut gas = lattice();
        deposit(&mut gas, 1.0, 0.1, Vector::<2>::zeros()).unwrap();
        let hot: Vec<&Seed<2>> = gas.iter().filter(|s| s.internal_energy > 1.0).collect();
        assert_eq!(hot.len(), 4, "the four particles at (±0.05, ±0.05)");
        let added: f64 = gas
            .iter()
            .map(|s| s.mass * (s.internal_energy - 1e-6))
            .sum();
        assert!((added - 1.0).abs() < 1e-12);
        assert!(deposit(&mut gas, 1.0, 0.01, Vector::<2>::zeros()).is_err());
    }

    #[test]
    fn the_gas_falls_in_radially_at_the_given_speed() {
        let mut gas = lattice();
        let centre = Vector::<2>::new(0.05, 0.05);
        implode(&mut gas, 2.0, centre);
        for s in &gas {
            let d = s.position - centre;
            if d.norm() == 0.0 {
                assert_eq!(s.velocity, Vector::<2>::zeros());
            } else {
                assert!((s.velocity.norm() - 2.0).abs() < 1e-12);
                assert!(
                    (s.velocity.dot(&d) + 2.0 * d.norm()).abs() < 1e-12,
                    "inwards"
                );
            }
        }
    }
}
