//! The `sphgas` binary, run for real: output files, CSV layout, the summary,
//! and exit code 2 with a one-line `sphgas: error: ...` for bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sphgas"));
    // A backtrace setting in the caller's environment must not change the output.
    cmd.env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE");
    cmd
}

/// A scene shipped in examples/scenes (paths relative to tui/).
fn scene(name: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name);
    assert!(path.is_file(), "{} is missing", path.display());
    path
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    bin()
        .args(args)
        .output()
        .expect("failed to start the sphgas binary")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[track_caller]
fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "sphgas failed with {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
        out.status,
        text(&out.stdout),
        text(&out.stderr)
    );
}

/// Header and data rows of a CSV file, the comment lines (`#` first) left
/// out.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let body = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = body.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .unwrap_or_else(|| panic!("{} is empty", path.display()))
        .to_string();
    let columns = header.split(',').count();
    let rows: Vec<Vec<f64>> = lines
        .enumerate()
        .map(|(k, line)| {
            let row: Vec<f64> = line
                .split(',')
                .map(|v| {
                    v.parse::<f64>()
                        .unwrap_or_else(|e| panic!("{} row {}: {v:?}: {e}", path.display(), k + 1))
                })
                .collect();
            assert_eq!(
                row.len(),
                columns,
                "{} row {}: {line}",
                path.display(),
                k + 1
            );
            row
        })
        .collect();
    (header, rows)
}

/// The line of `stdout` that starts with `prefix`.
fn summary_line<'a>(stdout: &'a str, prefix: &str) -> &'a str {
    stdout
        .lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starting with {prefix:?} in the summary:\n{stdout}"))
}

/// The number after `word` in `line`.
fn number_after(line: &str, word: &str) -> f64 {
    let mut tokens = line.split_whitespace();
    tokens
        .by_ref()
        .find(|t| *t == word)
        .unwrap_or_else(|| panic!("no {word:?} in {line:?}"));
    let v = tokens
        .next()
        .unwrap_or_else(|| panic!("nothing after {word:?} in {line:?}"));
    v.parse()
        .unwrap_or_else(|e| panic!("{v:?} after {word:?} in {line:?}: {e}"))
}

/// Every row is a gas particle with finite values and positive rho, p, e, m, h
/// (the last five columns).
fn check_rows(path: &Path, rows: &[Vec<f64>]) {
    for (k, row) in rows.iter().enumerate() {
        assert!(
            row.iter().all(|v| v.is_finite()),
            "{} row {}: {row:?}",
            path.display(),
            k + 1
        );
        assert!(
            row[row.len() - 5..].iter().all(|&v| v > 0.0),
            "{} row {}: {row:?}",
            path.display(),
            k + 1
        );
    }
    let mut ids: Vec<u64> = rows.iter().map(|r| r[0] as u64).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), rows.len(), "{}: duplicate ids", path.display());
}

#[test]
fn run_1d_writes_snapshots_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out"); // created by sphgas
    let out = run(&[
        "run".as_ref(),
        scene("sod_seed_1d.toml").as_os_str(),
        "--particles".as_ref(),
        "200".as_ref(),
        "--output".as_ref(),
        out_dir.as_os_str(),
        "--quiet".as_ref(),
    ]);
    assert_success(&out);
    let stderr = text(&out.stderr);
    assert!(
        stderr.trim().is_empty(),
        "--quiet run wrote to stderr: {stderr}"
    );

    // t = 0, the scene's two output times, and the final state; nothing else.
    let mut files: Vec<String> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "final.csv",
            "snapshot_0000.csv",
            "snapshot_0001.csv",
            "snapshot_0002.csv"
        ],
        "files in the output directory"
    );
    let mut snapshots = Vec::new();
    for name in &files {
        let path = out_dir.join(name);
        // The comment line first: t, the scene, the dimension, the revision.
        let body = std::fs::read_to_string(&path).unwrap();
        let comment = body.lines().next().unwrap();
        let t = match name.as_str() {
            "snapshot_0000.csv" => "0.0",
            "snapshot_0001.csv" => "0.1",
            "snapshot_0002.csv" => "0.2",
            _ => "0.3",
        };
        let start = format!(
            "# sphgas snapshot: t = {t}, scene = \"Seed shock tube, 1D\", dimension = 1, revision = \""
        );
        assert!(comment.starts_with(&start), "{name}: {comment}");
        let revision = comment[start.len()..].split('"').next().unwrap();
        let hex = revision.trim_end_matches("-dirty");
        assert!(
            hex == "unknown" || (hex.len() == 12 && hex.chars().all(|c| c.is_ascii_hexdigit())),
            "{name}: revision {revision:?}"
        );
        assert!(comment.contains(", scheme = { "), "{name}: {comment}");
        let (header, rows) = read_csv(&path);
        assert_eq!(header, "id,x,vx,rho,p,e,m,h", "header of {name}");
        assert_eq!(rows.len(), 200, "data rows of {name}");
        check_rows(&path, &rows);
        snapshots.push(rows);
    }
    // snapshot_0000.csv is the initial state: gas at rest inside [-0.5, 0.5],
    // pressure 1 on the left and 0.1 on the right.
    let initial = &snapshots[1];
    for row in initial {
        let (x, vx, p) = (row[1], row[2], row[4]);
        assert!((-0.5..=0.5).contains(&x), "initial x = {x}");
        assert_eq!(vx, 0.0, "initial vx");
        let expected = if x < 0.0 { 1.0 } else { 0.1 };
        assert!(
            (p - expected).abs() < 0.05 * expected + 0.05,
            "initial p = {p} at x = {x}"
        );
    }
    // The final state has moved: the shock drives gas to +x.
    let final_rows = &snapshots[0];
    assert!(
        final_rows.iter().any(|r| r[2] > 0.1),
        "no gas moving in final.csv"
    );
    assert_ne!(
        snapshots[2], snapshots[3],
        "snapshot_0001 and snapshot_0002 are identical"
    );

    let stdout = text(&out.stdout);
    let steps = number_after(summary_line(&stdout, "steps"), "steps");
    assert!(steps >= 1.0 && steps.fract() == 0.0, "steps = {steps}");
    let wall = number_after(summary_line(&stdout, "wall seconds"), "seconds");
    assert!(wall >= 0.0 && wall.is_finite(), "wall seconds = {wall}");
    let rate = number_after(
        summary_line(&stdout, "particle-steps/s"),
        "particle-steps/s",
    );
    assert!(rate > 0.0 && rate.is_finite(), "particle-steps/s = {rate}");
    let l1 = summary_line(&stdout, "L1 errors");
    let rho = number_after(l1, "rho");
    assert!(rho > 0.0 && rho < 0.1, "L1 rho = {rho} (line {l1:?})");
    for word in ["p", "v"] {
        let v = number_after(l1, word);
        assert!(v.is_finite() && v >= 0.0, "L1 {word} = {v} (line {l1:?})");
    }
    let t = number_after(summary_line(&stdout, "t "), "t");
    assert!((t - 0.3).abs() < 1e-12, "final t = {t}");
}

#[test]
fn run_1d_writes_to_out_by_default_and_nothing_with_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        bin()
            .current_dir(dir.path())
            .args(["run".as_ref(), scene("sod_seed_1d.toml").as_os_str()])
            .args([
                "--particles",
                "100",
                "--t-end",
                "0.02",
                "--quiet",
                "--threads",
                "1",
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(&["--no-output"]);
    assert_success(&out);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "files written with --no-output"
    );
    let default = run(&[]);
    assert_success(&default);
    let written = dir.path().join("out").join("sod_seed_1d");
    assert!(written.join("snapshot_0000.csv").is_file());
    assert!(written.join("final.csv").is_file());
    let stdout = text(&out.stdout);
    summary_line(&stdout, "L1 errors");
    assert!(
        summary_line(&stdout, "particles").contains("threads 1"),
        "{stdout}"
    );
}

#[test]
fn run_2d_header() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(&[
        "run".as_ref(),
        scene("sod_seed_2d.toml").as_os_str(),
        "--particles".as_ref(),
        "2000".as_ref(),
        "--t-end".as_ref(),
        "0.05".as_ref(),
        "--output".as_ref(),
        dir.path().as_os_str(),
        "--quiet".as_ref(),
    ]);
    assert_success(&out);
    // --t-end 0.05 drops the scene's output times 0.1 and 0.2.
    assert!(dir.path().join("snapshot_0000.csv").is_file());
    assert!(!dir.path().join("snapshot_0001.csv").exists());
    let final_csv = dir.path().join("final.csv");
    let (header, rows) = read_csv(&final_csv);
    assert_eq!(header, "id,x,y,vx,vy,rho,p,e,m,h");
    let n = rows.len() as f64;
    assert!(
        (n - 2000.0).abs() / 2000.0 < 0.1,
        "about 2000 gas particles, got {n}"
    );
    check_rows(&final_csv, &rows);
    // Periodic in y: every particle stays inside [0, 0.1).
    assert!(
        rows.iter().all(|r| (0.0..0.1).contains(&r[2])),
        "y outside the periodic strip"
    );
    let (header0, _) = read_csv(&dir.path().join("snapshot_0000.csv"));
    assert_eq!(header0, header);
    let stdout = text(&out.stdout);
    assert!(
        summary_line(&stdout, "particles").contains("2D"),
        "{stdout}"
    );
    summary_line(&stdout, "L1 errors");
}

#[test]
fn run_galactic_disk_reports_its_angular_momentum() {
    let out = run(&[
        "run".as_ref(),
        scene("galactic_disk.toml").as_os_str(),
        "--particles".as_ref(),
        "2000".as_ref(),
        "--t-end".as_ref(),
        "1".as_ref(),
        "--no-output".as_ref(),
        "--quiet".as_ref(),
    ]);
    assert_success(&out);
    let stdout = text(&out.stdout);
    let disk = summary_line(&stdout, "disk");
    // The halo's potential keeps the disk together: L_z holds (measured
    // 3e-5 at 2000 particles by t = 1), no mass has left R_max yet.
    let drift = number_after(disk, "(drift");
    assert!(drift.abs() < 1e-4, "{disk}");
    assert_eq!(number_after(disk, "M(<R_max)"), 1.0, "{disk}");
    assert!(
        !stdout.contains("L1 errors"),
        "not a Riemann scene:\n{stdout}"
    );
}

// ----------------------------------------------------------------------------
// Bad input: exit 2, one line `sphgas: error: ...`, no panic.
// ----------------------------------------------------------------------------

/// Run with `args`; assert exit 2, no panic, and return stderr.
#[track_caller]
fn assert_exit_2(args: &[&std::ffi::OsStr]) -> String {
    let out = run(args);
    let stderr = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "args {args:?}: want exit 2, got {:?}\n--- stdout ---\n{}\n--- stderr ---\n{stderr}",
        out.status,
        text(&out.stdout)
    );
    assert!(
        !stderr.contains("panicked"),
        "args {args:?}: panic\n{stderr}"
    );
    assert!(
        !stderr.contains("RUST_BACKTRACE"),
        "args {args:?}: backtrace hint\n{stderr}"
    );
    stderr
}

/// Bad input caught by sphgas itself: exit 2 and one `sphgas: error:` line.
#[track_caller]
fn assert_bad_input(args: &[&std::ffi::OsStr], mentions: &[&str]) -> String {
    let stderr = assert_exit_2(args);
    assert!(
        stderr.starts_with("sphgas: error:"),
        "args {args:?}: stderr {stderr:?}"
    );
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "args {args:?}: not one line: {stderr:?}"
    );
    for m in mentions {
        assert!(
            stderr.contains(m),
            "args {args:?}: stderr should mention {m:?}: {stderr:?}"
        );
    }
    stderr
}

#[test]
fn nonexistent_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no_such_scene.toml");
    assert_bad_input(
        &["run".as_ref(), missing.as_os_str(), "--quiet".as_ref()],
        &["no_such_scene.toml"],
    );
}

#[test]
fn scene_with_typo_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("typo.toml");
    let good = std::fs::read_to_string(scene("sod_seed_1d.toml")).unwrap();
    // The `gamma = ` at the start of a line, not the one in the header comment.
    assert!(good.contains("\ngamma = "));
    std::fs::write(&path, good.replacen("\ngamma = ", "\ngama = ", 1)).unwrap();
    let out_dir = dir.path().join("out");
    assert_bad_input(
        &[
            "run".as_ref(),
            path.as_os_str(),
            "--output".as_ref(),
            out_dir.as_os_str(),
            "--quiet".as_ref(),
        ],
        &["gama"],
    );
    assert!(
        !out_dir.exists(),
        "output directory created for a bad scene"
    );
}

#[test]
fn scene_with_bad_value() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad_gamma.toml");
    let good = std::fs::read_to_string(scene("sod_seed_1d.toml")).unwrap();
    std::fs::write(
        &path,
        good.replacen("\ngamma = 1.6666666666666667", "\ngamma = 1.0", 1),
    )
    .unwrap();
    assert_bad_input(
        &["run".as_ref(), path.as_os_str(), "--quiet".as_ref()],
        &["gas.gamma"],
    );
}

#[test]
fn particles_zero() {
    let s = scene("sod_seed_1d.toml");
    assert_bad_input(
        &[
            "run".as_ref(),
            s.as_os_str(),
            "--particles".as_ref(),
            "0".as_ref(),
            "--quiet".as_ref(),
        ],
        &["particles"],
    );
}

#[test]
fn t_end_negative_exits_2() {
    // Whatever rejects it (clap or sphgas), `--t-end -1` is bad input.
    let s = scene("sod_seed_1d.toml");
    assert_exit_2(&[
        "run".as_ref(),
        s.as_os_str(),
        "--t-end".as_ref(),
        "-1".as_ref(),
        "--quiet".as_ref(),
    ]);
}

#[test]
fn t_end_negative() {
    let s = scene("sod_seed_1d.toml");
    assert_bad_input(
        &[
            "run".as_ref(),
            s.as_os_str(),
            "--t-end".as_ref(),
            "-1".as_ref(),
            "--quiet".as_ref(),
        ],
        &["t_end"],
    );
}

#[test]
fn t_end_negative_with_equals() {
    let s = scene("sod_seed_1d.toml");
    assert_bad_input(
        &[
            "run".as_ref(),
            s.as_os_str(),
            "--t-end=-1".as_ref(),
            "--quiet".as_ref(),
        ],
        &["t_end"],
    );
}

#[test]
fn t_end_zero_nan_inf() {
    let s = scene("sod_seed_1d.toml");
    for t in ["0", "nan", "inf"] {
        assert_bad_input(
            &[
                "run".as_ref(),
                s.as_os_str(),
                "--t-end".as_ref(),
                t.as_ref(),
                "--quiet".as_ref(),
            ],
            &["t_end"],
        );
    }
}

#[test]
fn output_is_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("not_a_dir");
    std::fs::write(&file, "x").unwrap();
    let s = scene("sod_seed_1d.toml");
    assert_bad_input(
        &[
            "run".as_ref(),
            s.as_os_str(),
            "--particles".as_ref(),
            "50".as_ref(),
            "--t-end".as_ref(),
            "0.01".as_ref(),
            "--output".as_ref(),
            file.as_os_str(),
            "--quiet".as_ref(),
        ],
        &["not_a_dir"],
    );
}

#[test]
fn unknown_subcommand() {
    let stderr = assert_exit_2(&["frobnicate".as_ref()]);
    assert!(stderr.contains("frobnicate"), "{stderr}");
}

#[test]
fn missing_arguments() {
    // No subcommand, and `run` without its scene.
    assert_exit_2(&[]);
    let stderr = assert_exit_2(&["run".as_ref()]);
    assert!(stderr.to_lowercase().contains("scene"), "{stderr}");
    // An option without its value, and a value that is not a number.
    let s = scene("sod_seed_1d.toml");
    assert_exit_2(&["run".as_ref(), s.as_os_str(), "--particles".as_ref()]);
    assert_exit_2(&[
        "run".as_ref(),
        s.as_os_str(),
        "--particles".as_ref(),
        "many".as_ref(),
    ]);
    assert_exit_2(&[
        "run".as_ref(),
        s.as_os_str(),
        "--particles".as_ref(),
        "-5".as_ref(),
    ]);
    assert_exit_2(&["run".as_ref(), s.as_os_str(), "--no-such-flag".as_ref()]);
}

#[test]
fn help_and_version_exit_0() {
    for args in [&["--help"][..], &["--version"], &["run", "--help"]] {
        let out = bin().args(args).output().unwrap();
        assert_success(&out);
        assert!(
            !text(&out.stdout).trim().is_empty(),
            "{args:?}: empty stdout"
        );
    }
}

// ----------------------------------------------------------------------------
// Memory: a run too large for it is refused by name (exit 2), never aborted.
// ----------------------------------------------------------------------------

/// A 3D periodic box of gas at rest on a cubic lattice of `spacing`.
fn box_3d(spacing: f64) -> String {
    let periodic = "low = \"periodic\"\nhigh = \"periodic\"";
    format!(
        "name = \"box\"\ndimension = 3\nt_end = 0.1\n\
         [domain]\nlo = [0.0, 0.0, 0.0]\nhi = [1.0, 1.0, 1.0]\n[gas]\ngamma = 1.4\n\
         [boundary.x]\n{periodic}\n[boundary.y]\n{periodic}\n[boundary.z]\n{periodic}\n\
         [[region]]\nlo = [0.0, 0.0, 0.0]\nhi = [1.0, 1.0, 1.0]\nspacing = {spacing}\n\
         density = 1.0\npressure = 1.0\n"
    )
}

/// `sphgas run SCENE --output DIR --quiet` under `ulimit -v KB` (none for
/// `None`): its output, and whether DIR exists afterwards.
fn run_limited(scene_text: &str, limit_kb: Option<u64>) -> (Output, bool) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("box.toml");
    std::fs::write(&scene, scene_text).unwrap();
    let output = dir.path().join("out");
    let mut cmd = match limit_kb {
        Some(kb) => {
            let mut sh = Command::new("sh");
            sh.args(["-c", "ulimit -v \"$1\" && shift && exec \"$@\"", "sh"])
                .arg(kb.to_string())
                .arg(env!("CARGO_BIN_EXE_sphgas"));
            sh
        }
        None => bin(),
    };
    let out = cmd
        .env_remove("RUST_BACKTRACE")
        .arg("run")
        .arg(&scene)
        .arg("--output")
        .arg(&output)
        .arg("--quiet")
        .output()
        .unwrap();
    (out, output.exists())
}

/// The case: 2.9 million 3D particles (spacing 0.007; the estimate
/// says 4.7 GB) under `ulimit -v` of 1 GB, which used to end in `memory
/// allocation of 70180968 bytes failed` (exit 134). Refused before anything
/// is built or written, with what it needs and what there is. The same
/// scene at spacing 0.05 (8 000 particles, 13 MB) runs under the same limit.
#[test]
fn a_run_larger_than_the_address_space_is_refused_by_name() {
    let limit_kb = 1 << 20;
    let (out, wrote) = run_limited(&box_3d(0.007), Some(limit_kb));
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{:?}\n{stderr}", out.status);
    assert!(
        stderr.starts_with("sphgas: error: out of memory: the particles and their buffers need ")
            && stderr.contains(" GB (2 924 207 particles × ")
            && stderr.contains(" available (fewer particles: --particles)"),
        "{stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!wrote, "the output directory was made");

    let (out, wrote) = run_limited(&box_3d(0.05), Some(limit_kb));
    assert_success(&out);
    assert!(wrote);
}

/// Without a limit of its own the run is measured against the memory
/// available (MemAvailable): 296 million particles (480 GB) are refused.
#[test]
fn a_run_larger_than_the_machine_is_refused_by_name() {
    let (out, wrote) = run_limited(&box_3d(0.0015), None);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{:?}\n{stderr}", out.status);
    assert!(
        stderr.starts_with("sphgas: error: out of memory: the particles and their buffers need ")
            && stderr.contains(" available"),
        "{stderr}"
    );
    assert!(!wrote);
}

/// `bench` checks every scene it will run before the first: the same
/// refusal, and no bench.csv.
#[test]
fn a_bench_larger_than_the_machine_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("box.toml");
    std::fs::write(&scene, box_3d(0.0015)).unwrap();
    let output = dir.path().join("bench");
    let out = bin()
        .args([
            "bench",
            scene.to_str().unwrap(),
            "--output",
            output.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{:?}\n{stderr}", out.status);
    assert!(
        stderr.contains("out of memory: the particles and their buffers need "),
        "{stderr}"
    );
    assert!(!output.join("bench.csv").exists());
}

/// The header line of a run (not --quiet) gives the particles and the
/// estimate; the summary the estimate beside the peak resident memory.
#[test]
fn run_header_and_summary_give_the_memory() {
    let out = run(&[
        "run".as_ref(),
        scene("walls_morris_1d.toml").as_os_str(),
        "--particles".as_ref(),
        "100".as_ref(),
        "--t-end".as_ref(),
        "0.01".as_ref(),
        "--no-output".as_ref(),
    ]);
    assert_success(&out);
    let stderr = text(&out.stderr);
    let header = stderr.lines().next().unwrap_or_default();
    assert!(
        header.starts_with("sphgas: ")
            && header.contains(" particles (100 gas + ")
            && header.contains(" boundary), 1D, ~")
            && header.contains(" estimated of "),
        "{stderr}"
    );
    let stdout = text(&out.stdout);
    let memory = summary_line(&stdout, "memory");
    assert!(
        memory.contains(" estimated, ") && memory.ends_with(" peak resident"),
        "{memory}"
    );
}

/// `decompose`: one row a rank count, the counts adding up (the largest
/// rank holds at least N/K), no halo on one rank and a halo on two, and a
/// report file with the same text.
#[test]
fn decompose_splits_a_scene_and_writes_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("ranks.md");
    let s = scene("sod_seed_2d.toml");
    let out = run(&[
        "decompose".as_ref(),
        s.as_os_str(),
        "--particles".as_ref(),
        "4000".as_ref(),
        "--ranks".as_ref(),
        "1,2,3".as_ref(),
        "--cost-particles".as_ref(),
        "500".as_ref(),
        "--cost-steps".as_ref(),
        "2".as_ref(),
        "--report".as_ref(),
        report.as_os_str(),
    ]);
    assert_success(&out);
    let stdout = text(&out.stdout);
    assert_eq!(std::fs::read_to_string(&report).unwrap(), stdout);
    let rows: Vec<Vec<&str>> = stdout
        .lines()
        .filter(|l| l.starts_with("| ") && l[2..].starts_with(|c: char| c.is_ascii_digit()))
        .map(|l| l.split('|').map(str::trim).collect())
        .collect();
    assert_eq!(rows.len(), 3, "{stdout}");
    let gas: usize = stdout
        .lines()
        .find_map(|l| {
            l.split(" gas particles in 2D")
                .next()
                .filter(|_| l.contains(" gas particles in 2D"))
        })
        .and_then(|n| n.parse().ok())
        .expect("the particle count");
    for (row, k) in rows.iter().zip([1usize, 2, 3]) {
        assert_eq!(row[1], k.to_string());
        let most: usize = row[2].parse().unwrap();
        assert!(
            most * k >= gas && most <= gas / k + 2,
            "{k} ranks: {most} of {gas}"
        );
        let halo: usize = row[4].parse().unwrap();
        assert_eq!(halo == 0, k == 1, "{k} ranks: halo {halo}");
    }
}

#[test]
fn decompose_refuses_a_bad_network() {
    let s = scene("sod_seed_1d.toml");
    assert_bad_input(
        &[
            "decompose".as_ref(),
            s.as_os_str(),
            "--network".as_ref(),
            "lan:fast:1".as_ref(),
        ],
        &["--network", "LATENCY_US"],
    );
    assert_bad_input(
        &[
            "decompose".as_ref(),
            s.as_os_str(),
            "--ranks".as_ref(),
            "0".as_ref(),
        ],
        &["--ranks"],
    );
}
