//! The snapshot file formats `run --format` and `watch`'s `s` key write:
//! CSV (the library's [`sphgas::io::write_csv`]) and legacy binary VTK
//! ([`sphgas::io::write_vtk`]).

/// A snapshot file format.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Csv,
    Vtk,
}

impl Format {
    /// The file name extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Vtk => "vtk",
        }
    }
}

/// Write `snapshot` as `dir/stem.<ext>` in each of `formats`; `title` goes
/// where a format keeps one. Returns the files written, comma-separated.
pub fn write_snapshot(
    dir: &std::path::Path,
    stem: &str,
    snapshot: &sphgas::Snapshot,
    formats: &[Format],
    title: &str,
) -> sphgas::Result<String> {
    let mut written = Vec::with_capacity(formats.len());
    for &f in formats {
        let path = dir.join(format!("{stem}.{}", f.extension()));
        match f {
            Format::Csv => sphgas::io::write_csv_file(&path, snapshot)?,
            Format::Vtk => sphgas::io::write_vtk_file(&path, snapshot, title)?,
        }
        written.push(path.display().to_string());
    }
    Ok(written.join(", "))
}
