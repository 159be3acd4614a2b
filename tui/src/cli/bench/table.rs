//! The rows of `bench.csv` (written) and a peer's `runs.csv` (read): plain comma-separated values, a field in double quotes when it
//! holds a comma or a quote (RFC 4180), an empty field for what does not
//! apply.

use crate::failure::Failure;
use sphgas::L1Errors;
use std::path::{Path, PathBuf};

/// The columns of `bench.csv`, in order.
pub const COLUMNS: [&str; 27] = [
    "tool",
    "revision",
    "scene",
    "scheme",
    "dimension",
    "particles",
    "steps",
    "force_evaluations",
    "threads",
    "repeats",
    "wall_median_s",
    "wall_min_s",
    "wall_max_s",
    "particle_steps_per_s",
    "measure",
    "error",
    "l1_rho",
    "l1_p",
    "l1_v",
    "t_cells",
    "t_pairs",
    "t_density",
    "t_rates",
    "t_boundaries",
    "t_other",
    "ns_pair_build",
    "ns_pair_rates",
];

/// The columns of a peer's `runs.csv`, in any order.
pub const PEER_COLUMNS: [&str; 12] = [
    "tool",
    "revision",
    "scheme",
    "particles",
    "steps",
    "force_evaluations",
    "threads",
    "repeats",
    "wall_median_s",
    "wall_min_s",
    "wall_max_s",
    "snapshot",
];

/// One run of `bench.csv`: a resolution × scheme of one tool.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    pub tool: String,
    pub revision: String,
    /// The scene file's stem.
    pub scene: String,
    /// The scheme's label.
    pub scheme: String,
    pub dimension: usize,
    /// Gas particles at t = 0.
    pub particles: usize,
    pub steps: u64,
    pub force_evaluations: Option<u64>,
    pub threads: Option<usize>,
    pub repeats: Option<usize>,
    pub wall_median: f64,
    pub wall_min: Option<f64>,
    pub wall_max: Option<f64>,
    /// The plotted error's name and value (none: the scene has no measure,
    /// or the run stopped).
    pub measure: Option<String>,
    pub error: Option<f64>,
    pub l1: Option<L1Errors>,
    /// Seconds per stage of the step (`Timings::stages`: cells, pairs,
    /// density, rates, boundaries, other) of the median run; ours only.
    pub stages: Option<[f64; 6]>,
    /// Wall nanoseconds per pair-list entry in the list builds and in the
    /// rates (`Timings::ns_per_entry`) of the median run; ours only.
    pub ns_per_pair: Option<(f64, f64)>,
}

impl Row {
    /// particles × steps / median wall seconds.
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_median
    }

    /// The row's fields in the order of [`COLUMNS`].
    fn fields(&self) -> Vec<String> {
        fn num<T: ToString>(v: Option<T>) -> String {
            v.map_or(String::new(), |v| v.to_string())
        }
        let finite = |v: f64| num(v.is_finite().then_some(v));
        let opt = |v: Option<f64>| v.map_or(String::new(), finite);
        let mut f = vec![
            self.tool.clone(),
            self.revision.clone(),
            self.scene.clone(),
            self.scheme.clone(),
            self.dimension.to_string(),
            self.particles.to_string(),
            self.steps.to_string(),
            num(self.force_evaluations),
            num(self.threads),
            num(self.repeats),
            finite(self.wall_median),
            opt(self.wall_min),
            opt(self.wall_max),
            finite(self.particle_steps_per_second()),
            self.measure.clone().unwrap_or_default(),
            opt(self.error),
        ];
        let l1 = self.l1.map(|e| [e.density, e.pressure, e.velocity]);
        f.extend((0..3).map(|k| opt(l1.map(|l| l[k]))));
        f.extend((0..6).map(|k| opt(self.stages.map(|s| s[k]))));
        f.push(opt(self.ns_per_pair.map(|n| n.0)));
        f.push(opt(self.ns_per_pair.map(|n| n.1)));
        f
    }
}

/// A field, quoted when it must be.
fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// The fields of one line (double quotes as [`quote`] writes them).
pub fn split(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, '"') if field.is_empty() => quoted = true,
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => {
                quoted = false;
                if chars.peek().is_some_and(|&c| c != ',') {
                    return Err("text after a closing quote".into());
                }
            }
            (_, c) => field.push(c),
        }
    }
    if quoted {
        return Err("a quote is not closed".into());
    }
    fields.push(field);
    Ok(fields)
}

/// `bench.csv`: the header, then one line a row.
pub fn to_csv(rows: &[Row]) -> String {
    let mut out = COLUMNS.join(",");
    out.push('\n');
    for row in rows {
        let fields: Vec<String> = row.fields().iter().map(|f| quote(f)).collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// A table read from a CSV file: its header and its lines, each with its
/// line number, checked against the columns it must have.
struct Records {
    path: PathBuf,
    names: Vec<String>,
    lines: Vec<(usize, Vec<String>)>,
}

impl Records {
    /// Read `path`, whose header must hold every one of `columns` and no other.
    fn read(path: &Path, columns: &[&str]) -> Result<Records, Failure> {
        let bad = |message: String| Failure {
            message: format!("{}: {message}", path.display()),
            bad_input: true,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(k, l)| {
                split(l)
                    .map(|f| (k + 1, f))
                    .map_err(|e| bad(format!("line {}: {e}", k + 1)))
            });
        let (_, names) = lines
            .next()
            .ok_or_else(|| bad("empty: no header line".into()))??;
        let names: Vec<String> = names.iter().map(|n| n.trim().to_string()).collect();
        for name in &names {
            if !columns.contains(&name.as_str()) {
                return Err(bad(format!(
                    "header: unknown column {name:?} (known: {})",
                    columns.join(", ")
                )));
            }
            if names.iter().filter(|n| *n == name).count() > 1 {
                return Err(bad(format!("header: column {name} given twice")));
            }
        }
        if let Some(missing) = columns.iter().find(|c| !names.iter().any(|n| n == *c)) {
            return Err(bad(format!("header: missing column {missing}")));
        }
        let lines: Vec<(usize, Vec<String>)> = lines.collect::<Result<_, _>>()?;
        for (row, (line, fields)) in lines.iter().enumerate() {
            if fields.len() != names.len() {
                return Err(bad(format!(
                    "row {} (line {line}): {} values, the header has {} columns",
                    row + 1,
                    fields.len(),
                    names.len()
                )));
            }
        }
        Ok(Records {
            path: path.to_path_buf(),
            names,
            lines,
        })
    }

    /// The rows, each as a [`Field`] reader.
    fn rows(&self) -> impl Iterator<Item = Fields<'_>> {
        self.lines
            .iter()
            .enumerate()
            .map(|(k, (line, values))| Fields {
                records: self,
                row: k + 1,
                line: *line,
                values,
            })
    }
}

/// One row of [`Records`], read field by field with errors that name the
/// file, the row and the column.
struct Fields<'a> {
    records: &'a Records,
    row: usize,
    line: usize,
    values: &'a [String],
}

impl Fields<'_> {
    fn bad(&self, column: &str, reason: String) -> Failure {
        Failure {
            message: format!(
                "{}: row {} (line {}), column {column}: {reason}",
                self.records.path.display(),
                self.row,
                self.line
            ),
            bad_input: true,
        }
    }

    /// The trimmed text of `column` (empty: missing).
    fn text(&self, column: &str) -> &str {
        let k = self
            .records
            .names
            .iter()
            .position(|n| n == column)
            .expect("a checked column");
        self.values[k].trim()
    }

    fn required(&self, column: &str) -> Result<String, Failure> {
        let t = self.text(column);
        if t.is_empty() {
            Err(self.bad(column, "empty".into()))
        } else {
            Ok(t.to_string())
        }
    }

    /// A number, or `None` for an empty field.
    fn optional<T: std::str::FromStr>(
        &self,
        column: &str,
        what: &str,
    ) -> Result<Option<T>, Failure> {
        let t = self.text(column);
        if t.is_empty() {
            return Ok(None);
        }
        t.parse()
            .map(Some)
            .map_err(|_| self.bad(column, format!("not {what}: {t:?}")))
    }

    fn number<T: std::str::FromStr>(&self, column: &str, what: &str) -> Result<T, Failure> {
        self.optional(column, what)?
            .ok_or_else(|| self.bad(column, "empty".into()))
    }

    /// Wall seconds: a positive finite number, or `None` if empty.
    fn seconds(&self, column: &str) -> Result<Option<f64>, Failure> {
        match self.optional::<f64>(column, "a number")? {
            Some(s) if !(s.is_finite() && s > 0.0) => {
                Err(self.bad(column, format!("must be positive, got {s}")))
            }
            s => Ok(s),
        }
    }
}

/// One row of a peer's `runs.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct PeerRun {
    pub tool: String,
    pub revision: String,
    pub scheme: String,
    pub particles: usize,
    pub steps: u64,
    pub force_evaluations: Option<u64>,
    pub threads: Option<usize>,
    pub repeats: Option<usize>,
    pub wall_median: f64,
    pub wall_min: Option<f64>,
    pub wall_max: Option<f64>,
    /// The final state's CSV file (in the results directory when relative).
    pub snapshot: PathBuf,
    /// Where the row is, for errors: `DIR/runs.csv: row 2 (line 3)`.
    pub at: String,
}

/// `DIR/runs.csv` of a peer's results: `tool`, `scheme`, `particles`,
/// `steps`, `wall_median_s` and `snapshot` required in every row; the
/// revision, the force evaluations, threads, repeats, and the wall's min and
/// max may be empty.
pub fn read_peer_runs(dir: &Path) -> Result<Vec<PeerRun>, Failure> {
    let path = dir.join("runs.csv");
    let records = Records::read(&path, &PEER_COLUMNS)?;
    let mut runs = Vec::new();
    for f in records.rows() {
        let whole = "a whole number";
        let particles: usize = f.number("particles", whole)?;
        if particles == 0 {
            return Err(f.bad("particles", "must be at least 1".into()));
        }
        runs.push(PeerRun {
            tool: f.required("tool")?,
            revision: f.text("revision").to_string(),
            scheme: f.required("scheme")?,
            particles,
            steps: f.number("steps", whole)?,
            force_evaluations: f.optional("force_evaluations", whole)?,
            threads: f.optional("threads", whole)?,
            repeats: f.optional("repeats", whole)?,
            wall_median: f
                .seconds("wall_median_s")?
                .ok_or_else(|| f.bad("wall_median_s", "empty".into()))?,
            wall_min: f.seconds("wall_min_s")?,
            wall_max: f.seconds("wall_max_s")?,
            snapshot: dir.join(f.required("snapshot")?),
            at: format!("{}: row {} (line {})", path.display(), f.row, f.line),
        });
    }
    if runs.is_empty() {
        return Err(Failure {
            message: format!("{}: no rows", path.display()),
            bad_input: true,
        });
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row() -> Row {
        Row {
            tool: "sphgas".into(),
            revision: "0123456789ab".into(),
            scene: "sod_seed_1d".into(),
            scheme: "wendland, C4".into(),
            dimension: 1,
            particles: 200,
            steps: 300,
            force_evaluations: Some(600),
            threads: Some(2),
            repeats: Some(3),
            wall_median: 0.25,
            wall_min: Some(0.2),
            wall_max: Some(0.5),
            measure: Some("L1(rho)".into()),
            error: Some(0.0375),
            l1: Some(L1Errors {
                density: 0.0375,
                pressure: 0.02,
                velocity: 0.05,
                count: 0,
            }),
            stages: Some([0.01, 0.02, 0.03, 0.1, 0.005, 1.0 / 3.0]),
            ns_per_pair: Some((4.5, 12.25)),
        }
    }

    #[test]
    fn rows_are_written_with_quotes_and_empty_fields() {
        let peer = Row {
            tool: "pysph".into(),
            scheme: "say \"gasd\"".into(),
            force_evaluations: None,
            threads: None,
            wall_min: None,
            wall_max: None,
            l1: None,
            stages: None,
            ns_per_pair: None,
            ..row()
        };
        let text = to_csv(&[row(), peer.clone()]);
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(COLUMNS.join(",").as_str()));
        assert_eq!(
            lines.next(),
            Some(
                "sphgas,0123456789ab,sod_seed_1d,\"wendland, C4\",1,200,300,600,2,3,0.25,0.2,0.5,240000,\
                 L1(rho),0.0375,0.0375,0.02,0.05,0.01,0.02,0.03,0.1,0.005,0.3333333333333333,4.5,12.25"
            )
        );
        assert_eq!(
            lines.next(),
            Some("pysph,0123456789ab,sod_seed_1d,\"say \"\"gasd\"\"\",1,200,300,,,3,0.25,,,240000,L1(rho),0.0375,,,,,,,,,,,")
        );
        // Read back, the quoted fields are whole again.
        let fields = split(text.lines().nth(2).unwrap()).unwrap();
        assert_eq!(fields.len(), COLUMNS.len());
        assert_eq!(fields[3], peer.scheme);
        assert_eq!(split("a,\"b,\"\"c\"\"\",").unwrap(), ["a", "b,\"c\"", ""]);
        assert!(split("\"open").is_err() && split("\"a\"b").is_err());
    }

    #[test]
    fn a_peers_runs_are_read_and_bad_ones_named() {
        let dir = tempfile::tempdir().unwrap();
        let write = |text: &str| std::fs::write(dir.path().join("runs.csv"), text).unwrap();
        write(
            "snapshot,tool,revision,scheme,particles,steps,force_evaluations,threads,repeats,wall_median_s,wall_min_s,wall_max_s\n\
             n200.csv,pysph,v1.0,\"gasd, adke\",200,412,824,1,3,1.5,1.4,1.7\n\
             \n\
             n400.csv,pysph,,gasd,400,800,,,,3.0,,\n",
        );
        let runs = read_peer_runs(dir.path()).unwrap();
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0].scheme, "gasd, adke");
        assert_eq!(runs[0].snapshot, dir.path().join("n200.csv"));
        assert_eq!((runs[0].steps, runs[0].force_evaluations), (412, Some(824)));
        assert_eq!((runs[1].revision.as_str(), runs[1].threads), ("", None));
        assert!(
            runs[1].at.ends_with("runs.csv: row 2 (line 4)"),
            "{}",
            runs[1].at
        );
        let refused = |text: &str| {
            write(text);
            read_peer_runs(dir.path()).unwrap_err().message
        };
        let header = PEER_COLUMNS.join(",");
        let e = refused(&format!("{header}\npysph,,gasd,200,many,,,,1.5,,,a.csv\n"));
        assert!(
            e.ends_with("row 1 (line 2), column steps: not a whole number: \"many\""),
            "{e}"
        );
        let e = refused(&format!("{header}\npysph,,gasd,200,10,,,,0,,,a.csv\n"));
        assert!(
            e.contains("column wall_median_s: must be positive, got 0"),
            "{e}"
        );
        let e = refused(&format!("{header}\npysph,,gasd,200,10,,,,1,,\n"));
        assert!(
            e.contains("row 1 (line 2): 11 values, the header has 12 columns"),
            "{e}"
        );
        let e = refused("tool,scheme\n");
        assert!(
            e.contains("header: unknown column") || e.contains("missing column"),
            "{e}"
        );
        let e = refused(&format!("{header},colour\n"));
        assert!(e.contains("unknown column \"colour\""), "{e}");
        let e = refused(&format!("{header}\n"));
        assert!(e.ends_with("runs.csv: no rows"), "{e}");
        std::fs::remove_file(dir.path().join("runs.csv")).unwrap();
        let e = read_peer_runs(dir.path()).unwrap_err();
        assert!(
            e.bad_input && e.message.contains("runs.csv"),
            "{}",
            e.message
        );
    }
}
