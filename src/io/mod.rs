//! Files: snapshots as CSV, and gas particles read back from them
//! ([`csv`]); legacy binary VTK for ParaView, splash and sarracen
//! ([`vtk`]); checkpoints to resume a run bit for bit ([`checkpoint`]).

pub mod checkpoint;
pub mod csv;
pub mod vtk;

pub use csv::{read_particles, read_particles_file, write_csv, write_csv_file, ParticleTable};
pub use vtk::{read_vtk, write_vtk, write_vtk_file};
