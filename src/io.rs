//! Output files.

use crate::diagnostics::Snapshot;
use crate::math::AXIS_NAMES;
use std::io::Write;

/// Write gas particles as CSV with the header `id,x[,y[,z]],vx[,vy[,vz]],rho,p,e,m,h`
/// (e: specific internal energy). Numbers are written in full precision
/// (shortest round-trip form), so files are byte-identical for identical states.
pub fn write_csv<W: Write>(out: W, s: &Snapshot) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(out);
    let d = s.dimension;
    let mut header = String::from("id");
    for name in &AXIS_NAMES[..d] {
        header.push(',');
        header.push_str(name);
    }
    for name in &AXIS_NAMES[..d] {
        header.push_str(",v");
        header.push_str(name);
    }
    header.push_str(",rho,p,e,m,h");
    writeln!(w, "{header}")?;
    for k in 0..s.len() {
        write!(w, "{}", s.id[k])?;
        for a in 0..d {
            write!(w, ",{}", s.x(k, a))?;
        }
        for a in 0..d {
            write!(w, ",{}", s.v(k, a))?;
        }
        writeln!(
            w,
            ",{},{},{},{},{}",
            s.density[k], s.pressure[k], s.internal_energy[k], s.mass[k], s.smoothing_length[k]
        )?;
    }
    w.flush()
}

/// Write a snapshot to a file.
pub fn write_csv_file(path: &std::path::Path, s: &Snapshot) -> crate::Result<()> {
    let f = std::fs::File::create(path)
        .map_err(|e| crate::Error::Io(format!("{}: {e}", path.display())))?;
    write_csv(f, s).map_err(|e| crate::Error::Io(format!("{}: {e}", path.display())))
}
