//! Files: snapshots as CSV, and gas particles read back from them
//! ([`csv`]); checkpoints to resume a run bit for bit ([`checkpoint`]).

pub mod checkpoint;
pub mod csv;

pub use csv::{read_particles, read_particles_file, write_csv, write_csv_file, ParticleTable};
