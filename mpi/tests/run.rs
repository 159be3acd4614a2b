//! `sphgas-mpi run` under `mpirun -np 1, 2, 3` against one process
//! (`--serial`): the seed tube, the 2D strip (Morris walls, periodic y),
//! the galactic disk (external potential) and the Monaghan-wall tube end
//! with the same particles, every field of every one within 1e-10 of one
//! process's (the sums run in another order on a rank, nothing else);
//! one rank is byte for byte one process; two runs on the same ranks write
//! the same bytes; a rank whose step fails stops every rank with its error,
//! printed once; the flow sides (recycle, inflow, outflow) create the same
//! particles with the same ids as one process; rebalancing keeps the
//! load even; a run resumed from its part files continues bit for bit, on
//! the same ranks only, after a stop signal too. Every run has a timeout:
//! a hang fails the test.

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
            // Not `d > worst.0`: a NaN difference is the worst.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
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
    args.extend(extra.iter().map(OsStr::new));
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

/// The summary's "N rebalance(s), imbalance … X at the end, at most Y".
fn rebalancing(summary: &str) -> (u64, f64, f64) {
    let tail = summary
        .split("s in exchanges and reductions; ")
        .nth(1)
        .unwrap_or_else(|| panic!("no rebalance figures in {summary}"));
    let number = |after: &str| -> f64 {
        let rest = tail.split(after).nth(1).unwrap().trim_start();
        rest.split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let count = tail.split(' ').next().unwrap().parse().unwrap();
    (count, number("over the mean)"), number("at most"))
}

/// The seed tube's gas drifts from the dense side: in the regions of the
/// initial split, the largest of 3 ranks ends with 1.35 times the mean
/// (measured). Rebalanced at 2 % above the mean it stays within 2.3 %
/// (15 rebalances, measured) and still ends as one process does.
#[test]
fn rebalancing_keeps_the_load_even_and_the_run_one_process() {
    let path = scene("sod_seed_1d.toml");
    let serial = out_dir("rebalance-serial");
    run(1, &path, &["--serial"], &serial);
    let fixed = run(3, &path, &["--rebalance", "off"], &out_dir("rebalance-off"));
    let (count, end, _) = rebalancing(&fixed);
    assert_eq!(count, 0, "{fixed}");
    assert!(
        end > 1.3,
        "the tube's load drifts without rebalancing: {fixed}"
    );
    let dir = out_dir("rebalance-on");
    let even = run(3, &path, &["--rebalance", "1.02"], &dir);
    let (count, end, most) = rebalancing(&even);
    assert!(count >= 5, "{even}");
    assert!(end <= 1.03 && most <= 1.03, "{even}");
    let (d, at) = largest_difference(
        &read(&serial.join("final.csv")),
        &read(&dir.join("final.csv")),
    );
    assert!(d < AGREEMENT, "rebalanced tube: {d:e} at {at}");
    eprintln!("rebalanced tube on 3 ranks: largest difference {d:.1e} ({at}); {even}");
}

/// `--checkpoint-every T` to T, then `--restart` to t_end, writes the
/// bytes the run to t_end with the same checkpoint times writes: the tube
/// with rebalances before the checkpoint (its regions are in the files)
/// and the recycled flow (created ids, migrating rows).
#[test]
fn a_run_resumed_on_the_same_ranks_continues_bit_for_bit() {
    for (name, file, ranks, extra, at, end) in [
        (
            "tube",
            "sod_seed_1d.toml",
            3,
            &["--rebalance", "1.02"][..],
            "0.25",
            "0.3",
        ),
        ("recycle", "recycle_2d.toml", 2, &[][..], "0.5", "0.8"),
    ] {
        let path = scene(file);
        let whole = out_dir(&format!("resume-{name}-whole"));
        let mut options = extra.to_vec();
        options.extend(["--checkpoint-every", at, "--t-end", end]);
        run(ranks, &path, &options, &whole);
        let parts = out_dir(&format!("resume-{name}-parts"));
        let mut first = extra.to_vec();
        first.extend(["--checkpoint-every", at, "--t-end", at]);
        run(ranks, &path, &first, &parts);
        let files: Vec<_> = (0..ranks)
            .map(|r| parts.join(format!("checkpoint.rank-{r:04}-of-{ranks:04}.ckpt")))
            .collect();
        assert!(files.iter().all(|f| f.is_file()), "{files:?}");
        resumes_as(ranks, &parts, end, &whole, name);
    }
}

/// `sphgas-mpi run --restart parts --t-end end` on `ranks` ranks ends with
/// the `final.csv` bytes of the run in `whole`, which never stopped.
#[track_caller]
fn resumes_as(ranks: usize, parts: &Path, end: &str, whole: &Path, what: &str) {
    let args: Vec<&OsStr> = vec![
        "run".as_ref(),
        "--restart".as_ref(),
        parts.as_os_str(),
        "--t-end".as_ref(),
        end.as_ref(),
    ];
    let out = mpirun_within(ranks, &args, Duration::from_secs(300));
    assert!(out.status.success(), "{what}: {}", text(&out.stderr));
    assert_eq!(
        std::fs::read(whole.join("final.csv")).unwrap(),
        std::fs::read(parts.join("final.csv")).unwrap(),
        "{what}: resumed on {ranks} ranks, final.csv"
    );
}

/// Part files restart on the ranks that wrote them: on another count, or
/// where there are none, every rank exits 2 and the reason is printed once.
#[test]
fn a_restart_on_other_ranks_is_refused_by_name() {
    let dir = out_dir("resume-refused");
    run(
        2,
        &scene("sod_seed_1d.toml"),
        &["--t-end", "0.01", "--checkpoint-every", "0.01"],
        &dir,
    );
    for (ranks, at, says) in [
        (
            3,
            dir.clone(),
            "written on 2 rank(s), this run has 3: restart it with mpirun -np 2",
        ),
        (
            2,
            dir.join("nowhere"),
            "no checkpoint of sphgas-mpi run there",
        ),
    ] {
        let out = mpirun(
            ranks,
            &["run".as_ref(), "--restart".as_ref(), at.as_os_str()],
        );
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.matches("sphgas-mpi: error:").count(), 1, "{stderr}");
        assert!(stderr.contains(says), "{stderr}");
    }
}

/// SIGTERM to one rank of a running `sphgas-mpi run` stops every rank
/// after the same step (one reduction a step), with every rank's part
/// saved, the state as `interrupted.csv`, the reason printed once and the
/// code 128 + 15; the run resumed from those parts ends as one that was
/// never stopped, bit for bit.
#[test]
fn a_stop_signal_to_one_rank_saves_every_part_and_the_run_resumes_as_if_never_stopped() {
    use std::process::{Command, Stdio};
    use std::time::Instant;
    let (path, ranks, end) = (scene("sod_seed_2d.toml"), 2, "0.05");
    let whole = out_dir("signal-whole");
    run(
        ranks,
        &path,
        &["--particles", "20000", "--t-end", end],
        &whole,
    );
    let parts = out_dir("signal-parts");
    let mut child = Command::new("mpirun")
        .args(["--oversubscribe", "-np", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_sphgas-mpi"))
        .args(["run".as_ref(), path.as_os_str()])
        .args(["--particles", "20000", "--t-end", "50", "--output"])
        .arg(&parts)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun");
    let start = Instant::now();
    let first = parts.join("snapshot_0000.csv");
    while !first.is_file() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no first snapshot"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // The ranks are the processes other than mpirun whose command line
    // names this output folder; one of them gets the signal.
    let listed = Command::new("pgrep")
        .args(["-f", &parts.display().to_string()])
        .output()
        .expect("pgrep");
    let rank_pid = text(&listed.stdout)
        .split_whitespace()
        .filter_map(|p| p.parse::<u32>().ok())
        .find(|&p| p != child.id())
        .expect("a rank's process");
    let killed = Command::new("kill")
        .args(["-TERM", &rank_pid.to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(300) {
            child.kill().unwrap();
            panic!("no end after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(128 + 15), "{stderr}");
    assert_eq!(
        stderr
            .matches("sphgas-mpi: error: stopped by SIGTERM at t = ")
            .count(),
        1,
        "{stderr}"
    );
    assert!(
        stderr.contains("resume with `mpirun -np 2 sphgas-mpi run --restart"),
        "{stderr}"
    );
    let t: f64 = stderr
        .split("stopped by SIGTERM at t = ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .expect("the time of the stop");
    assert!(
        t > 0.0 && t < 0.05,
        "stopped at t = {t}, before the comparison's end"
    );
    assert!(parts.join("interrupted.csv").is_file());
    for r in 0..ranks {
        let f = parts.join(format!("checkpoint.rank-{r:04}-of-{ranks:04}.ckpt"));
        assert!(f.is_file(), "{}", f.display());
    }
    resumes_as(ranks, &parts, end, &whole, "after SIGTERM");
}
