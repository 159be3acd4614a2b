//! What a run is judged by: snapshots of the gas (the engine's columns and
//! the scheme's output columns) and conserved totals. A problem's own
//! measures live with the problem ([`crate::problem`]).

use crate::particles::Particles;

/// The gas particles at one time, sorted by id, columns flattened
/// (`position` and `velocity` interleaved, `dimension` values per particle).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Snapshot {
    pub dimension: usize,
    pub time: f64,
    pub id: Vec<u64>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub density: Vec<f64>,
    pub pressure: Vec<f64>,
    pub internal_energy: Vec<f64>,
    pub mass: Vec<f64>,
    pub smoothing_length: Vec<f64>,
    pub sound_speed: Vec<f64>,
    /// The scheme's output columns, by name, in the particles' order.
    pub extra: Vec<(String, Vec<f64>)>,
}

impl Snapshot {
    pub fn from_particles<const D: usize>(p: &Particles<D>, time: f64) -> Self {
        let mut rows: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i].is_gas()).collect();
        rows.sort_unstable_by_key(|&i| p.id[i]);
        let scalar = |col: &[f64]| rows.iter().map(|&i| col[i]).collect::<Vec<f64>>();
        Snapshot {
            dimension: D,
            time,
            id: rows.iter().map(|&i| p.id[i]).collect(),
            position: rows
                .iter()
                .flat_map(|&i| p.position[i].iter().copied())
                .collect(),
            velocity: rows
                .iter()
                .flat_map(|&i| p.velocity[i].iter().copied())
                .collect(),
            density: scalar(&p.density),
            pressure: scalar(&p.pressure),
            internal_energy: scalar(&p.internal_energy),
            mass: scalar(&p.mass),
            smoothing_length: scalar(&p.smoothing_length),
            sound_speed: scalar(&p.sound_speed),
            extra: p
                .extra
                .iter()
                .filter(|c| c.spec.output)
                .map(|c| (c.spec.name.to_string(), scalar(&c.values)))
                .collect(),
        }
    }
    pub fn len(&self) -> usize {
        self.id.len()
    }
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    /// Coordinate `axis` of particle `k`.
    pub fn x(&self, k: usize, axis: usize) -> f64 {
        self.position[k * self.dimension + axis]
    }
    /// Velocity component `axis` of particle `k`.
    pub fn v(&self, k: usize, axis: usize) -> f64 {
        self.velocity[k * self.dimension + axis]
    }

    /// Cylindrical radius R of particle `k` about `centre` in the x–y plane
    /// (2D and 3D).
    pub fn radius(&self, k: usize, centre: [f64; 2]) -> f64 {
        (self.x(k, 0) - centre[0]).hypot(self.x(k, 1) - centre[1])
    }

    /// j = Δx v_y − Δy v_x of particle `k` about the z axis through
    /// `centre` (= R v_φ).
    pub fn specific_angular_momentum(&self, k: usize, centre: [f64; 2]) -> f64 {
        let (dx, dy) = (self.x(k, 0) - centre[0], self.x(k, 1) - centre[1]);
        dx * self.v(k, 1) - dy * self.v(k, 0)
    }

    /// v_φ = j/R of particle `k` about `centre`, counter-clockwise positive
    /// (0 at the centre).
    pub fn rotation_speed(&self, k: usize, centre: [f64; 2]) -> f64 {
        let r = self.radius(k, centre);
        if r > 0.0 {
            self.specific_angular_momentum(k, centre) / r
        } else {
            0.0
        }
    }

    /// L_z = Σ m j about `centre` (2D and 3D).
    pub fn angular_momentum_z(&self, centre: [f64; 2]) -> f64 {
        (0..self.len())
            .map(|k| self.mass[k] * self.specific_angular_momentum(k, centre))
            .sum()
    }

    /// The mean of `value(k)` over the particles in each of `bins` equal
    /// annuli about `centre` out to `r_max` (None for an empty annulus),
    /// e.g. the surface density Σ(R) of a 2D disk with `value = density`.
    pub fn radial_profile(
        &self,
        centre: [f64; 2],
        r_max: f64,
        bins: usize,
        value: impl Fn(usize) -> f64,
    ) -> Vec<Option<f64>> {
        let mut sum = vec![(0.0, 0usize); bins];
        for k in 0..self.len() {
            let b = (self.radius(k, centre) / r_max * bins as f64) as usize;
            if let Some(s) = sum.get_mut(b) {
                s.0 += value(k);
                s.1 += 1;
            }
        }
        sum.into_iter()
            .map(|(s, n)| (n > 0).then(|| s / n as f64))
            .collect()
    }

    /// [`Self::radial_profile`] with cloud-in-cell weights: annulus b is
    /// read at its centre R_b = (b + ½) ΔR, ΔR = `r_max`/`bins`, and a
    /// particle at R counts there with the tent weight
    /// max(0, 1 − |R − R_b|/ΔR) (the first annulus takes the particles
    /// inside R_0 whole, as no annulus lies within). The result is the
    /// weighted mean, continuous in the positions: a ring of particles that
    /// drifts across an annulus' edge moves the profile by as much as it
    /// moved, where the plain mean of the particles in each annulus jumps
    /// (by 2 % in one step in the seed's disk, when a ring near R = 2
    /// crossed it). None where no particle has weight.
    pub fn radial_profile_smooth(
        &self,
        centre: [f64; 2],
        r_max: f64,
        bins: usize,
        value: impl Fn(usize) -> f64,
    ) -> Vec<Option<f64>> {
        let width = r_max / bins as f64;
        let mut sum = vec![(0.0, 0.0); bins];
        for k in 0..self.len() {
            // s: the radius in annulus widths from the first centre.
            let s = self.radius(k, centre) / width - 0.5;
            if s < 0.0 {
                sum[0].0 += value(k);
                sum[0].1 += 1.0;
                continue;
            }
            let b = s.floor();
            let f = s - b;
            let b = b as usize;
            for (bin, w) in [(b, 1.0 - f), (b + 1, f)] {
                if let Some(acc) = sum.get_mut(bin).filter(|_| w > 0.0) {
                    acc.0 += w * value(k);
                    acc.1 += w;
                }
            }
        }
        sum.into_iter()
            .map(|(s, w)| (w > 0.0).then(|| s / w))
            .collect()
    }
}

/// Conserved totals of the gas. `wall_energy` (stored in Monaghan wall
/// forces) and `potential_energy` (in an external potential) are filled in
/// by the simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    pub mass: f64,
    pub momentum: [f64; 3],
    pub kinetic_energy: f64,
    pub internal_energy: f64,
    pub wall_energy: f64,
    /// Σ m Φ of the gas in the external potential (0 without one, or when
    /// the body force is a host's callback whose potential is unknown);
    /// Φ may be shifted by a constant.
    pub potential_energy: f64,
}

impl Totals {
    pub fn of<const D: usize>(p: &Particles<D>) -> Self {
        let mut t = Totals::default();
        for i in 0..p.len() {
            let m = p.mass[i];
            if p.kind[i].is_gas() {
                t.mass += m;
                for a in 0..D {
                    t.momentum[a] += m * p.velocity[i][a];
                }
                t.kinetic_energy += 0.5 * m * p.velocity[i].norm_squared();
                t.internal_energy += m * p.internal_energy[i];
            }
        }
        t
    }
    pub fn energy(&self) -> f64 {
        self.kinetic_energy + self.internal_energy + self.wall_energy + self.potential_energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2D snapshot of particles on the x axis at `radii`, with densities.
    fn on_axis(radii: &[f64], density: &[f64]) -> Snapshot {
        Snapshot {
            dimension: 2,
            id: (0..radii.len() as u64).collect(),
            position: radii.iter().flat_map(|&r| [r, 0.0]).collect(),
            velocity: vec![0.0; 2 * radii.len()],
            mass: vec![1.0; radii.len()],
            density: density.to_vec(),
            ..Default::default()
        }
    }

    #[test]
    fn the_smooth_profile_is_continuous_where_the_binned_one_jumps() {
        // Annuli of 1 out to 4 (centres 0.5, 1.5, 2.5, 3.5); a dense
        // particle at R = 1.5 and a light one crossing the edge R = 2.
        let profile = |r: f64, smooth: bool| {
            let s = on_axis(&[1.5, r], &[2.0, 1.0]);
            let value = |k: usize| s.density[k];
            if smooth {
                s.radial_profile_smooth([0.0, 0.0], 4.0, 4, value)
            } else {
                s.radial_profile([0.0, 0.0], 4.0, 4, value)
            }
        };
        let (below, above) = (2.0 - 1e-9, 2.0 + 1e-9);
        // The plain means jump: annulus 1 is (2 + 1)/2 just inside, 2 just outside.
        assert_eq!(profile(below, false)[1], Some(1.5));
        assert_eq!(profile(above, false)[1], Some(2.0));
        for smooth in [profile(below, true), profile(above, true)] {
            // Weights at R = 2: ½ in annuli 1 and 2; annulus 1 reads
            // (2·1 + 1·½)/(1 + ½) = 5/3, annulus 2 reads the light one alone.
            assert!((smooth[1].unwrap() - 5.0 / 3.0).abs() < 1e-8, "{smooth:?}");
            assert_eq!(smooth[2], Some(1.0));
            assert_eq!((smooth[0], smooth[3]), (None, None));
        }
        // Inside the first centre a particle counts whole in annulus 0;
        // beyond the last centre it fades out at R_max + ½ ΔR.
        let s = on_axis(&[0.2, 3.9, 4.6], &[3.0, 1.0, 5.0]);
        let p = s.radial_profile_smooth([0.0, 0.0], 4.0, 4, |k| s.density[k]);
        assert_eq!(p[0], Some(3.0));
        assert_eq!(p[3], Some(1.0));
    }
}
