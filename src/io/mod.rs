//! Files: snapshots as CSV, and gas particles read back from them
//! ([`csv`]); HDF5 in the SWIFT/GADGET layout for h5py, swiftsimio and yt,
//! read back as initial conditions too ([`hdf5`]); legacy binary VTK for
//! ParaView, splash and sarracen ([`vtk`]); checkpoints to resume a run bit
//! for bit ([`checkpoint`]).
//! [`write_snapshot_file`] writes a snapshot in a named [`Format`], always
//! atomically ([`write_atomic_with`]): a file that exists is complete.

pub mod checkpoint;
pub mod csv;
pub mod hdf5;
pub mod vtk;

pub use csv::{read_particles, read_particles_file, write_csv, write_csv_file, ParticleTable};
pub use hdf5::{read_hdf5, read_hdf5_particles, write_hdf5, write_hdf5_file, Hdf5Snapshot};
pub use vtk::{read_vtk, write_vtk, write_vtk_file};

use crate::diagnostics::Snapshot;
use crate::{Error, Result};
use std::io::Write;
use std::path::Path;

/// A snapshot file format. The codes are the C API's (`SPHGAS_FORMAT_*`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    Csv = 0,
    Vtk = 1,
    Hdf5 = 2,
}

impl Format {
    pub const ALL: [Format; 3] = [Format::Csv, Format::Vtk, Format::Hdf5];

    /// The name `--format` and scene files use, also the file extension.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Vtk => "vtk",
            Format::Hdf5 => "hdf5",
        }
    }

    /// The file name extension.
    pub fn extension(self) -> &'static str {
        self.name()
    }

    /// The format of a name ([`Format::name`]), or an error listing them.
    pub fn from_name(name: &str) -> Result<Format> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Format::ALL.iter().map(|f| f.name()).collect();
                Error::arg(
                    "format",
                    format!("`{name}` is not one of {}", names.join(", ")),
                )
            })
    }

    /// The format of a C API code, if it is one.
    pub fn from_code(code: i32) -> Option<Format> {
        Format::ALL.into_iter().find(|&f| f as i32 == code)
    }
}

/// Where a snapshot came from, for the formats that keep it: the scene's
/// name, the scheme (as its TOML) and the revision of the code that wrote
/// it. Empty strings where the host does not know.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Provenance {
    pub scene: String,
    pub scheme: String,
    pub revision: String,
}

/// What a snapshot file holds besides the particles: the box (lower and
/// upper corner, a value per axis), γ, and the provenance.
#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotInfo {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub gamma: f64,
    pub provenance: Provenance,
}

/// Write `snapshot` to `out` in `format`.
pub fn write_snapshot(
    out: &mut dyn Write,
    format: Format,
    snapshot: &Snapshot,
    info: &SnapshotInfo,
) -> std::io::Result<()> {
    match format {
        Format::Csv => write_csv(out, snapshot, &info.provenance),
        Format::Vtk => write_vtk(out, snapshot, &info.provenance.scene),
        Format::Hdf5 => write_hdf5(out, snapshot, info),
    }
}

/// Write `snapshot` to `path` in `format`, atomically.
pub fn write_snapshot_file(
    path: &Path,
    format: Format,
    snapshot: &Snapshot,
    info: &SnapshotInfo,
) -> Result<()> {
    write_atomic_with(path, |w| write_snapshot(w, format, snapshot, info))
}

/// The size in bytes of `snapshot`'s file in `format` (written to a
/// counter, not kept): what a run's snapshots will need on disk.
pub fn snapshot_size(
    format: Format,
    snapshot: &Snapshot,
    info: &SnapshotInfo,
) -> std::io::Result<u64> {
    struct Counter(u64);
    impl Write for Counter {
        fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
            self.0 += bytes.len() as u64;
            Ok(bytes.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut counter = Counter(0);
    write_snapshot(&mut counter, format, snapshot, info)?;
    Ok(counter.0)
}

/// About the size in bytes of `snapshot`'s file in `format` later in the
/// same run (as many particles): what a run's snapshots will need on
/// disk. The binary formats' size depends on the particle count alone.
/// CSV numbers are written in their shortest exact form, so at t = 0
/// (densities of 1, velocities of 0, lattice positions) they are shorter
/// than they will be: each is counted here at full precision (its next
/// float up), a zero as a velocity of a few per cent of the sound speed.
pub fn snapshot_size_estimate(
    format: Format,
    snapshot: &Snapshot,
    info: &SnapshotInfo,
) -> std::io::Result<u64> {
    if format != Format::Csv {
        return snapshot_size(format, snapshot, info);
    }
    let full = |v: &mut f64| {
        *v = if *v == 0.0 {
            -0.012345678901234567
        } else {
            v.next_up()
        }
    };
    let mut later = snapshot.clone();
    full(&mut later.time);
    for column in [
        &mut later.position,
        &mut later.velocity,
        &mut later.density,
        &mut later.pressure,
        &mut later.internal_energy,
        &mut later.mass,
        &mut later.smoothing_length,
        &mut later.sound_speed,
    ]
    .into_iter()
    .chain(later.extra.iter_mut().map(|(_, values)| values))
    {
        column.iter_mut().for_each(full);
    }
    snapshot_size(format, &later, info)
}

/// Write `bytes` to `path` atomically ([`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Write `path` through a temporary file in the same directory: `fill`
/// writes it (buffered), then it is flushed, synced and renamed over
/// `path`; the directory is synced after (best effort). A failure, a full
/// disk included, removes the temporary file and leaves `path` as it was:
/// a file at `path` is always complete.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let io = |e: std::io::Error| Error::Io(format!("{}: {e}", path.display()));
    let name = path
        .file_name()
        .ok_or_else(|| Error::Io(format!("{}: not a file name", path.display())))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let written = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(e));
    }
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}
