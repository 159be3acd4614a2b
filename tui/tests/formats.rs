//! `run --format csv,vtk`: the legacy VTK snapshots hold what the CSV
//! snapshots hold (read back by our own reader), and a real reader of the
//! field, meshio (which reads legacy VTK as ParaView does), reads them to
//! the same numbers. The CSV snapshots' comment line is TOML naming the
//! run, and sarracen reads the CSV snapshots (1D, 2D and 3D), comment line
//! and all, to our numbers with its special columns found. meshio and
//! sarracen are installed with pip, each into a virtual environment this
//! test makes itself under the target directory; a check is skipped,
//! saying so, only when the package index cannot be reached.

mod common;

use common::scene;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Rows of a CSV snapshot by column name (the comment lines, `#` first,
/// skipped).
fn csv_columns(path: &Path) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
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

/// The first line of each CSV snapshot is `# sphgas snapshot: ` and a TOML
/// inline table's body naming the run: its time, the scene's name, the
/// dimension, the revision and the scheme, the same as the HDF5 snapshot of
/// the same step holds (written by another code path) and as the scene's
/// `[scheme]` sets (the seed's scheme, not the default one).
#[test]
fn the_csv_comment_line_is_toml_naming_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let run = Command::new(env!("CARGO_BIN_EXE_sphgas"))
        .args(["run", scene("sod_seed_1d_paper.toml").to_str().unwrap()])
        .args(["--particles", "200", "--t-end", "0.15", "--quiet"])
        .args(["--format", "csv,hdf5", "--output", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for (stem, t) in [
        ("snapshot_0000", 0.0),
        ("snapshot_0001", 0.1),
        ("final", 0.15),
    ] {
        let text = std::fs::read_to_string(out.join(format!("{stem}.csv"))).unwrap();
        let (first, rest) = text.split_once('\n').unwrap();
        assert!(
            rest.starts_with("id,x,vx,rho,p,e,m,h\n"),
            "{stem}: {rest:.40}"
        );
        assert_eq!(rest.lines().filter(|l| l.starts_with('#')).count(), 0);
        let body = first
            .strip_prefix("# sphgas snapshot: ")
            .unwrap_or_else(|| panic!("{stem}: {first}"));
        let table: toml::Table = format!("s = {{ {body} }}")
            .parse()
            .unwrap_or_else(|e| panic!("{stem}: {first}: {e}"));
        let c = table["s"].as_table().unwrap();
        let mut keys: Vec<&str> = c.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(keys, ["dimension", "revision", "scene", "scheme", "t"]);
        assert_eq!(c["t"].as_float(), Some(t), "{stem}");
        assert_eq!(
            c["scene"].as_str(),
            Some("Seed shock tube, 1D, the seed's scheme")
        );
        assert_eq!(c["dimension"].as_integer(), Some(1));
        let h5 = sphgas::io::read_hdf5(&out.join(format!("{stem}.hdf5"))).unwrap();
        assert_eq!(h5.snapshot.time, t);
        assert_eq!(
            c["revision"].as_str(),
            Some(h5.provenance.revision.as_str())
        );
        assert_eq!(c["scene"].as_str(), Some(h5.provenance.scene.as_str()));
        let scheme: toml::Table = h5.provenance.scheme.parse().unwrap();
        assert_eq!(c["scheme"].as_table(), Some(&scheme), "{stem}");
        let scheme = &c["scheme"];
        for (key, value) in [
            ("kernel", "cubic_spline"),
            ("density", "continuity"),
            ("smoothing", "fixed"),
            ("energy", "symmetric"),
            ("integrator", "rk2"),
        ] {
            assert_eq!(scheme[key].as_str(), Some(value), "scheme.{key}");
        }
        assert_eq!(scheme["eta"].as_float(), Some(2.0));
        assert_eq!(scheme["courant"].as_float(), Some(0.3));
        assert_eq!(scheme["viscosity"]["alpha"].as_float(), Some(1.0));
    }
}

/// A Python with sarracen 1.4.1 and the pandas it reads CSV with (pinned
/// too: the dtypes checked are pandas'). sarracen 1.4.1 imports
/// scikit-learn without requiring it, so that is installed beside it.
fn python_with_sarracen() -> Option<PathBuf> {
    common::python_with(
        "sarracen-venv",
        &["sarracen==1.4.1", "pandas==3.1.2", "scikit-learn==1.9.1"],
        "import importlib.metadata as m, sarracen\n\
         assert (m.version('sarracen'), m.version('pandas')) == ('1.4.1', '3.1.2')",
    )
}

#[test]
fn meshio_reads_the_vtk_snapshots_to_the_csv_numbers() {
    let Some(python) = common::python_with("formats-venv", &["meshio==5.3.5"], "import meshio")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    run_both_formats(dir.path());
    let script = r##"
import csv, sys, meshio, numpy as np
vtk, table = sys.argv[1], sys.argv[2]
m = meshio.read(vtk)
rows = list(csv.DictReader(l for l in open(table) if not l.startswith("#")))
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
"##;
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

/// `sphgas run` on `scene` with `args` into `out`, CSV only.
fn run_csv(scene: &Path, args: &[&str], out: &Path) {
    let run = Command::new(env!("CARGO_BIN_EXE_sphgas"))
        .arg("run")
        .arg(scene)
        .args(args)
        .args([
            "--quiet",
            "--format",
            "csv",
            "--output",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// Reads each CSV snapshot named on its command line as a user would,
/// `sarracen.read_csv(path, comment="#")`, and prints a line `file path`,
/// then what it found: a line `key value` for the comment line's t, scene
/// and dimension (read as the TOML it is), the rows, sarracen's dimension
/// and special columns, in 3D the centre of mass of the gas at x > 0,
/// whether `read_csv` without `comment` finds x, the dtype of each special
/// column; a line `column name v1,v2,…` (shortest round-trip) per special
/// column and for `id`.
const SARRACEN_SCRIPT: &str = r##"
import sys, tomllib, sarracen, numpy as np

def read(path):
    first = open(path).readline()
    assert first.startswith("# sphgas snapshot: "), first
    meta = tomllib.loads("s = {" + first.split(": ", 1)[1].strip() + "}")["s"]
    sdf = sarracen.read_csv(path, comment="#")
    print("sarracen", sarracen.__version__)
    print("t", repr(meta["t"]))
    print("scene", meta["scene"])
    print("dimension", meta["dimension"])
    print("rows", len(sdf))
    print("get_dim", sdf.get_dim())
    cols = dict(x=sdf.xcol, y=sdf.ycol, z=sdf.zcol, vx=sdf.vxcol, vy=sdf.vycol, vz=sdf.vzcol,
                rho=sdf.rhocol, m=sdf.mcol, h=sdf.hcol)
    print("special", " ".join(f"{k}={v}" for k, v in cols.items()))
    if sdf.zcol is not None:  # sarracen 1.4.1's centre_of_mass needs a z column
        half = sdf[sdf[sdf.xcol] > 0]  # of the gas at x > 0: not 0 by symmetry
        print("centre_of_mass", ",".join(repr(float(c)) for c in half.centre_of_mass()))
    # Without comment="#" pandas takes the comment line for the header.
    try:
        plain = "x" in sarracen.read_csv(path).columns
    except Exception:
        plain = False
    print("x_without_comment_kwarg", plain)
    for k, v in cols.items():
        if v is not None:
            print("dtype_" + v, sdf[v].dtype)
            print("column", v, ",".join(repr(float(x)) for x in sdf[v]))
    print("column id", ",".join(str(int(i)) for i in sdf["id"]))

for path in sys.argv[1:]:
    print("file", path)
    read(path)
"##;

/// What sarracen found in a file: the `key value` lines and the columns.
type Found = (Vec<(String, String)>, Vec<(String, Vec<f64>)>);

/// What [`SARRACEN_SCRIPT`] printed about each of `paths` (one Python, so
/// that sarracen is imported once).
fn sarracen_reads(python: &Path, paths: &[PathBuf]) -> Vec<Found> {
    let out = Command::new(python)
        .args(["-c", SARRACEN_SCRIPT])
        .args(paths)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{said}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut found: Vec<Found> = Vec::new();
    for line in said.lines() {
        let (key, value) = line.split_once(' ').unwrap_or((line, ""));
        if key == "file" {
            assert_eq!(Path::new(value), paths[found.len()]);
            found.push(Default::default());
            continue;
        }
        let (facts, columns) = found.last_mut().expect("a file line first");
        if key == "column" {
            let (name, values) = value.split_once(' ').unwrap();
            let values = values.split(',').map(|v| v.parse().unwrap()).collect();
            columns.push((name.to_string(), values));
        } else {
            facts.push((key.to_string(), value.to_string()));
        }
    }
    assert_eq!(found.len(), paths.len(), "{said}");
    found
}

#[test]
fn sarracen_reads_the_csv_snapshots_to_our_numbers_in_1d_2d_and_3d() {
    let Some(python) = python_with_sarracen() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let runs = [
        (
            scene("sod_seed_1d.toml"),
            ["--particles", "1000", "--t-end", "0.02"],
            "Seed shock tube, 1D",
            1,
        ),
        (
            scene("sod_seed_2d.toml"),
            ["--particles", "2000", "--t-end", "0.02"],
            "Seed shock tube, 2D strip",
            2,
        ),
        (
            scene("hard/noh_3d.toml"),
            ["--particles", "1000", "--t-end", "0.01"],
            "Noh 3D",
            3,
        ),
    ];
    let mut files = Vec::new();
    for (scene_file, args, name, d) in &runs {
        let out = dir.path().join(format!("{d}d"));
        run_csv(scene_file, args, &out);
        let t_end: f64 = args[3].parse().unwrap();
        for (stem, t) in [("snapshot_0000", 0.0), ("final", t_end)] {
            files.push((out.join(format!("{stem}.csv")), stem, t, *name, *d));
        }
    }
    let paths: Vec<PathBuf> = files.iter().map(|f| f.0.clone()).collect();
    let found = sarracen_reads(&python, &paths);
    for ((path, stem, t, name, d), (facts, theirs)) in files.into_iter().zip(found) {
        let ours = csv_columns(&path);
        let ours = |name: &str| &ours.iter().find(|(n, _)| n == name).unwrap().1;
        println!("{}: {facts:?}", path.display());
        let fact = |key: &str| &facts.iter().find(|(k, _)| k == key).unwrap().1;
        assert_eq!(fact("sarracen"), "1.4.1");
        let t_read: f64 = fact("t").parse().unwrap();
        assert_eq!(t_read, t, "{stem}: t");
        assert_eq!(fact("scene"), name);
        assert_eq!(fact("dimension"), &d.to_string());
        let n = ours("id").len();
        assert!(n > 900, "{n} particles");
        assert_eq!(fact("rows"), &n.to_string());
        // sarracen's dimension: 3 with a z column, else 2; it has no 1D,
        // and takes the second column (x) for y in a 1D file.
        assert_eq!(fact("get_dim"), &d.max(2).to_string());
        let special = match d {
            1 => "x=x y=x z=None vx=vx vy=None vz=None rho=rho m=m h=h",
            2 => "x=x y=y z=None vx=vx vy=vy vz=None rho=rho m=m h=h",
            _ => "x=x y=y z=z vx=vx vy=vy vz=vz rho=rho m=m h=h",
        };
        assert_eq!(fact("special"), special);
        // Every value of every special column, to the last bit; pandas
        // infers int64 for a column of whole numbers (the velocities at
        // t = 0, which we write as `0`), float64 otherwise.
        for (column, values) in &theirs {
            assert_eq!(values, ours(column), "{stem} {d}D: column {column}");
            if column != "id" {
                let whole = values.iter().all(|v| v.fract() == 0.0);
                let dtype = if whole { "int64" } else { "float64" };
                assert_eq!(fact(&format!("dtype_{column}")), dtype, "{stem}: {column}");
            }
        }
        let found = special.split(' ').filter(|c| !c.ends_with("=None"));
        assert_eq!(theirs.len(), found.count() + 1, "{stem}: columns");
        assert_eq!(fact("x_without_comment_kwarg"), "False");
        if d < 3 {
            continue;
        }
        // sarracen's centre of mass of the gas at x > 0 (x ≈ 0.45) from our
        // m and positions, to rounding: the sums' order differs (measured
        // 2.7e-15 at most).
        let half: Vec<usize> = (0..n).filter(|&k| ours("x")[k] > 0.0).collect();
        assert!(half.len() > n / 3, "{stem}: {} at x > 0", half.len());
        let m = ours("m");
        let total: f64 = half.iter().map(|&k| m[k]).sum();
        let com: Vec<f64> = fact("centre_of_mass")
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect();
        assert_eq!(com.len(), 3);
        assert!(com[0] > 0.4, "{stem}: {com:?}");
        for (a, axis) in ["x", "y", "z"].iter().enumerate() {
            let x = ours(axis);
            let ours_com = half.iter().map(|&k| m[k] * x[k]).sum::<f64>() / total;
            assert!(
                (com[a] - ours_com).abs() < 1e-14,
                "{stem}: centre of mass {axis}: {} against {ours_com}",
                com[a]
            );
        }
    }
}
