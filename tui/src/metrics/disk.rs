//! What is measured of a disk scene (a scene with a `[disk]` table): the
//! library's disk reference — angular momentum about the disk's centre in
//! the x–y plane and the mass still inside R_max.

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
}
