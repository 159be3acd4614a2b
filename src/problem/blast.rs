//! Set-ups on a lattice for the point-blast and implosion problems, whose
//! exact solutions are [`crate::exact::SedovTaylor`] and [`crate::exact::Noh`]:
//! Sedov's blast deposits energy in the gas around a point; Noh's implosion
//! sets the gas falling in towards it.

use crate::diagnostics::Snapshot;
use crate::exact::{Noh, SedovTaylor, State};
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

/// The exact solution of a blast or an implosion scene.
#[derive(Clone, Debug)]
pub enum RadialSolution {
    /// Sedov–Taylor for `energy` in gas of density `density`.
    Sedov {
        exact: SedovTaylor,
        energy: f64,
        density: f64,
    },
    Noh(Noh),
}

/// A radial problem's reference: its exact solution about its centre
/// (what the suite measures against and `watch` draws over the profile).
#[derive(Clone, Debug)]
pub struct RadialReference {
    pub solution: RadialSolution,
    /// The centre, one coordinate per axis of the scene.
    pub centre: Vec<f64>,
}

impl RadialReference {
    /// Density, radial velocity and pressure at distance `r` at time `t`.
    pub fn sample(&self, r: f64, t: f64) -> State {
        match &self.solution {
            RadialSolution::Sedov {
                exact,
                energy,
                density,
            } => exact.sample(*energy, *density, r, t),
            RadialSolution::Noh(noh) => noh.sample(r, t),
        }
    }

    /// The shock's distance from the centre at time `t`.
    pub fn shock_radius(&self, t: f64) -> f64 {
        match &self.solution {
            RadialSolution::Sedov {
                exact,
                energy,
                density,
            } => exact.shock_radius(*energy, *density, t),
            RadialSolution::Noh(noh) => noh.shock_radius(t),
        }
    }

    /// The density of the gas the shock runs into.
    pub fn ambient_density(&self) -> f64 {
        match &self.solution {
            RadialSolution::Sedov { density, .. } => *density,
            RadialSolution::Noh(noh) => noh.density,
        }
    }
}

/// Distance of particle `k` of a snapshot from `centre` (the snapshot's axes).
pub fn distance(s: &Snapshot, k: usize, centre: &[f64]) -> f64 {
    (0..s.dimension)
        .map(|a| (s.x(k, a) - centre.get(a).copied().unwrap_or(0.0)).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The mean density in concentric shells about a centre out to `r_max`,
/// each half the median smoothing length of the particles inside `r_max`
/// thick: the radial profile that blast and implosion measures read.
#[derive(Clone, Debug, PartialEq)]
pub struct Shells {
    /// (shell's middle radius, mean density) of the non-empty shells, outwards.
    pub profile: Vec<(f64, f64)>,
}

impl Shells {
    pub fn new(s: &Snapshot, centre: &[f64], r_max: f64) -> Shells {
        let inside: Vec<usize> = (0..s.len())
            .filter(|&k| distance(s, k, centre) < r_max)
            .collect();
        let mut h: Vec<f64> = inside.iter().map(|&k| s.smoothing_length[k]).collect();
        h.sort_by(f64::total_cmp);
        let width = 0.5 * h.get(h.len() / 2).copied().unwrap_or(r_max);
        let bins = ((r_max / width).ceil() as usize).max(1);
        let mut sum = vec![(0.0, 0usize); bins];
        for &k in &inside {
            let b = ((distance(s, k, centre) / width) as usize).min(bins - 1);
            sum[b].0 += s.density[k];
            sum[b].1 += 1;
        }
        let profile = sum
            .into_iter()
            .enumerate()
            .filter(|(_, (_, n))| *n > 0)
            .map(|(b, (v, n))| ((b as f64 + 0.5) * width, v / n as f64))
            .collect();
        Shells { profile }
    }

    /// The largest shell density.
    pub fn max(&self) -> f64 {
        self.profile.iter().fold(f64::NAN, |a, p| a.max(p.1))
    }

    /// Coming in from outside, the radius where the profile first reaches
    /// `level`, interpolated linearly between two shells (NaN if never).
    pub fn outermost_crossing(&self, level: f64) -> f64 {
        let p = &self.profile;
        for k in (0..p.len()).rev() {
            if p[k].1 >= level {
                let Some(&(r_out, v_out)) = p.get(k + 1) else {
                    return p[k].0;
                };
                let (r_in, v_in) = p[k];
                return r_in + (v_in - level) / (v_in - v_out) * (r_out - r_in);
            }
        }
        f64::NAN
    }
}

/// The shock's radius as a position in mass: the radius of the ball that
/// holds, at the ambient density `ambient`, the mass of the gas whose
/// entropy function p/ρ^γ exceeds half the post-shock value `a_post` — the
/// gas the shock has passed (behind a Sedov–Taylor shock, all the gas that
/// was inside it at the start). Unlike a level crossing of the density
/// profile it does not see the kernel's smoothing of the density ahead of
/// the shock.
pub fn swept_mass_radius(s: &Snapshot, gamma: f64, a_post: f64, ambient: f64) -> f64 {
    let swept: f64 = (0..s.len())
        .filter(|&k| s.pressure[k] / s.density[k].powf(gamma) > 0.5 * a_post)
        .map(|k| s.mass[k])
        .sum();
    let unit_ball = match s.dimension {
        1 => 2.0,
        2 => std::f64::consts::PI,
        _ => 4.0 / 3.0 * std::f64::consts::PI,
    };
    (swept / (ambient * unit_ball)).powf(1.0 / s.dimension as f64)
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

    /// A ball of hot gas of radius 0.3 on a fine lattice: its swept-mass
    /// radius is 0.3 to the lattice's resolution, in 2D and 3D.
    #[test]
    fn the_swept_mass_radius_of_a_hot_ball_is_its_radius() {
        for (dimension, n) in [(2usize, 200usize), (3, 60)] {
            let dx = 1.0 / n as f64;
            let count = n.pow(dimension as u32);
            let mut position = Vec::with_capacity(count * dimension);
            for k in 0..count {
                let mut rest = k;
                for _ in 0..dimension {
                    position.push(-0.5 + (rest % n) as f64 * dx + 0.5 * dx);
                    rest /= n;
                }
            }
            let r = |k: usize| {
                position[k * dimension..(k + 1) * dimension]
                    .iter()
                    .map(|x| x * x)
                    .sum::<f64>()
                    .sqrt()
            };
            let pressure: Vec<f64> = (0..count)
                .map(|k| if r(k) < 0.3 { 2.0 } else { 1e-6 })
                .collect();
            let s = Snapshot {
                dimension,
                time: 0.0,
                id: (0..count as u64).collect(),
                velocity: vec![0.0; count * dimension],
                density: vec![2.0; count],
                pressure,
                internal_energy: vec![1.0; count],
                mass: vec![2.0 * dx.powi(dimension as i32); count],
                smoothing_length: vec![1.3 * dx; count],
                sound_speed: vec![1.0; count],
                extra: Vec::new(),
                position,
            };
            // p/ρ^γ: 2/2^γ inside, 1e-6/2^γ outside; the threshold 0.5 a_post
            // with a_post = 2/2^γ.
            let gamma = 5.0 / 3.0;
            let radius = swept_mass_radius(&s, gamma, 2.0 / 2f64.powf(gamma), 2.0);
            assert!((radius - 0.3).abs() < 0.5 * dx, "{dimension}D: {radius}");
        }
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
