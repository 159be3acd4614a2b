//! Snapshots as legacy binary VTK (`.vtk`), the one VTK flavour that
//! ParaView's readers, splash and sarracen all accept: an
//! UNSTRUCTURED_GRID of vertex cells, one per gas particle (in id order),
//! points as 3-vectors (zeros in unused axes), and the point data in one
//! FIELD block: `density`, `pressure`, `internal_energy`, `mass`,
//! `smoothing_length`, `sound_speed`, `velocity` (3 components), `id`
//! (unsigned 64-bit), then the scheme's output columns by name. Binary data
//! are big-endian, as the format requires. [`read_vtk`] reads such a file
//! back.

use crate::diagnostics::Snapshot;
use crate::Result;
use std::io::Write;
use std::path::Path;

/// Write `s` as legacy binary VTK (see the module doc).
pub fn write_vtk<W: Write>(out: W, s: &Snapshot, title: &str) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(out);
    let n = s.len();
    let d = s.dimension;
    // The title line is at most 256 characters, without a newline.
    let title: String = format!("sphgas snapshot t = {} {title}", s.time)
        .chars()
        .filter(|c| *c != '\n' && *c != '\r')
        .take(255)
        .collect();
    write!(
        w,
        "# vtk DataFile Version 3.0\n{title}\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS {n} double\n"
    )?;
    let three = |v: &[f64], k: usize| -> [f64; 3] {
        std::array::from_fn(|a| if a < d { v[k * d + a] } else { 0.0 })
    };
    for k in 0..n {
        for x in three(&s.position, k) {
            w.write_all(&x.to_be_bytes())?;
        }
    }
    write!(w, "\nCELLS {n} {}\n", 2 * n)?;
    for k in 0..n {
        w.write_all(&1i32.to_be_bytes())?;
        w.write_all(&(k as i32).to_be_bytes())?;
    }
    write!(w, "\nCELL_TYPES {n}\n")?;
    for _ in 0..n {
        // VTK_VERTEX
        w.write_all(&1i32.to_be_bytes())?;
    }
    let scalars: [(&str, &[f64]); 6] = [
        ("density", &s.density),
        ("pressure", &s.pressure),
        ("internal_energy", &s.internal_energy),
        ("mass", &s.mass),
        ("smoothing_length", &s.smoothing_length),
        ("sound_speed", &s.sound_speed),
    ];
    let arrays = scalars.len() + 2 + s.extra.len();
    write!(w, "\nPOINT_DATA {n}\nFIELD FieldData {arrays}\n")?;
    let column = |w: &mut std::io::BufWriter<W>, name: &str, v: &[f64]| -> std::io::Result<()> {
        writeln!(w, "{name} 1 {n} double")?;
        for x in v {
            w.write_all(&x.to_be_bytes())?;
        }
        writeln!(w)
    };
    for (name, v) in scalars {
        column(&mut w, name, v)?;
    }
    writeln!(w, "velocity 3 {n} double")?;
    for k in 0..n {
        for v in three(&s.velocity, k) {
            w.write_all(&v.to_be_bytes())?;
        }
    }
    write!(w, "\nid 1 {n} unsigned_long\n")?;
    for id in &s.id {
        w.write_all(&id.to_be_bytes())?;
    }
    writeln!(w)?;
    for (name, v) in &s.extra {
        column(&mut w, name, v)?;
    }
    w.flush()
}

/// Write a snapshot to a `.vtk` file (`title` goes into its title line),
/// atomically.
pub fn write_vtk_file(path: &Path, s: &Snapshot, title: &str) -> Result<()> {
    super::write_atomic_with(path, |w| write_vtk(w, s, title))
}

/// A legacy VTK file of [`write_vtk`] read back: the points (3 per
/// particle) and every FIELD array by name, as f64 (ids too).
#[derive(Clone, Debug, PartialEq)]
pub struct VtkPoints {
    pub title: String,
    pub points: Vec<f64>,
    pub arrays: Vec<(String, usize, Vec<f64>)>,
}

impl VtkPoints {
    /// The array called `name`: its components per point and values.
    pub fn array(&self, name: &str) -> Option<(usize, &[f64])> {
        self.arrays
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, c, v)| (*c, v.as_slice()))
    }
}

/// Read what [`write_vtk`] wrote (binary legacy VTK with double and
/// unsigned_long arrays); anything else is refused with the reason.
pub fn read_vtk(bytes: &[u8]) -> std::result::Result<VtkPoints, String> {
    let mut at = 0usize;
    let line = |at: &mut usize| -> std::result::Result<String, String> {
        let rest = &bytes[*at..];
        let end = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or("a line runs to the end")?;
        *at += end + 1;
        Ok(String::from_utf8_lossy(&rest[..end]).trim().to_string())
    };
    let take = |at: &mut usize, n: usize| -> std::result::Result<&[u8], String> {
        let out = bytes
            .get(*at..*at + n)
            .ok_or("the binary data run past the end")?;
        *at += n;
        Ok(out)
    };
    if !line(&mut at)?.starts_with("# vtk DataFile") {
        return Err("not a legacy VTK file".into());
    }
    let title = line(&mut at)?;
    if line(&mut at)? != "BINARY" {
        return Err("not a binary VTK file".into());
    }
    if line(&mut at)? != "DATASET UNSTRUCTURED_GRID" {
        return Err("not an unstructured grid".into());
    }
    let header = line(&mut at)?;
    let n: usize = header
        .strip_prefix("POINTS ")
        .and_then(|r| r.strip_suffix(" double"))
        .and_then(|r| r.parse().ok())
        .ok_or_else(|| format!("expected `POINTS n double`, found `{header}`"))?;
    let doubles = |b: &[u8]| -> Vec<f64> {
        b.chunks_exact(8)
            .map(|c| f64::from_be_bytes(c.try_into().unwrap()))
            .collect()
    };
    let points = doubles(take(&mut at, 24 * n)?);
    line(&mut at)?;
    let cells = line(&mut at)?;
    if cells != format!("CELLS {n} {}", 2 * n) {
        return Err(format!("unexpected `{cells}`"));
    }
    take(&mut at, 8 * n)?;
    line(&mut at)?;
    line(&mut at)?;
    take(&mut at, 4 * n)?;
    line(&mut at)?;
    if line(&mut at)? != format!("POINT_DATA {n}") {
        return Err("expected POINT_DATA".into());
    }
    let field = line(&mut at)?;
    let count: usize = field
        .strip_prefix("FIELD FieldData ")
        .and_then(|r| r.parse().ok())
        .ok_or_else(|| format!("expected `FIELD FieldData k`, found `{field}`"))?;
    let mut arrays = Vec::with_capacity(count);
    for _ in 0..count {
        let head = line(&mut at)?;
        let parts: Vec<&str> = head.split_whitespace().collect();
        let [name, components, rows, kind] = parts[..] else {
            return Err(format!("bad array header `{head}`"));
        };
        let components: usize = components.parse().map_err(|_| format!("bad `{head}`"))?;
        if rows.parse::<usize>() != Ok(n) {
            return Err(format!("`{name}` has {rows} rows, not {n}"));
        }
        let values = match kind {
            "double" => doubles(take(&mut at, 8 * components * n)?),
            "unsigned_long" => take(&mut at, 8 * components * n)?
                .chunks_exact(8)
                .map(|c| u64::from_be_bytes(c.try_into().unwrap()) as f64)
                .collect(),
            other => return Err(format!("`{name}` has the unread type {other}")),
        };
        line(&mut at)?;
        arrays.push((name.to_string(), components, values));
    }
    Ok(VtkPoints {
        title,
        points,
        arrays,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot() -> Snapshot {
        Snapshot {
            dimension: 2,
            time: 0.25,
            id: vec![3, 7],
            position: vec![0.1, 0.2, -0.3, 0.4],
            velocity: vec![1.0, -1.0, 0.5, 0.0],
            density: vec![1.0, 2.0],
            pressure: vec![0.5, 0.25],
            internal_energy: vec![1.5, 0.75],
            mass: vec![0.01, 0.01],
            smoothing_length: vec![0.05, 0.06],
            sound_speed: vec![1.1, 1.2],
            extra: vec![("alpha".into(), vec![0.1, 1.0])],
        }
    }

    #[test]
    fn a_vtk_file_reads_back_what_was_written() {
        let s = snapshot();
        let mut bytes = Vec::new();
        write_vtk(&mut bytes, &s, "scene").unwrap();
        let back = read_vtk(&bytes).unwrap();
        assert!(back.title.contains("t = 0.25"));
        assert_eq!(back.points, vec![0.1, 0.2, 0.0, -0.3, 0.4, 0.0]);
        assert_eq!(back.array("density"), Some((1, &[1.0, 2.0][..])));
        assert_eq!(
            back.array("velocity").unwrap().1,
            &[1.0, -1.0, 0.0, 0.5, 0.0, 0.0]
        );
        assert_eq!(back.array("id"), Some((1, &[3.0, 7.0][..])));
        assert_eq!(back.array("alpha"), Some((1, &[0.1, 1.0][..])));
        assert_eq!(back.arrays.len(), 9);
        assert!(read_vtk(b"id,x\n")
            .unwrap_err()
            .contains("not a legacy VTK"));
        assert!(read_vtk(&bytes[..bytes.len() / 2]).is_err());
    }
}
