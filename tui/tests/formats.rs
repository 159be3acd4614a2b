//! `run --format csv,vtk`: the legacy VTK snapshots hold what the CSV
//! snapshots hold (read back by our own reader), and a real reader of the
//! field, meshio (which reads legacy VTK as ParaView does), reads them to
//! the same numbers. meshio is installed with pip into a virtual
//! environment this test makes itself under the target directory; the
//! check is skipped, saying so, only when the package index cannot be reached.

mod common;

use common::scene;
use std::path::Path;
use std::process::Command;

/// Rows of a CSV snapshot by column name.
fn csv_columns(path: &Path) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut columns: Vec<(String, Vec<f64>)> = names.into_iter().map(|n| (n, Vec::new())).collect();
    for line in lines {
        for (k, v) in line.split(',').enumerate() {
            columns[k].1.push(v.parse().unwrap());
        }
    }
    columns
}

fn run_both_formats(out: &Path) {
    let run = Command::new(env!("CARGO_BIN_EXE_sphgas"))
        .args(["run", scene("sod_seed_2d.toml").to_str().unwrap()])
        .args(["--particles", "2000", "--t-end", "0.02", "--quiet"])
        .args(["--format", "csv,vtk", "--output", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn vtk_snapshots_hold_what_the_csv_ones_hold() {
    let dir = tempfile::tempdir().unwrap();
    run_both_formats(dir.path());
    for stem in ["snapshot_0000", "final"] {
        let csv = csv_columns(&dir.path().join(format!("{stem}.csv")));
        let col = |name: &str| &csv.iter().find(|(n, _)| n == name).unwrap().1;
        let bytes = std::fs::read(dir.path().join(format!("{stem}.vtk"))).unwrap();
        let vtk = sphgas::io::read_vtk(&bytes).unwrap();
        let n = col("id").len();
        assert!(n > 1900);
        assert_eq!(vtk.points.len(), 3 * n);
        for k in 0..n {
            assert_eq!(vtk.points[3 * k], col("x")[k]);
            assert_eq!(vtk.points[3 * k + 1], col("y")[k]);
            assert_eq!(vtk.points[3 * k + 2], 0.0);
        }
        for (ours, theirs) in [
            ("density", "rho"),
            ("pressure", "p"),
            ("internal_energy", "e"),
            ("mass", "m"),
            ("smoothing_length", "h"),
            ("id", "id"),
        ] {
            let (components, values) = vtk.array(ours).unwrap();
            assert_eq!(components, 1);
            assert_eq!(values, col(theirs).as_slice(), "{stem}: {ours}");
        }
        let (_, v) = vtk.array("velocity").unwrap();
        for k in 0..n {
            assert_eq!(
                [v[3 * k], v[3 * k + 1], v[3 * k + 2]],
                [col("vx")[k], col("vy")[k], 0.0]
            );
        }
    }
}

#[test]
fn meshio_reads_the_vtk_snapshots_to_the_csv_numbers() {
    let Some(python) = common::python_with("formats-venv", &["meshio==5.3.5"], "import meshio")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    run_both_formats(dir.path());
    let script = r#"
import csv, sys, meshio, numpy as np
vtk, table = sys.argv[1], sys.argv[2]
m = meshio.read(vtk)
rows = list(csv.DictReader(open(table)))
col = lambda k: np.array([float(r[k]) for r in rows])
assert m.cells[0].type == "vertex" and len(m.cells[0].data) == len(rows), "cells"
assert np.array_equal(m.points[:, 0], col("x")) and np.array_equal(m.points[:, 1], col("y")), "points"
assert np.all(m.points[:, 2] == 0.0)
for ours, theirs in [("density", "rho"), ("pressure", "p"), ("internal_energy", "e"),
                     ("mass", "m"), ("smoothing_length", "h")]:
    assert np.array_equal(m.point_data[ours], col(theirs)), ours
assert m.point_data["id"].dtype.kind == "u" and np.array_equal(m.point_data["id"], col("id").astype(np.uint64))
assert np.array_equal(m.point_data["velocity"][:, 0], col("vx"))
print("meshio", meshio.__version__, "read", len(rows), "points and", len(m.point_data), "arrays")
"#;
    let out = Command::new(&python)
        .args(["-c", script])
        .arg(dir.path().join("final.vtk"))
        .arg(dir.path().join("final.csv"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{said}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{said}");
    assert!(said.contains("read") && said.contains("8 arrays"), "{said}");
}
