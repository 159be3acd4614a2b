//! Snapshots as CSV, one row a gas particle; and gas particles read back
//! from such a file as initial conditions ([`read_particles`]).
//!
//! A snapshot opens with one comment line, then the header and the rows:
//!
//! ```text
//! # sphgas snapshot: t = 0.01, scene = "Seed shock tube, 2D strip", dimension = 2, revision = "91fbd1449bc4", scheme = { conductivity = 0.0, …, viscosity = { alpha = 1.0, … } }
//! id,x,y,vx,vy,rho,p,e,m,h
//! 0,-0.4886681692749787,0.012323201269144787,-0.008607329016903897,0.012711506796274618,0.9765396492063122,0.9781661934101528,1.5024984303584024,0.0005681818181818183,0.028945410990470526
//! ```
//!
//! After `# sphgas snapshot: ` the line is the body of a TOML inline table
//! (in Python: `tomllib.loads("s = {" + line.split(": ", 1)[1].strip() + "}")["s"]`):
//! `t` (a float, shortest round-trip), `dimension`, and where the host
//! knows them the `scene`'s name, the `revision` of the code and the
//! `scheme` (its TOML as an inline table). The column names are the ones
//! sarracen recognises (`x`, `y`, `z`, `vx`, `vy`, `vz`, `rho`, `m`, `h`;
//! `p` and `e` are read as plain columns). sarracen's and pandas'
//! `read_csv` take the first line for the header unless told about
//! comments: `sarracen.read_csv("final.csv", comment="#")` (tested with
//! sarracen 1.4.1). sarracen has no 1D: it reports a 1D file as 2D, its
//! y column falling back to the second column (`x`).

use super::Provenance;
use crate::diagnostics::Snapshot;
use crate::eos::IdealGas;
use crate::math::AXIS_NAMES;
use crate::{Error, Result};
use std::io::{BufRead, Write};

/// What the first line of a CSV snapshot starts with.
pub const COMMENT_PREFIX: &str = "# sphgas snapshot: ";

/// The first line of a CSV snapshot, without its newline (see the module
/// doc): [`COMMENT_PREFIX`], then `t`, the `scene`, the `dimension`, the
/// `revision` and the `scheme` as the body of a TOML inline table, the
/// ones `provenance` leaves empty left out.
pub fn comment_line(s: &Snapshot, provenance: &Provenance) -> String {
    let mut line = format!("{COMMENT_PREFIX}t = {:?}", s.time);
    if !provenance.scene.is_empty() {
        line.push_str(&format!(", scene = {}", toml_string(&provenance.scene)));
    }
    line.push_str(&format!(", dimension = {}", s.dimension));
    if !provenance.revision.is_empty() {
        line.push_str(&format!(
            ", revision = {}",
            toml_string(&provenance.revision)
        ));
    }
    if !provenance.scheme.trim().is_empty() {
        line.push_str(&format!(", scheme = {}", inline_toml(&provenance.scheme)));
    }
    line
}

/// `text` as a TOML basic string on one line: quotes, backslashes and
/// control characters escaped.
fn toml_string(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A TOML document (the scheme's) as one inline table, keys sorted; text
/// that does not parse as TOML, or would not fit one line, as a string.
fn inline_toml(text: &str) -> String {
    if let Ok(table) = text.parse::<toml::Table>() {
        let inline = toml::Value::Table(table).to_string();
        if !inline.contains(['\n', '\r']) {
            return inline;
        }
    }
    toml_string(text)
}

/// Write gas particles as CSV: the comment line ([`comment_line`]), the
/// header `id,x[,y[,z]],vx[,vy[,vz]],rho,p,e,m,h` (e: specific internal
/// energy, then the scheme's output columns by name) and a row a particle.
/// Numbers are written in full precision (shortest round-trip form), so
/// files are byte-identical for identical states and provenance.
pub fn write_csv<W: Write>(out: W, s: &Snapshot, provenance: &Provenance) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(out);
    writeln!(w, "{}", comment_line(s, provenance))?;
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

/// Write a snapshot to a CSV file ([`write_csv`]), atomically.
pub fn write_csv_file(
    path: &std::path::Path,
    s: &Snapshot,
    provenance: &Provenance,
) -> crate::Result<()> {
    super::write_atomic_with(path, |w| write_csv(w, s, provenance))
}

/// Gas particles read from a CSV file, columns flattened as in
/// [`Snapshot`] (`dimension` values per particle for position and velocity).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleTable {
    pub dimension: usize,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub mass: Vec<f64>,
    pub density: Vec<f64>,
    /// Specific internal energy.
    pub internal_energy: Vec<f64>,
}

impl ParticleTable {
    pub fn len(&self) -> usize {
        self.mass.len()
    }
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }
}

/// The columns [`read_particles`] knows, by role.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Column {
    Position(usize),
    Velocity(usize),
    Density,
    Pressure,
    Energy,
    Mass,
    /// `id` and `h`: read and checked as numbers, not used.
    Ignored,
}

/// Read gas particles in a `dimension`-D scene from CSV with the columns
/// [`write_csv`] writes, `id,x[,y[,z]],vx[,vy[,vz]],rho,p,e,m,h`, in any
/// order, or a subset:
///
/// - required: the positions (one column per axis), `m` and `rho`;
/// - `e`, or else `p` (then e = p / ((γ − 1) ρ) with the gas `gas`); when
///   both are given `e` is used and `p` only checked as a number;
/// - optional: each velocity component (default 0); `id` and `h`, which
///   are ignored (the particles get new ids in row order, and the scheme
///   its own h);
/// - a scheme's own columns ([`crate::hydro::OUTPUT_COLUMNS`]: `alpha`,
///   `alpha_u`, which a run with a switch writes) are checked as numbers
///   and ignored: the scheme starts them afresh, so a snapshot of any run
///   reads back;
/// - any other column is refused, and so is an axis beyond the dimension.
///
/// Every value must be a finite number, `m`, `rho`, `e` and `p` positive.
/// Blank lines and comment lines (starting with `#`, as the first line of
/// our snapshots does) are skipped, so a file with or without the comment
/// line reads the same. A bad value is refused with its row (counted
/// from 1 after the header), its line in the file and its column, as
/// argument `file`: `row 17 (line 18), column rho: not a number: "abc"`.
pub fn read_particles<R: BufRead>(
    input: R,
    dimension: usize,
    gas: &IdealGas,
) -> Result<ParticleTable> {
    let bad = |reason: String| Error::arg("file", reason);
    let mut lines = input.lines().enumerate();
    let header = loop {
        match lines.next() {
            None => return Err(bad("empty: no header line".into())),
            Some((_, line)) => {
                let line = line.map_err(|e| Error::Io(e.to_string()))?;
                if !skipped(&line) {
                    break line;
                }
            }
        }
    };
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let known = || {
        let mut k: Vec<String> = vec!["id".into()];
        k.extend(AXIS_NAMES[..dimension].iter().map(|a| a.to_string()));
        k.extend(AXIS_NAMES[..dimension].iter().map(|a| format!("v{a}")));
        k.extend(["rho", "p", "e", "m", "h"].map(String::from));
        k.extend(crate::hydro::OUTPUT_COLUMNS.map(String::from));
        k.join(", ")
    };
    let mut columns = Vec::with_capacity(names.len());
    for (c, name) in names.iter().enumerate() {
        let axis = |n: &str| AXIS_NAMES.iter().position(|a| *a == n);
        let column = match name.as_str() {
            "id" | "h" => Column::Ignored,
            n if crate::hydro::OUTPUT_COLUMNS.contains(&n) => Column::Ignored,
            "rho" => Column::Density,
            "p" => Column::Pressure,
            "e" => Column::Energy,
            "m" => Column::Mass,
            n => match (axis(n), n.strip_prefix('v').and_then(axis)) {
                (Some(a), _) if a < dimension => Column::Position(a),
                (_, Some(a)) if a < dimension => Column::Velocity(a),
                (Some(_), _) | (_, Some(_)) => {
                    return Err(bad(format!(
                        "header: column {name}: not an axis of a {dimension}D scene"
                    )))
                }
                _ => {
                    return Err(bad(format!(
                        "header: unknown column {name:?} (known: {})",
                        known()
                    )))
                }
            },
        };
        if column != Column::Ignored && columns.contains(&column) {
            return Err(bad(format!("header: column {name} given twice")));
        }
        if column == Column::Ignored && names[..c].contains(name) {
            return Err(bad(format!("header: column {name} given twice")));
        }
        columns.push(column);
    }
    let has = |c: Column| columns.contains(&c);
    for a in 0..dimension {
        if !has(Column::Position(a)) {
            return Err(bad(format!("header: missing column {}", AXIS_NAMES[a])));
        }
    }
    for (c, name) in [(Column::Mass, "m"), (Column::Density, "rho")] {
        if !has(c) {
            return Err(bad(format!("header: missing column {name}")));
        }
    }
    if !has(Column::Energy) && !has(Column::Pressure) {
        return Err(bad("header: missing column e (or p)".into()));
    }
    let mut t = ParticleTable {
        dimension,
        ..Default::default()
    };
    let mut row = 0;
    for (index, line) in lines {
        let line = line.map_err(|e| Error::Io(e.to_string()))?;
        if skipped(&line) {
            continue;
        }
        row += 1;
        let at = format!("row {row} (line {})", index + 1);
        let values: Vec<&str> = line.split(',').collect();
        if values.len() != names.len() {
            return Err(bad(format!(
                "{at}: {} values, the header has {} columns",
                values.len(),
                names.len()
            )));
        }
        let mut x = vec![0.0; dimension];
        let mut v = vec![0.0; dimension];
        let (mut m, mut rho, mut p, mut e) = (0.0, 0.0, None, None);
        for ((text, name), column) in values.iter().zip(&names).zip(&columns) {
            let value: f64 = text
                .trim()
                .parse()
                .map_err(|_| bad(format!("{at}, column {name}: not a number: {text:?}")))?;
            if !value.is_finite() {
                return Err(bad(format!("{at}, column {name}: not finite: {text:?}")));
            }
            let positive = |value: f64| {
                if value > 0.0 {
                    Ok(value)
                } else {
                    Err(bad(format!(
                        "{at}, column {name}: must be positive, got {value}"
                    )))
                }
            };
            match *column {
                Column::Position(a) => x[a] = value,
                Column::Velocity(a) => v[a] = value,
                Column::Density => rho = positive(value)?,
                Column::Pressure => p = Some(positive(value)?),
                Column::Energy => e = Some(positive(value)?),
                Column::Mass => m = positive(value)?,
                Column::Ignored => {}
            }
        }
        let e = match (e, p) {
            (Some(e), _) => e,
            (None, Some(p)) => gas.internal_energy(rho, p),
            (None, None) => unreachable!("the header has e or p"),
        };
        t.position.extend(x);
        t.velocity.extend(v);
        t.mass.push(m);
        t.density.push(rho);
        t.internal_energy.push(e);
    }
    Ok(t)
}

/// A line [`read_particles`] skips: blank, or a comment (`#` first).
fn skipped(line: &str) -> bool {
    let line = line.trim_start();
    line.is_empty() || line.starts_with('#')
}

/// [`read_particles`] from a file; a bad value's reason starts with the
/// file's path, an unreadable file is [`Error::Io`].
pub fn read_particles_file(
    path: &std::path::Path,
    dimension: usize,
    gas: &IdealGas,
) -> Result<ParticleTable> {
    let f = std::fs::File::open(path).map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
    read_particles(std::io::BufReader::new(f), dimension, gas).map_err(|e| match e {
        Error::InvalidArgument { name, reason } => Error::InvalidArgument {
            name,
            reason: format!("{}: {reason}", path.display()),
        },
        Error::Io(reason) => Error::Io(format!("{}: {reason}", path.display())),
        e => e,
    })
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
        write_csv(&mut out, &s, &Provenance::default()).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "# sphgas snapshot: t = 0.5, dimension = 2\n\
             id,x,y,vx,vy,rho,p,e,m,h,alpha\n\
             3,0.1,-0.25,1,0,0.3333333333333333,2,3,0.5,0.01,0.75\n"
        );
    }

    #[test]
    fn the_comment_line_carries_t_the_scene_the_revision_and_the_scheme_on_one_line() {
        let s = Snapshot {
            dimension: 3,
            time: 0.1 + 0.2,
            ..Default::default()
        };
        let from = Provenance {
            scene: "Seed tube, 3D \"hot\"\nsecond line".into(),
            scheme: "courant = 0.6\ndensity = \"summation\"\n\n[viscosity]\nalpha = 1.0\n".into(),
            revision: "91fbd14ab2c3-dirty".into(),
        };
        let line = comment_line(&s, &from);
        assert_eq!(
            line,
            "# sphgas snapshot: t = 0.30000000000000004, \
             scene = \"Seed tube, 3D \\\"hot\\\"\\nsecond line\", dimension = 3, \
             revision = \"91fbd14ab2c3-dirty\", \
             scheme = { courant = 0.6, density = \"summation\", viscosity = { alpha = 1.0 } }"
        );
        // What follows the prefix is a TOML inline table's body.
        let body = line.strip_prefix(COMMENT_PREFIX).unwrap();
        let table: toml::Table = format!("s = {{ {body} }}").parse().unwrap();
        let s = table["s"].as_table().unwrap();
        assert_eq!(s["t"].as_float(), Some(0.1 + 0.2));
        assert_eq!(
            s["scene"].as_str(),
            Some("Seed tube, 3D \"hot\"\nsecond line")
        );
        assert_eq!(s["dimension"].as_integer(), Some(3));
        assert_eq!(s["scheme"]["viscosity"]["alpha"].as_float(), Some(1.0));
        // t is a TOML float at any magnitude; a scheme that is not TOML is a string.
        let s = Snapshot {
            dimension: 1,
            time: 1e-7,
            ..Default::default()
        };
        let from = Provenance {
            scheme: "not = toml = at all".into(),
            ..Default::default()
        };
        assert_eq!(
            comment_line(&s, &from),
            "# sphgas snapshot: t = 1e-7, dimension = 1, scheme = \"not = toml = at all\""
        );
        let s = Snapshot { time: 2.0, ..s };
        assert_eq!(
            comment_line(&s, &Provenance::default()),
            "# sphgas snapshot: t = 2.0, dimension = 1"
        );
    }

    fn read(text: &str, dimension: usize) -> Result<ParticleTable> {
        read_particles(text.as_bytes(), dimension, &IdealGas::new(1.4).unwrap())
    }

    /// The reason of a refused file.
    fn refused(text: &str, dimension: usize) -> String {
        match read(text, dimension) {
            Err(Error::InvalidArgument { name, reason }) => {
                assert_eq!(name, "file");
                reason
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn a_written_snapshot_reads_back_exactly() {
        let s = Snapshot {
            dimension: 2,
            time: 0.5,
            id: vec![0, 1],
            position: vec![0.1, -0.25, 1.0 / 3.0, 0.7],
            velocity: vec![1.0, 0.0, -2e-17, 5.5],
            density: vec![1.0 / 3.0, 2.0],
            pressure: vec![2.0, 1.0],
            internal_energy: vec![3.0, 0.1],
            mass: vec![0.5, 0.25],
            smoothing_length: vec![0.01, 0.02],
            // A run with both switches writes their columns too: they are
            // read as numbers and left out.
            extra: vec![
                ("alpha".to_string(), vec![0.75, 1.0]),
                ("alpha_u".to_string(), vec![0.0, 0.02]),
            ],
            ..Default::default()
        };
        let from = Provenance {
            scene: "two, particles".into(),
            scheme: "courant = 0.3\n".into(),
            revision: "abc".into(),
        };
        let mut out = Vec::new();
        write_csv(&mut out, &s, &from).unwrap();
        let text = std::str::from_utf8(&out).unwrap();
        assert!(text.starts_with("# sphgas snapshot: t = 0.5, scene = \"two, particles\""));
        assert!(text.contains("\nid,x,y,vx,vy,rho,p,e,m,h,alpha,alpha_u\n"));
        let t = read(text, 2).unwrap();
        // Without the comment line, or with more comments and blank lines.
        let (_, bare) = text.split_once('\n').unwrap();
        assert_eq!(read(bare, 2).unwrap(), t);
        let noisy = format!(
            "\n  # made by hand\n{}\n# the end\n\n",
            text.replace("\n0,", "\n\n# row 1\n0,")
        );
        assert_eq!(read(&noisy, 2).unwrap(), t);
        assert_eq!(t.len(), 2);
        assert_eq!(
            (
                &t.position,
                &t.velocity,
                &t.mass,
                &t.density,
                &t.internal_energy
            ),
            (
                &s.position,
                &s.velocity,
                &s.mass,
                &s.density,
                &s.internal_energy
            )
        );
    }

    #[test]
    fn a_subset_of_columns_in_any_order_with_e_from_p() {
        let t = read("m,rho,p,x\n0.5,2.0,0.8,0.25\n\n0.5,1.0,0.4,0.75\n", 1).unwrap();
        assert_eq!(t.position, vec![0.25, 0.75]);
        assert_eq!(t.velocity, vec![0.0, 0.0]);
        assert!(
            (t.internal_energy[0] - 1.0).abs() < 1e-15,
            "0.8 / (0.4 × 2)"
        );
        assert!((t.internal_energy[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_files_are_refused_with_the_row_and_the_column() {
        let header = "id,x,y,vx,vy,rho,p,e,m,h\n";
        let good = "0,0.1,0.2,0,0,1,1,2.5,0.01,0.02\n";
        for (text, dimension, words) in [
            (
                format!("{header}{good}0,0.1,abc,0,0,1,1,2.5,0.01,0.02\n"),
                2,
                "row 2 (line 3), column y: not a number: \"abc\"",
            ),
            (
                format!("{header}{good}{good}0,0.1,0.2,0,0,-1,1,2.5,0.01,0.02\n"),
                2,
                "row 3 (line 4), column rho: must be positive, got -1",
            ),
            (
                format!("{header}0,0.1,0.2,0,0,1,1,2.5,0.01\n"),
                2,
                "row 1 (line 2): 9 values, the header has 10 columns",
            ),
            (
                format!("{header}0,0.1,0.2,0,0,1,1,inf,0.01,0.02\n"),
                2,
                "row 1 (line 2), column e: not finite",
            ),
            (
                format!("{header}0,0.1,0.2,0,0,1,1,0,0.01,0.02\n"),
                2,
                "column e: must be positive",
            ),
            (
                format!("{header}{good}"),
                1,
                "header: column y: not an axis of a 1D scene",
            ),
            (format!("{header}{good}"), 3, "header: missing column z"),
            ("x,y,rho,e\n".to_string(), 2, "header: missing column m"),
            ("x,y,m,e\n".to_string(), 2, "header: missing column rho"),
            (
                "x,y,m,rho\n".to_string(),
                2,
                "header: missing column e (or p)",
            ),
            (
                "x,y,m,rho,e,colour\n".to_string(),
                2,
                "header: unknown column \"colour\" (known: id, x, y, vx, vy, rho, p, e, m, h, alpha, alpha_u)",
            ),
            (
                "x,y,m,rho,e,alpha,alpha\n".to_string(),
                2,
                "header: column alpha given twice",
            ),
            (
                "x,y,m,rho,e,alpha_u\n0.1,0.2,0.01,1,2.5,abc\n".to_string(),
                2,
                "row 1 (line 2), column alpha_u: not a number: \"abc\"",
            ),
            (
                "x,y,m,rho,e,x\n".to_string(),
                2,
                "header: column x given twice",
            ),
            (String::new(), 2, "empty: no header line"),
            ("# only\n# comments\n".to_string(), 2, "empty: no header line"),
            (
                format!("# sphgas snapshot: t = 0.0, dimension = 2\n{header}{good}0,0.1,abc,0,0,1,1,2.5,0.01,0.02\n"),
                2,
                "row 2 (line 4), column y: not a number: \"abc\"",
            ),
        ] {
            let reason = refused(&text, dimension);
            assert!(reason.contains(words), "{reason:?} lacks {words:?}");
        }
    }
}
