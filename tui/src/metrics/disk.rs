//! What is measured of a disk scene (a scene with a `[disk]` table):
//! angular momentum about the disk's centre in the x–y plane and the
//! mass still inside R_max (the per-particle R, j and v_φ are the library's
//! `Snapshot` methods).

use super::relative_change;
use sphgas::disk::Disk;
use sphgas::{Scene, Snapshot};

/// The disk of a scene, as its measures and the radial profile need it.
#[derive(Clone, Debug)]
pub struct DiskInfo {
    /// Centre in the x–y plane.
    pub centre: [f64; 2],
    /// The initial disk: Σ(R) = Σ₀/cosh(R/L) out to R_max, its total mass.
    pub profile: Disk,
}

impl DiskInfo {
    /// The disk of `scene`; `None` without one (or with a disk the scene's
    /// validation would refuse).
    pub fn of(scene: &Scene) -> Option<Self> {
        let spec = scene.disk.as_ref()?;
        let profile = spec.disk("disk", scene.gas.gamma, scene.dimension).ok()?;
        let c = spec.centre::<2>();
        Some(DiskInfo {
            centre: [c[0], c[1]],
            profile,
        })
    }

    /// R_max, the initial edge of the disk.
    pub fn radius(&self) -> f64 {
        self.profile.radius
    }

    /// L_z and the mass inside R_max of a snapshot.
    pub fn totals(&self, s: &Snapshot) -> DiskTotals {
        DiskTotals {
            angular_momentum: s.angular_momentum_z(self.centre),
            mass_within: (0..s.len())
                .filter(|&k| s.radius(k, self.centre) <= self.radius())
                .map(|k| s.mass[k])
                .sum(),
        }
    }

    /// The share of the disk's initial mass inside R_max.
    pub fn mass_fraction(&self, t: &DiskTotals) -> f64 {
        t.mass_within / self.profile.total_mass()
    }
}

/// What a disk conserves, or loses, of one snapshot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiskTotals {
    /// L_z = Σ m (Δx v_y − Δy v_x) about the centre.
    pub angular_momentum: f64,
    /// Σ m over the particles with R ≤ R_max.
    pub mass_within: f64,
}

impl DiskTotals {
    /// (L_z − L_z0)/|L_z0|, the drift of L_z since `start`.
    pub fn angular_momentum_drift(&self, start: &DiskTotals) -> f64 {
        relative_change(start.angular_momentum, self.angular_momentum)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use sphgas::disk::Barotrope;
    use std::f64::consts::PI;

    /// A disk of Σ₀ = 2, L = 1, R_max = 3 centred at (1, −1).
    pub fn disk_info() -> DiskInfo {
        DiskInfo {
            centre: [1.0, -1.0],
            profile: Disk::new(2.0, 1.0, 3.0, Barotrope::Isothermal { sound_speed: 0.1 }),
        }
    }

    /// A 2D snapshot of particles at `(x, y, v_x, v_y, mass, density)`.
    pub fn snapshot(rows: &[[f64; 6]]) -> Snapshot {
        Snapshot {
            dimension: 2,
            id: (0..rows.len() as u64).collect(),
            position: rows.iter().flat_map(|r| [r[0], r[1]]).collect(),
            velocity: rows.iter().flat_map(|r| [r[2], r[3]]).collect(),
            mass: rows.iter().map(|r| r[4]).collect(),
            density: rows.iter().map(|r| r[5]).collect(),
            pressure: rows.iter().map(|r| 0.01 * r[5]).collect(),
            internal_energy: vec![0.015; rows.len()],
            smoothing_length: vec![0.1; rows.len()],
            sound_speed: vec![0.1; rows.len()],
            ..Default::default()
        }
    }

    #[test]
    fn radius_rotation_and_angular_momentum_about_the_centre() {
        let d = disk_info();
        // (2, −1) is R = 1 east of the centre moving north at 3: v_φ = 3;
        // (1, 1) is R = 2 north moving east at 0.5: clockwise, v_φ = −0.5;
        // the centre itself has v_φ = 0 whatever it does.
        let s = snapshot(&[
            [2.0, -1.0, 0.0, 3.0, 1.0, 1.0],
            [1.0, 1.0, 0.5, 0.0, 2.0, 1.0],
            [1.0, -1.0, 4.0, 4.0, 5.0, 1.0],
            [4.0, 3.0, 0.0, 1.0, 1.5, 1.0],
        ]);
        assert_eq!(s.radius(0, d.centre), 1.0);
        assert_eq!(s.radius(1, d.centre), 2.0);
        assert_eq!(s.radius(3, d.centre), 5.0);
        assert_eq!(s.rotation_speed(0, d.centre), 3.0);
        assert_eq!(s.rotation_speed(1, d.centre), -0.5);
        assert_eq!(s.rotation_speed(2, d.centre), 0.0);
        // (3, 4) from the centre moving +y at 1: j = 3, v_φ = 3/5.
        assert_eq!(s.specific_angular_momentum(3, d.centre), 3.0);
        assert!((s.rotation_speed(3, d.centre) - 0.6).abs() < 1e-15);
        let t = d.totals(&s);
        // L_z = 1·3 + 2·(−2·0.5) + 5·0 + 1.5·3.
        assert_eq!(t.angular_momentum, 3.0 - 2.0 + 4.5);
        // R = 5 is beyond R_max = 3.
        assert_eq!(t.mass_within, 8.0);
    }

    #[test]
    fn a_rigidly_turning_ring_has_l_equal_m_r_squared_omega() {
        let d = disk_info();
        let (r, omega, n) = (2.0, 0.7, 12);
        let rows: Vec<[f64; 6]> = (0..n)
            .map(|j| {
                let (s, c) = (2.0 * PI * j as f64 / n as f64).sin_cos();
                [
                    1.0 + r * c,
                    -1.0 + r * s,
                    -omega * r * s,
                    omega * r * c,
                    0.25,
                    1.0,
                ]
            })
            .collect();
        let s = snapshot(&rows);
        let t = d.totals(&s);
        let expected = n as f64 * 0.25 * r * r * omega;
        assert!((t.angular_momentum - expected).abs() < 1e-12, "{t:?}");
        for k in 0..n {
            assert!((s.rotation_speed(k, d.centre) - omega * r).abs() < 1e-12);
        }
        // All of the ring's mass is inside R_max; the disk's mass is
        // ∫ 2πR Σ₀/cosh R dR to R = 3, by a fine midpoint sum.
        let disk_mass: f64 = (0..300_000)
            .map(|k| {
                let r = (k as f64 + 0.5) * 1e-5;
                2.0 * PI * r * 2.0 / r.cosh() * 1e-5
            })
            .sum();
        assert!((d.mass_fraction(&t) - 3.0 / disk_mass).abs() < 1e-9);
    }

    #[test]
    fn the_disk_of_a_scene() {
        let scene = crate::scene::tests::example("galactic_disk")
            .load(None, None)
            .unwrap();
        let d = DiskInfo::of(&scene).unwrap();
        assert_eq!(d.centre, [0.0, 0.0]);
        assert_eq!(d.radius(), 5.0);
        assert_eq!(d.profile.surface_density_at(0.0), 1.0);
        let tube = crate::scene::tests::small_scene(100);
        assert!(DiskInfo::of(&tube).is_none());
    }
}
