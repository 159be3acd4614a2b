//! The commands: `run` ([`run`]) and `watch` ([`watch`]), the options
//! they share and the summary both print at the end ([`summary`]); `suite`
//! ([`suite`]), the hard cases, with its figures ([`plot`]); `bench`
//! ([`bench`]), speed against error across resolutions, schemes and a
//! peer's code, `measure` ([`measure`]), a snapshot's error measures, and
//! `decompose` ([`decompose`]), a scene split across ranks and its cost model.

pub mod bench;
pub mod checkpoint;
pub mod decompose;
pub mod measure;
pub mod plot;
pub mod run;
pub mod storage;
pub mod suite;
pub mod summary;
pub mod watch;

pub use crate::formats::{provenance, write_snapshot, Format};
use crate::scene::SceneSource;
use clap::Args;
use std::path::PathBuf;

/// The options `run` and `watch` share.
#[derive(Args, Debug, Clone, Default)]
pub struct RunOptions {
    /// Rescale the lattice so the run has about N gas particles.
    #[arg(long, value_name = "N")]
    pub particles: Option<usize>,
    /// Stop at this time instead of the scene's t_end.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Directory for snapshot_NNNN.csv and final.csv (created if missing);
    /// default: out/<scene file name without .toml>.
    #[arg(long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Write no files.
    #[arg(long, conflicts_with = "output")]
    pub no_output: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Snapshot formats, any of `csv` (the default), `hdf5` (SWIFT/GADGET
    /// layout, for h5py, swiftsimio and yt) and `vtk` (legacy binary, for
    /// ParaView, splash and sarracen), comma-separated.
    #[arg(long, value_delimiter = ',', value_name = "LIST",
          value_parser = crate::formats::parse_format)]
    pub format: Vec<Format>,
}

impl RunOptions {
    /// The formats to write (csv when none is named).
    pub fn formats(&self) -> Vec<Format> {
        if self.format.is_empty() {
            vec![Format::Csv]
        } else {
            let mut f = self.format.clone();
            f.dedup();
            f
        }
    }
}

impl RunOptions {
    /// The output directory, or `None` with `--no-output`.
    pub fn output_dir(&self, source: &SceneSource) -> Option<PathBuf> {
        if self.no_output {
            None
        } else {
            Some(
                self.output
                    .clone()
                    .unwrap_or_else(|| PathBuf::from("out").join(source.stem())),
            )
        }
    }
}
