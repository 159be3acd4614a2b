//! What is measured of a disk scene (a scene with a `[disk]` table): the
//! library's disk reference — angular momentum about the disk's centre in
//! the x–y plane, the mass still inside R_max, and how far the radial
//! profile has moved (`DiskReference::profile_error`).

pub use sphgas::problem::{DiskReference, DiskTotals};

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use sphgas::problem::disk::{Barotrope, Disk};
    use sphgas::Snapshot;

    /// A disk of Σ₀ = 2, L = 1, R_max = 3 centred at (1, −1).
    pub fn disk_info() -> DiskReference {
        DiskReference {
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
    fn profile_error_is_the_worst_inner_annulus() {
        let d = disk_info();
        // Annuli of 0.15 about (1, -1), read at their centres with
        // cloud-in-cell weights: particles at R = 0.1 (annuli 0 and 1),
        // 1.0 (annuli 6 and 7) and 2.9 (annuli 18 and 19, beyond 0.8 R_max).
        let at = |r: f64, rho: f64| [1.0 + r, -1.0, 0.0, 0.0, 1.0, rho];
        let start = snapshot(&[at(0.1, 2.0), at(1.0, 1.0), at(2.9, 0.1)]);
        assert_eq!(d.profile_error(&start, &start), 0.0);
        // Annulus 6 falls by 10 %, the edge's annulus doubles (not counted).
        let now = snapshot(&[at(0.1, 2.0), at(1.0, 0.9), at(2.9, 0.2)]);
        assert!((d.profile_error(&start, &now) - 0.1).abs() < 1e-12);
        // A move within the tents of annuli 0 and 1 changes nothing…
        let now = snapshot(&[at(0.2, 2.0), at(1.0, 1.0), at(2.9, 0.1)]);
        assert_eq!(d.profile_error(&start, &now), 0.0);
        // …but out of them it empties annuli 0 and 1: 1.
        let now = snapshot(&[at(0.5, 2.0), at(1.0, 1.0), at(2.9, 0.1)]);
        assert_eq!(d.profile_error(&start, &now), 1.0);
    }
}
