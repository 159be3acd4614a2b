//! `run --format hdf5`: the HDF5 snapshots (SWIFT/GADGET layout) hold what
//! the CSV snapshots hold, read back by our own reader; and the field's
//! readers — h5py, swiftsimio and yt's `gadget_hdf5` frontend, pinned and
//! installed with pip into a virtual environment the test makes itself —
//! read them to the same numbers, bit for bit. Skipped, saying so, only
//! when the package index cannot be reached.

mod common;

use common::scene;
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// `run SCENE --t-end 0.02 --format csv,hdf5` into `out`, with `args`.
fn run(scene_file: &str, out: &Path, args: &[&str]) {
    let run = Command::new(env!("CARGO_BIN_EXE_sphgas"))
        .args(["run", scene(scene_file).to_str().unwrap()])
        .args(["--t-end", "0.02", "--quiet"])
        .args(args)
        .args(["--format", "csv,hdf5", "--output", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn hdf5_snapshots_hold_what_the_csv_ones_hold() {
    let dir = tempfile::tempdir().unwrap();
    for (file, d, args) in [
        ("sod_seed_1d.toml", 1, &[][..]),
        ("sod_seed_2d.toml", 2, &["--particles", "2000"][..]),
    ] {
        let out = dir.path().join(format!("{d}d"));
        run(file, &out, args);
        let gas = sphgas::eos::IdealGas::new(5.0 / 3.0).unwrap();
        for stem in ["snapshot_0000", "final"] {
            let csv =
                sphgas::io::read_particles_file(&out.join(format!("{stem}.csv")), d, &gas).unwrap();
            let h5 = sphgas::io::read_hdf5(&out.join(format!("{stem}.hdf5"))).unwrap();
            let s = &h5.snapshot;
            assert_eq!(s.dimension, d);
            assert_eq!(s.len(), csv.len());
            assert_eq!(s.position, csv.position, "{file} {stem}");
            assert_eq!(s.velocity, csv.velocity);
            assert_eq!(s.mass, csv.mass);
            assert_eq!(s.density, csv.density);
            assert_eq!(s.internal_energy, csv.internal_energy);
            assert_eq!(s.id, (0..s.len() as u64).collect::<Vec<_>>());
            assert_eq!(h5.gamma, Some(5.0 / 3.0));
            assert!(h5.provenance.scheme.contains("[viscosity]"));
            if stem == "final" {
                assert_eq!(s.time, 0.02);
            }
        }
    }
}

/// Lines `key v1 v2 …` as printed by the read-back script.
fn parse(out: &str) -> HashMap<String, Vec<f64>> {
    out.lines()
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            let key = words.next()?.to_string();
            let values: Result<Vec<f64>, _> = words.map(str::parse).collect();
            Some((key, values.ok()?))
        })
        .collect()
}

#[test]
fn h5py_swiftsimio_and_yt_read_the_hdf5_snapshots_to_our_numbers() {
    let packages = ["h5py==3.16.0", "swiftsimio==12.4.0", "yt==4.4.3"];
    let check = "import h5py, swiftsimio, yt";
    let Some(python) = common::python_with("hdf5-venv", &packages, check) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    run("sod_seed_2d.toml", dir.path(), &["--particles", "2000"]);
    let path = dir.path().join("final.hdf5");
    let ours = sphgas::io::read_hdf5(&path).unwrap();
    let script = r#"
import sys, logging, h5py, numpy as np, swiftsimio, yt
yt.set_log_level(logging.ERROR)
path, lo, hi = sys.argv[1], [float(x) for x in sys.argv[2:5]], [float(x) for x in sys.argv[5:8]]
say = lambda key, values: print(key, " ".join(repr(float(v)) for v in np.ravel(values)))
f = h5py.File(path, "r")
h = f["Header"].attrs
say("h5py.n", h["NumPart_ThisFile"][:1]); say("h5py.total", h["NumPart_Total"])
say("h5py.dimension", h["Dimension"]); say("h5py.time", h["Time"]); say("h5py.box", h["BoxSize"])
assert f["PartType0/ParticleIDs"].dtype == np.uint64
assert f["PartType0/Coordinates"].shape == (h["NumPart_ThisFile"][0], 3)
assert sorted(f["Units"].attrs.keys()) == sorted(["Unit mass in cgs (U_M)", "Unit length in cgs (U_L)",
    "Unit time in cgs (U_t)", "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)"])
g = f["PartType0"]
say("h5py.x", g["Coordinates"][:, 0]); say("h5py.y", g["Coordinates"][:, 1]); say("h5py.z", g["Coordinates"][:, 2])
say("h5py.rho", g["Density"]); say("h5py.u", g["InternalEnergy"]); say("h5py.p", g["Pressure"])
say("h5py.m", g["Masses"]); say("h5py.h", g["SmoothingLength"]); say("h5py.id", g["ParticleIDs"])
assert g["Density"].attrs["U_L exponent"][0] == -3.0 and g["Density"].attrs["U_M exponent"][0] == 1.0
s = swiftsimio.load(path)
say("swift.n", [s.metadata.n_gas]); say("swift.dimension", [s.metadata.dimension])
say("swift.gamma", s.metadata.gas_gamma); say("swift.time", [s.metadata.t.value])
say("swift.x", s.gas.coordinates[:, 0].value); say("swift.rho", s.gas.density.value)
say("swift.u", s.gas.internal_energy.value); say("swift.vx", s.gas.velocities[:, 0].value)
say("swift.id", s.gas.particle_ids.value)
assert str(s.gas.density.units) == "g/cm**3", s.gas.density.units
ds = yt.load(path, bounding_box=[[lo[k], hi[k]] for k in range(3)])
assert type(ds).__name__ == "GadgetHDF5Dataset", type(ds)
ad = ds.all_data()
order = np.argsort(ad["PartType0", "ParticleIDs"].d)
say("yt.n", [len(order)]); say("yt.time", [float(ds.current_time.d)])
say("yt.rho", ad["PartType0", "Density"].d[order]); say("yt.x", ad["PartType0", "particle_position_x"].d[order])
say("yt.m", ad["PartType0", "Masses"].d[order])
print("versions h5py", h5py.__version__, "swiftsimio", swiftsimio.__version__, "yt", yt.__version__)
"#;
    let (lo, hi) = ([-0.5, 0.0, 0.0], [0.5, 0.1, 1.0]);
    assert_eq!(
        (&ours.lo[..], &ours.hi[..]),
        (&lo[..2], &hi[..2]),
        "the 2D box"
    );
    let out = Command::new(&python)
        .args(["-c", script])
        .arg(&path)
        .args(lo.iter().chain(&hi).map(|x| x.to_string()))
        .env("HOME", dir.path())
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{said}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{}", said.lines().last().unwrap_or_default());
    let got = parse(&said);
    let s = &ours.snapshot;
    let n = s.len() as f64;
    let axis = |a: usize| -> Vec<f64> { (0..s.len()).map(|k| s.x(k, a)).collect() };
    let velocity = |a: usize| -> Vec<f64> { (0..s.len()).map(|k| s.v(k, a)).collect() };
    let ids: Vec<f64> = s.id.iter().map(|&i| i as f64).collect();
    let expect: Vec<(&str, Vec<f64>)> = vec![
        ("h5py.n", vec![n]),
        ("h5py.total", vec![n, 0.0, 0.0, 0.0, 0.0, 0.0]),
        ("h5py.dimension", vec![2.0]),
        ("h5py.time", vec![0.02]),
        ("h5py.box", vec![1.0, 0.1, 1.0]),
        ("h5py.x", axis(0)),
        ("h5py.y", axis(1)),
        ("h5py.z", vec![0.0; s.len()]),
        ("h5py.rho", s.density.clone()),
        ("h5py.u", s.internal_energy.clone()),
        ("h5py.p", s.pressure.clone()),
        ("h5py.m", s.mass.clone()),
        ("h5py.h", s.smoothing_length.clone()),
        ("h5py.id", ids.clone()),
        ("swift.n", vec![n]),
        ("swift.dimension", vec![2.0]),
        ("swift.gamma", vec![5.0 / 3.0]),
        ("swift.time", vec![0.02]),
        ("swift.x", axis(0)),
        ("swift.rho", s.density.clone()),
        ("swift.u", s.internal_energy.clone()),
        ("swift.vx", velocity(0)),
        ("swift.id", ids),
        ("yt.n", vec![n]),
        ("yt.time", vec![0.02]),
        ("yt.rho", s.density.clone()),
        ("yt.x", axis(0)),
        ("yt.m", s.mass.clone()),
    ];
    for (key, values) in expect {
        let theirs = got
            .get(key)
            .unwrap_or_else(|| panic!("{key} missing in\n{said}"));
        assert_eq!(theirs, &values, "{key}");
    }
    assert!(n > 1900.0);
}
