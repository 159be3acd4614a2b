//! The snapshot files `run --format` and `watch`'s `s` key write, in the
//! library's formats ([`sphgas::io::Format`]), with this binary's
//! provenance (scene, scheme, revision).

pub use sphgas::io::Format;
use sphgas::io::{Provenance, SnapshotInfo};

/// The git revision the binary was built from (tui/build.rs).
pub const REVISION: &str = env!("SPHGAS_REVISION");

/// `--format`'s parser: a format by name.
pub fn parse_format(name: &str) -> Result<Format, String> {
    Format::from_name(name).map_err(|e| e.to_string())
}

/// What a snapshot of `sim` from the scene named `scene` holds besides the
/// particles: its box and γ, and this binary's provenance.
pub fn provenance(scene: &str, sim: &dyn sphgas::Simulation) -> SnapshotInfo {
    sim.snapshot_info(Provenance {
        scene: scene.to_string(),
        scheme: sim.scheme_toml(),
        revision: REVISION.to_string(),
    })
}

/// Write `snapshot` as `dir/stem.<ext>` in each of `formats`, atomically.
/// Returns the files written, comma-separated.
pub fn write_snapshot(
    dir: &std::path::Path,
    stem: &str,
    snapshot: &sphgas::Snapshot,
    formats: &[Format],
    info: &SnapshotInfo,
) -> sphgas::Result<String> {
    let mut written = Vec::with_capacity(formats.len());
    for &f in formats {
        let path = dir.join(format!("{stem}.{}", f.extension()));
        sphgas::io::write_snapshot_file(&path, f, snapshot, info)?;
        written.push(path.display().to_string());
    }
    Ok(written.join(", "))
}
