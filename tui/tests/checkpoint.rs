//! `run --checkpoint-every` and `run --restart` with the real binary: a run
//! to 2T and a run to T resumed to 2T write the same final.csv bytes (the
//! 1D tube, the 2D strip with walls, a recycling flow, the disk; 1 and 2
//! threads); a run killed while it writes checkpoints leaves one that
//! resumes to the bytes of a run never stopped; bad checkpoints are
//! refused with exit code 2 and the reason.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

fn bin() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sphgas"));
    cmd.env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE");
    cmd
}

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name)
}

#[track_caller]
fn run(args: &[&str]) -> Output {
    let out = bin().args(args).output().expect("the sphgas binary starts");
    assert!(
        out.status.success(),
        "sphgas {args:?} failed: {:?}\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Run to 2T in one go and to T then resumed to 2T, with checkpoints every
/// T in both: final.csv must be the same bytes.
fn restart_matches(scene: &Path, extra: &[&str], t: f64, threads: usize) {
    let dir = tempfile::tempdir().unwrap();
    let (whole, parts) = (dir.path().join("whole"), dir.path().join("parts"));
    let (t1, t2, every) = (t.to_string(), (2.0 * t).to_string(), t.to_string());
    let threads = threads.to_string();
    let common = |out: &Path, t_end: &str| -> Vec<String> {
        let mut a: Vec<String> = vec![
            "run".into(),
            scene.display().to_string(),
            "--quiet".into(),
            "--threads".into(),
            threads.clone(),
            "--t-end".into(),
            t_end.into(),
            "--checkpoint-every".into(),
            every.clone(),
            "--output".into(),
            out.display().to_string(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let args = common(&whole, &t2);
    run(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let args = common(&parts, &t1);
    run(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let checkpoint = parts.join("checkpoint.ckpt");
    let first = bytes(&parts.join("final.csv"));
    let out = run(&[
        "run",
        "--restart",
        checkpoint.to_str().unwrap(),
        "--t-end",
        &t2,
        "--threads",
        &threads,
        "--quiet",
    ]);
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(
        summary.contains(&format!("t                {t2}")),
        "{summary}"
    );
    let resumed = bytes(&parts.join("final.csv"));
    assert_ne!(first, resumed, "the resumed run must have moved on");
    assert!(
        resumed == bytes(&whole.join("final.csv")),
        "{}: final.csv differs after a restart ({threads} threads)",
        scene.display()
    );
}

#[test]
fn the_tube_and_the_strip_resume_to_the_same_bytes() {
    for threads in [1, 2] {
        restart_matches(&scene("sod_seed_1d.toml"), &[], 0.05, threads);
        restart_matches(
            &scene("sod_seed_2d.toml"),
            &["--particles", "3000"],
            0.02,
            threads,
        );
    }
}

#[test]
fn a_recycling_flow_and_the_disk_resume_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let recycle = dir.path().join("recycle.toml");
    std::fs::write(
        &recycle,
        r#"
dimension = 2
t_end = 1.0
[domain]
lo = [0.0, 0.0]
hi = [1.0, 0.25]
[gas]
gamma = 1.4
[boundary.x]
low = "recycle"
high = "recycle"
inflow = { density = 1.0, pressure = 1.0, velocity = [1.0, 0.0] }
[boundary.y]
low = "periodic"
high = "periodic"
[[region]]
lo = [0.0, 0.0]
hi = [0.5, 0.25]
spacing = 0.025
density = 1.0
pressure = 1.0
velocity = [1.0, 0.0]
[[region]]
lo = [0.5, 0.0]
hi = [1.0, 0.25]
spacing = 0.025
density = 1.0
pressure = 1.5
velocity = [1.0, 0.0]
"#,
    )
    .unwrap();
    for threads in [1, 2] {
        restart_matches(&recycle, &[], 0.1, threads);
        restart_matches(
            &scene("galactic_disk.toml"),
            &["--particles", "2000"],
            3.0,
            threads,
        );
    }
}

/// A run writing a checkpoint every 20 ms of wall clock is
/// killed (SIGKILL: no chance to tidy up) at three moments; each time the
/// checkpoint left behind resumes to exactly the final.csv of a run that
/// was never stopped (wall-clock checkpoints do not change the steps).
#[test]
fn a_run_killed_while_it_writes_checkpoints_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let tube = scene("sod_seed_1d.toml");
    let straight = dir.path().join("straight");
    run(&[
        "run",
        tube.to_str().unwrap(),
        "--quiet",
        "--t-end",
        "0.3",
        "--particles",
        "3000",
        "--output",
        straight.to_str().unwrap(),
    ]);
    let expected = bytes(&straight.join("final.csv"));
    for (k, wait_ms) in [150u64, 400, 700].into_iter().enumerate() {
        let out = dir.path().join(format!("killed{k}"));
        let mut child = bin()
            .args([
                "run",
                tube.to_str().unwrap(),
                "--quiet",
                "--t-end",
                "0.3",
                "--particles",
                "3000",
                "--checkpoint-every",
                "0.02s",
                "--output",
                out.to_str().unwrap(),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let checkpoint = out.join("checkpoint.ckpt");
        // Kill once the first checkpoint exists, `wait_ms` later.
        for _ in 0..2000 {
            if checkpoint.exists() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_millis(wait_ms));
        child.kill().unwrap();
        let status = child.wait().unwrap();
        assert!(checkpoint.exists(), "no checkpoint written before the kill");
        // The run must really have been stopped part-way.
        assert!(!status.success(), "run {k} ended before the kill");
        let left: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        println!("killed after {wait_ms} ms, left: {left:?}");
        run(&["run", "--restart", checkpoint.to_str().unwrap(), "--quiet"]);
        assert!(
            bytes(&out.join("final.csv")) == expected,
            "killed after {wait_ms} ms: the resumed final.csv differs"
        );
    }
}

#[test]
fn bad_checkpoints_are_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    run(&[
        "run",
        scene("sod_seed_1d.toml").to_str().unwrap(),
        "--quiet",
        "--t-end",
        "0.01",
        "--checkpoint-every",
        "1h",
        "--output",
        out.to_str().unwrap(),
    ]);
    let good = bytes(&out.join("checkpoint.ckpt"));
    let refused = |name: &str, content: &[u8]| -> String {
        let path = dir.path().join(name);
        std::fs::write(&path, content).unwrap();
        let o = bin()
            .args(["run", "--restart", path.to_str().unwrap(), "--quiet"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{name}");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = refused("short.ckpt", &good[..good.len() - 100]);
    assert!(
        err.contains("short.ckpt") && err.contains("truncated"),
        "{err}"
    );
    let mut flipped = good.clone();
    let n = flipped.len();
    flipped[n - 10] ^= 4;
    assert!(refused("flip.ckpt", &flipped).contains("corrupted"));
    let mut version = good.clone();
    version[12] = 7;
    assert!(refused("v.ckpt", &version).contains("format version 7"));
    assert!(refused("csv.ckpt", b"id,x\n").contains("not a sphgas checkpoint"));
    let missing = bin()
        .args(["run", "--restart", "/no/such.ckpt"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
    // A scene and a checkpoint together: the checkpoint brings its scene.
    let both = bin()
        .args([
            "run",
            scene("sod_seed_1d.toml").to_str().unwrap(),
            "--restart",
            out.join("checkpoint.ckpt").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(both.status.code(), Some(2));
}

/// SIGINT and SIGTERM sent to a running `run`: it finishes the step,
/// writes a checkpoint and interrupted.csv, says where, and exits with the
/// signal plus 128; resumed from that checkpoint it ends with the final.csv
/// bytes of a run never stopped.
#[test]
fn a_signal_stops_the_run_with_a_checkpoint_that_resumes_it() {
    let dir = tempfile::tempdir().unwrap();
    let tube = scene("sod_seed_1d.toml");
    let args = |out: &Path| -> Vec<String> {
        [
            "run",
            tube.to_str().unwrap(),
            "--quiet",
            "--t-end",
            "0.3",
            "--particles",
            "3000",
            "--output",
            out.to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec()
    };
    let straight = dir.path().join("straight");
    run(&args(&straight)
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>());
    let expected = bytes(&straight.join("final.csv"));
    for (signal, name) in [(libc::SIGINT, "SIGINT"), (libc::SIGTERM, "SIGTERM")] {
        let out = dir.path().join(name);
        let child = bin()
            .args(args(&out))
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Once it is stepping (its first snapshot written), a moment later.
        for _ in 0..2000 {
            if out.join("snapshot_0000.csv").exists() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_millis(300));
        // SAFETY: a signal to our own child, which has not been waited for.
        assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
        let done = child.wait_with_output().unwrap();
        let said = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(128 + signal), "{name}: {said}");
        assert!(
            said.contains(&format!("stopped by {name} at t = ")),
            "{said}"
        );
        assert!(
            said.contains("--restart") && said.contains("interrupted.csv"),
            "{said}"
        );
        assert!(
            !out.join("final.csv").exists(),
            "{name}: the run ended before the signal"
        );
        let checkpoint = out.join("checkpoint.ckpt");
        assert!(out.join("interrupted.csv").exists());
        println!("{name}: {}", said.lines().next().unwrap_or(""));
        run(&["run", "--restart", checkpoint.to_str().unwrap(), "--quiet"]);
        assert!(
            bytes(&out.join("final.csv")) == expected,
            "{name}: the resumed final.csv differs"
        );
    }
}
