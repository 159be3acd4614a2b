//! `sphgas-mpi run` under `mpirun -np 1, 2, 3` against one process
//! (`--serial`): the seed tube, the 2D strip (Morris walls, periodic y),
//! the galactic disk (external potential) and the Monaghan-wall tube end
//! with the same particles, every field of every one within 1e-10 of one
//! process's (the sums run in another order on a rank, nothing else);
//! one rank is byte for byte one process; two runs on the same ranks write
//! the same bytes; a rank whose step fails stops every rank with its error,
//! printed once; the flow sides (recycle, inflow, outflow) create the same
//! particles with the same ids as one process. Every run has a timeout: a
//! hang fails the test.

mod common;

use common::{mpirun, mpirun_within, scene, text};
use std::collections::BTreeMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A snapshot CSV: its columns and, by id, every row's values.
struct Table {
    columns: Vec<String>,
    rows: BTreeMap<u64, Vec<f64>>,
}

fn read(path: &Path) -> Table {
    let body = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = body.lines().filter(|l| !l.starts_with('#'));
    let columns: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert_eq!(columns[0], "id");
    let rows = lines
        .map(|l| {
            let mut v = l.split(',');
            let id = v.next().unwrap().parse().unwrap();
            (id, v.map(|x| x.parse().unwrap()).collect())
        })
        .collect();
    Table {
        columns: columns[1..].to_vec(),
        rows,
    }
}

/// The largest difference of any field of any particle between `a` and
/// `b` (the same ids), relative to the larger magnitude of the two, or for
/// a coordinate or a velocity component to the largest magnitude of any
/// coordinate or velocity component (a component that is zero up to
/// round-off has no scale of its own). With the column it is in.
fn largest_difference(a: &Table, b: &Table) -> (f64, String) {
    assert_eq!(a.columns, b.columns);
    assert_eq!(
        a.rows.keys().collect::<Vec<_>>(),
        b.rows.keys().collect::<Vec<_>>(),
        "the same particles"
    );
    let group = |c: &str| match c {
        "x" | "y" | "z" => Some(0),
        "vx" | "vy" | "vz" => Some(1),
        _ => None,
    };
    let mut scale = [0.0f64; 2];
    for row in a.rows.values() {
        for (k, c) in a.columns.iter().enumerate() {
            if let Some(g) = group(c) {
                scale[g] = scale[g].max(row[k].abs());
            }
        }
    }
    let mut worst = (0.0f64, String::new());
    for (id, ra) in &a.rows {
        let rb = &b.rows[id];
        for (k, c) in a.columns.iter().enumerate() {
            let s = group(c).map_or(ra[k].abs().max(rb[k].abs()), |g| scale[g]);
            let d = if s > 0.0 {
                (ra[k] - rb[k]).abs() / s
            } else {
                0.0
            };
            if !(d <= worst.0) {
                worst = (d, format!("{c} of particle {id}"));
            }
        }
    }
    worst
}

fn out_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `sphgas-mpi run` of `scene` with `extra` options on `ranks` ranks into
/// `dir`; its summary line.
#[track_caller]
fn run(ranks: usize, scene: &Path, extra: &[&str], dir: &Path) -> String {
    let mut args: Vec<&OsStr> = vec!["run".as_ref(), scene.as_os_str()];
    args.extend(extra.iter().map(|a| OsStr::new(a)));
    args.extend(["--output".as_ref(), dir.as_os_str()]);
    let out = mpirun_within(ranks, &args, Duration::from_secs(300));
    let stdout = text(&out.stdout);
    assert!(
        out.status.success(),
        "{} on {ranks}: {:?}\n{stdout}\n{}",
        scene.display(),
        out.status,
        text(&out.stderr)
    );
    stdout
}

/// The largest difference allowed between a distributed run and one
/// process at the end (issue 15). Measured at most 2.9e-12 (the Monaghan
/// tube's velocity on 3 ranks); the seed tube 1.9e-12, the strip 6e-14,
/// the disk 1.4e-12. Longer runs grow the round-off of the sums' other
/// order: the Monaghan tube to t = 4 (47 298 steps) ends 7e-9 apart.
const AGREEMENT: f64 = 1e-10;

#[track_caller]
fn agrees_with_one_process(name: &str, file: &str, extra: &[&str]) {
    let path = scene(file);
    let serial = out_dir(&format!("{name}-serial"));
    let mut options = extra.to_vec();
    options.push("--serial");
    run(1, &path, &options, &serial);
    for ranks in [1, 2, 3] {
        let dir = out_dir(&format!("{name}-{ranks}"));
        let summary = run(ranks, &path, extra, &dir);
        assert!(
            summary.contains(&format!("on {ranks} rank(s)")),
            "{summary}"
        );
        for snapshot in ["snapshot_0000.csv", "final.csv"] {
            let reference = read(&serial.join(snapshot));
            let (d, at) = largest_difference(&reference, &read(&dir.join(snapshot)));
            assert!(
                d < AGREEMENT,
                "{name} on {ranks} ranks, {snapshot}: {d:e} at {at}"
            );
            eprintln!("{name} on {ranks} rank(s), {snapshot}: largest difference {d:.1e} ({at})");
        }
        if ranks == 1 {
            // No copies, no migration: the same sums in the same order.
            assert_eq!(
                std::fs::read(serial.join("final.csv")).unwrap(),
                std::fs::read(dir.join("final.csv")).unwrap(),
                "{name}: one rank is one process, byte for byte"
            );
        }
    }
}

#[test]
fn the_seed_tube_on_ranks_is_one_process() {
    agrees_with_one_process("tube", "sod_seed_1d.toml", &[]);
}

#[test]
fn the_strip_with_walls_and_periodic_y_on_ranks_is_one_process() {
    agrees_with_one_process("strip", "sod_seed_2d.toml", &["--particles", "3000"]);
}

#[test]
fn the_galactic_disk_on_ranks_is_one_process() {
    agrees_with_one_process("disk", "galactic_disk.toml", &["--particles", "3000"]);
}

#[test]
fn the_monaghan_wall_tube_on_ranks_is_one_process() {
    agrees_with_one_process("monaghan", "walls_monaghan_1d.toml", &["--t-end", "0.3"]);
}

#[test]
fn two_runs_on_the_same_ranks_write_the_same_bytes() {
    let path = scene("sod_seed_2d.toml");
    let (a, b) = (out_dir("bytes-a"), out_dir("bytes-b"));
    for dir in [&a, &b] {
        run(2, &path, &["--particles", "3000", "--threads", "2"], dir);
    }
    for snapshot in ["snapshot_0001.csv", "final.csv"] {
        assert_eq!(
            std::fs::read(a.join(snapshot)).unwrap(),
            std::fs::read(b.join(snapshot)).unwrap(),
            "{snapshot}"
        );
    }
}

/// Toro's test 3 with the seed's scheme fails in its first step at the
/// contact (issue 12's table): the rank that holds it fails, the other
/// stops at its next exchange; the error is printed once, every rank
/// exits 1, and nothing hangs.
#[test]
fn a_rank_whose_step_fails_stops_every_rank_with_its_error() {
    let dir = out_dir("toro3-seed");
    std::fs::create_dir_all(&dir).unwrap();
    let toro = std::fs::read_to_string(scene("hard/toro_3.toml")).unwrap();
    let seed = std::fs::read_to_string(scene("sod_seed_1d_paper.toml")).unwrap();
    let scheme: String = seed
        .lines()
        .skip_while(|l| !l.starts_with("[scheme]"))
        .take_while(|l| !l.starts_with("[boundary"))
        .map(|l| format!("{l}\n"))
        .collect();
    let file = dir.join("toro_3_seed.toml");
    std::fs::write(&file, format!("{toro}\n{scheme}")).unwrap();
    let out = mpirun(2, &["run".as_ref(), file.as_os_str()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.matches("sphgas-mpi: error:").count(), 1, "{stderr}");
    assert!(
        stderr.contains("unstable step at t = 0: particle") && stderr.contains("internal_energy"),
        "{stderr}"
    );
}

/// The seed's in = out flow: particles leave at x = 1 and re-enter at
/// x = 0 as new particles (new ids) on whichever rank holds them; a dense
/// slab leaves and the inflow state replaces it.
#[test]
fn a_recycled_flow_on_ranks_is_one_process() {
    agrees_with_one_process("recycle", "recycle_2d.toml", &[]);
}

/// Inflow and outflow sides: buffer particles upstream join the gas and
/// are replaced, gas downstream leaves into the outflow buffer; both kinds
/// of buffer particle have one owner and travel between ranks as gas does.
#[test]
fn inflow_and_outflow_on_ranks_are_one_process() {
    agrees_with_one_process("inflow", "inflow_outflow_2d.toml", &["--t-end", "1.2"]);
}
