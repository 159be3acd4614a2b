//! Snapshots as CSV, one row a gas particle.

use crate::diagnostics::Snapshot;
use crate::math::AXIS_NAMES;
use std::io::Write;

/// Write gas particles as CSV with the header `id,x[,y[,z]],vx[,vy[,vz]],rho,p,e,m,h`
/// (e: specific internal energy), then the scheme's output columns by name. Numbers are written in full precision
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
    for (name, _) in &s.extra {
        header.push(',');
        header.push_str(name);
    }
    writeln!(w, "{header}")?;
    for k in 0..s.len() {
        write!(w, "{}", s.id[k])?;
        for a in 0..d {
            write!(w, ",{}", s.x(k, a))?;
        }
        for a in 0..d {
            write!(w, ",{}", s.v(k, a))?;
        }
        write!(
            w,
            ",{},{},{},{},{}",
            s.density[k], s.pressure[k], s.internal_energy[k], s.mass[k], s.smoothing_length[k]
        )?;
        for (_, values) in &s.extra {
            write!(w, ",{}", values[k])?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// Write a snapshot to a file.
pub fn write_csv_file(path: &std::path::Path, s: &Snapshot) -> crate::Result<()> {
    let f = std::fs::File::create(path)
        .map_err(|e| crate::Error::Io(format!("{}: {e}", path.display())))?;
    write_csv(f, s).map_err(|e| crate::Error::Io(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_in_full_precision_with_the_scheme_columns_last() {
        let s = Snapshot {
            dimension: 2,
            time: 0.5,
            id: vec![3],
            position: vec![0.1, -0.25],
            velocity: vec![1.0, 0.0],
            density: vec![1.0 / 3.0],
            pressure: vec![2.0],
            internal_energy: vec![3.0],
            mass: vec![0.5],
            smoothing_length: vec![0.01],
            sound_speed: vec![1.0],
            extra: vec![("alpha".to_string(), vec![0.75])],
        };
        let mut out = Vec::new();
        write_csv(&mut out, &s).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "id,x,y,vx,vy,rho,p,e,m,h,alpha\n3,0.1,-0.25,1,0,0.3333333333333333,2,3,0.5,0.01,0.75\n"
        );
    }
}
