//! The quantities the views draw: [`Field`], its symbol and its value in a
//! snapshot and in an exact (1D Riemann or radial) state.

use sphgas::exact::{specific_internal_energy, State};
use sphgas::problem::blast::distance;
use sphgas::Snapshot;

/// The quantity drawn against x or R (and in the map).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field {
    Density,
    Pressure,
    VelocityX,
    /// v_φ about `centre` in the x–y plane (disk scenes, instead of v_x).
    Rotation {
        centre: [f64; 2],
    },
    Energy,
    /// v·r̂ about `centre` (blast and implosion scenes, instead of v_x).
    RadialVelocity {
        centre: [f64; 3],
    },
}

impl Field {
    pub const ALL: [Field; 4] = [
        Field::Density,
        Field::Pressure,
        Field::VelocityX,
        Field::Energy,
    ];

    /// The field after this one in `fields` (the first if it is not there).
    pub fn next(self, fields: &[Field]) -> Field {
        let k = fields.iter().position(|&f| f == self);
        fields[k.map_or(0, |k| (k + 1) % fields.len())]
    }
    pub fn symbol(self) -> &'static str {
        match self {
            Field::Density => "ρ",
            Field::Pressure => "p",
            Field::VelocityX => "v_x",
            Field::Rotation { .. } => "v_φ",
            Field::Energy => "e",
            Field::RadialVelocity { .. } => "v_r",
        }
    }
    /// The value of particle `k` of a snapshot.
    pub fn of(self, s: &Snapshot, k: usize) -> f64 {
        match self {
            Field::Density => s.density[k],
            Field::Pressure => s.pressure[k],
            Field::VelocityX => s.v(k, 0),
            Field::Rotation { centre } => s.rotation_speed(k, centre),
            Field::Energy => s.internal_energy[k],
            Field::RadialVelocity { centre } => {
                let r = distance(s, k, &centre);
                if r == 0.0 {
                    0.0
                } else {
                    (0..s.dimension)
                        .map(|a| s.v(k, a) * (s.x(k, a) - centre[a]))
                        .sum::<f64>()
                        / r
                }
            }
        }
    }
    /// The value in an exact state (1D Riemann, or radial: its velocity is
    /// v_r of a blast or v_φ of a vortex).
    pub fn of_exact(self, s: &State, gamma: f64) -> Option<f64> {
        Some(match self {
            Field::Density => s.density,
            Field::Pressure => s.pressure,
            // A radial state's velocity: v_r of a blast, v_φ of a vortex.
            Field::VelocityX | Field::RadialVelocity { .. } | Field::Rotation { .. } => s.velocity,
            Field::Energy => specific_internal_energy(s, gamma),
        })
    }
}
