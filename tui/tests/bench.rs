//! `sphgas bench` and `sphgas measure`, run for real on the seed's 1D tube
//! at 100 and 200 particles: bench.csv's columns and numbers against
//! `sphgas run`'s summary, the figure, a bad scheme key, a peer's results
//! measured by our code, and a snapshot measured by hand.

use std::collections::HashMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const HEADER: &str = "tool,revision,scene,scheme,dimension,particles,steps,force_evaluations,\
threads,repeats,wall_median_s,wall_min_s,wall_max_s,particle_steps_per_s,measure,error,l1_rho,\
l1_p,l1_v,t_cells,t_pairs,t_density,t_rates,t_boundaries,t_other,ns_pair_build,ns_pair_rates";

/// The second scheme of the bench, as its `--scheme` and as scene lines.
const C4: &str = "c4: kernel = \"wendland_c4\"";
const C4_SCENE: &str = "\n[scheme]\nkernel = \"wendland_c4\"\n";

fn sphgas(args: &[&OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sphgas"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .output()
        .expect("failed to start the sphgas binary")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[track_caller]
fn assert_success(out: &Output) -> String {
    assert!(
        out.status.success(),
        "sphgas failed with {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
        out.status,
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stdout)
}

fn seed_tube() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes/sod_seed_1d.toml")
}

/// The rows of a CSV file (no quoted fields), by column name.
fn read_rows(path: &Path) -> (String, Vec<HashMap<String, String>>) {
    let body = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = body.lines();
    let header = lines.next().expect("a header").to_string();
    let names: Vec<&str> = header.split(',').collect();
    let rows = lines
        .map(|l| {
            let fields: Vec<&str> = l.split(',').collect();
            assert_eq!(fields.len(), names.len(), "{l}");
            names
                .iter()
                .zip(fields)
                .map(|(n, f)| (n.to_string(), f.to_string()))
                .collect()
        })
        .collect();
    (header, rows)
}

fn num(row: &HashMap<String, String>, column: &str) -> f64 {
    row[column]
        .parse()
        .unwrap_or_else(|e| panic!("{column} = {:?}: {e}", row[column]))
}

/// `sphgas run SCENE --particles 200`'s summary: its steps and L1 errors of ρ, p, v.
fn run_summary(scene: &Path, output: Option<&Path>) -> (u64, [f64; 3], String) {
    let mut args: Vec<&OsStr> = vec![
        "run".as_ref(),
        scene.as_os_str(),
        "--particles".as_ref(),
        "200".as_ref(),
        "--quiet".as_ref(),
        "--threads".as_ref(),
        "1".as_ref(),
    ];
    match output {
        Some(dir) => args.extend(["--output".as_ref(), dir.as_os_str()]),
        None => args.push("--no-output".as_ref()),
    }
    let stdout = assert_success(&sphgas(&args));
    let line = |prefix: &str| {
        stdout
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no {prefix:?} in\n{stdout}"))
            .to_string()
    };
    let after = |line: &str, word: &str| -> f64 {
        let mut t = line.split_whitespace();
        t.by_ref().find(|t| *t == word).unwrap();
        t.next().unwrap().parse().unwrap()
    };
    let l1 = line("L1 errors");
    let steps = after(&line("steps"), "steps") as u64;
    (
        steps,
        [after(&l1, "rho"), after(&l1, "p"), after(&l1, "v")],
        l1,
    )
}

/// `sphgas bench` on the seed tube at 100 and 200 particles, once each,
/// with `extra` options; returns stdout.
fn bench(dir: &Path, extra: &[&OsStr]) -> String {
    let tube = seed_tube();
    let mut args: Vec<&OsStr> = vec![
        "bench".as_ref(),
        tube.as_os_str(),
        "--particles".as_ref(),
        "100,200".as_ref(),
        "--repeat".as_ref(),
        "1".as_ref(),
        "--threads".as_ref(),
        "1".as_ref(),
        "--output".as_ref(),
        dir.as_os_str(),
        "--quiet".as_ref(),
    ];
    args.extend_from_slice(extra);
    let out = sphgas(&args);
    let stdout = assert_success(&out);
    assert!(
        text(&out.stderr).trim().is_empty(),
        "--quiet: {}",
        text(&out.stderr)
    );
    stdout
}

#[test]
fn bench_writes_a_row_per_run_with_the_errors_of_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let stdout = bench(
        &out,
        &[
            "--scheme".as_ref(),
            "default".as_ref(),
            "--scheme".as_ref(),
            C4.as_ref(),
        ],
    );
    let (header, rows) = read_rows(&out.join("bench.csv"));
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 4);
    let schemes: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["scheme"].as_str(), r["particles"].as_str()))
        .collect();
    assert_eq!(
        schemes,
        [
            ("default", "100"),
            ("default", "200"),
            ("c4", "100"),
            ("c4", "200")
        ]
    );
    for r in &rows {
        assert_eq!(r["tool"], "sphgas");
        let rev = r["revision"].trim_end_matches("-dirty");
        assert!(
            rev == "unknown" || (rev.len() == 12 && rev.chars().all(|c| c.is_ascii_hexdigit())),
            "revision {:?}",
            r["revision"]
        );
        assert_eq!(
            (
                r["scene"].as_str(),
                r["dimension"].as_str(),
                r["threads"].as_str(),
                r["repeats"].as_str()
            ),
            ("sod_seed_1d", "1", "1", "1")
        );
        assert_eq!(r["measure"], "L1(rho)");
        assert_eq!(r["error"], r["l1_rho"]);
        let (steps, wall) = (num(r, "steps"), num(r, "wall_median_s"));
        // The default leapfrog: one force evaluation a step, one to start.
        assert!(num(r, "force_evaluations") > steps, "{r:?}");
        assert!(wall > 0.0 && num(r, "wall_min_s") <= wall && wall <= num(r, "wall_max_s"));
        let rate = num(r, "particles") * steps / wall;
        assert!(
            (num(r, "particle_steps_per_s") / rate - 1.0).abs() < 1e-9,
            "{r:?}"
        );
        let stages: f64 = [
            "t_cells",
            "t_pairs",
            "t_density",
            "t_rates",
            "t_boundaries",
            "t_other",
        ]
        .iter()
        .map(|c| num(r, c))
        .inspect(|&t| assert!(t >= 0.0, "{r:?}"))
        .sum();
        // The stages add up to the time inside the steps: at most the wall.
        assert!(stages > 0.0 && stages <= wall * 1.0001, "{stages} > {wall}");
        // The cost of a pair: positive, and the stage's seconds spread over
        // at least one list entry a particle a force pass.
        let (build, rates) = (num(r, "ns_pair_build"), num(r, "ns_pair_rates"));
        assert!(build > 0.0 && rates > 0.0, "{r:?}");
        let entries = num(r, "particles") * num(r, "force_evaluations");
        assert!(rates <= 1e9 * num(r, "t_rates") / entries, "{r:?}");
    }
    // More particles, smaller errors, in every field.
    for pair in [(&rows[0], &rows[1]), (&rows[2], &rows[3])] {
        for c in ["l1_rho", "l1_p", "l1_v"] {
            assert!(
                num(pair.1, c) < num(pair.0, c),
                "{c}: {:?} then {:?}",
                pair.0[c],
                pair.1[c]
            );
        }
    }
    // The same steps and L1 as `run --particles 200`, for both schemes.
    let c4_scene = dir.path().join("sod_seed_1d_c4.toml");
    let tube = std::fs::read_to_string(seed_tube()).unwrap();
    std::fs::write(&c4_scene, tube + C4_SCENE).unwrap();
    for (row, scene) in [(&rows[1], seed_tube()), (&rows[3], c4_scene)] {
        let (steps, l1, _) = run_summary(&scene, None);
        assert_eq!(num(row, "steps") as u64, steps, "{}", row["scheme"]);
        for (c, want) in ["l1_rho", "l1_p", "l1_v"].iter().zip(l1) {
            // The summary prints 3 significant digits.
            assert!(
                (num(row, c) - want).abs() <= 5e-3 * want,
                "{}: {c} {} against {want}",
                row["scheme"],
                row[*c]
            );
        }
    }
    // The table has every run and its stage shares.
    assert!(stdout.starts_with("tool"), "{stdout}");
    assert!(
        stdout.contains("L1(rho)") && stdout.contains("rates") && stdout.contains(" %"),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("sphgas ")).count(),
        4,
        "{stdout}"
    );

    let svg = std::fs::read_to_string(out.join("bench.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
        "{}",
        &svg[..80]
    );
    assert_eq!(svg.matches("<svg").count(), svg.matches("</svg>").count());
    assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
    for label in ["sphgas: default", "sphgas: c4", "L1(rho)", "wall seconds"] {
        assert!(svg.contains(label), "{label} is not in the figure");
    }
    // One line per scheme (and the legend's).
    assert!(svg.matches("<polyline").count() >= 2);

    // The markdown report: the command, the same table, the figure.
    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(md.contains("Generated by `sphgas bench "), "{md}");
    assert!(md.contains("--repeat 1"), "{md}");
    let table_line = stdout.lines().find(|l| l.starts_with("sphgas ")).unwrap();
    assert!(md.contains(table_line), "{md}");
    assert!(md.contains("![error against wall time](bench.svg)"));
}

#[test]
fn a_bad_scheme_key_exits_2_naming_it_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("bench");
    let out = sphgas(&[
        "bench".as_ref(),
        seed_tube().as_os_str(),
        "--scheme".as_ref(),
        "default".as_ref(),
        "--scheme".as_ref(),
        "odd: courant = 0.2; colour = 1".as_ref(),
        "--output".as_ref(),
        out_dir.as_os_str(),
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("sphgas: error: --scheme \"odd\""),
        "{stderr}"
    );
    assert!(stderr.contains("scheme.colour"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!out_dir.exists(), "the output directory was created");
    // A bad value is named too, and so is a repeat of zero.
    let out = sphgas(&[
        "bench".as_ref(),
        seed_tube().as_os_str(),
        "--scheme".as_ref(),
        "x: courant = 3".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("scheme.courant"),
        "{}",
        text(&out.stderr)
    );
    let out = sphgas(&[
        "bench".as_ref(),
        seed_tube().as_os_str(),
        "--repeat".as_ref(),
        "0".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("must be at least 1"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_peers_snapshot_is_measured_by_our_code() {
    let dir = tempfile::tempdir().unwrap();
    // The peer's "final state": our own run's final.csv at 200 particles.
    let ours = dir.path().join("run");
    let (_, _, l1_line) = run_summary(&seed_tube(), Some(&ours));
    let peer = dir.path().join("peer");
    std::fs::create_dir(&peer).unwrap();
    std::fs::copy(ours.join("final.csv"), peer.join("n200.csv")).unwrap();
    let runs = "tool,revision,scheme,particles,steps,force_evaluations,threads,repeats,\
                wall_median_s,wall_min_s,wall_max_s,snapshot\n\
                pysph,v1.2,gasd,200,400,,2,3,1.5,1.25,2,n200.csv\n";
    std::fs::write(peer.join("runs.csv"), runs).unwrap();
    let out = dir.path().join("bench");
    let stdout = bench(&out, &["--peer-results".as_ref(), peer.as_os_str()]);
    let (_, rows) = read_rows(&out.join("bench.csv"));
    assert_eq!(rows.len(), 3, "two of ours, the peer's");
    let (mine, theirs) = (&rows[1], &rows[2]);
    assert_eq!(mine["particles"], "200");
    assert_eq!(
        (
            theirs["tool"].as_str(),
            theirs["revision"].as_str(),
            theirs["scheme"].as_str()
        ),
        ("pysph", "v1.2", "gasd")
    );
    assert_eq!(
        (
            theirs["steps"].as_str(),
            theirs["threads"].as_str(),
            theirs["repeats"].as_str()
        ),
        ("400", "2", "3")
    );
    assert_eq!(theirs["wall_median_s"], "1.5");
    assert_eq!(num(theirs, "particle_steps_per_s"), 200.0 * 400.0 / 1.5);
    // One definition of the error: the same state gives the same numbers.
    for c in ["measure", "error", "l1_rho", "l1_p", "l1_v"] {
        assert_eq!(theirs[c], mine[c], "{c}");
    }
    for c in ["force_evaluations", "t_cells", "t_rates", "t_other"] {
        assert_eq!(theirs[c], "", "{c}");
    }
    assert!(stdout.lines().any(|l| l.starts_with("pysph ")), "{stdout}");
    assert!(std::fs::read_to_string(out.join("bench.svg"))
        .unwrap()
        .contains("pysph: gasd"));

    // `measure` gives the summary's L1 line for the same file.
    let snapshot = ours.join("final.csv");
    let stdout = assert_success(&sphgas(&[
        "measure".as_ref(),
        seed_tube().as_os_str(),
        snapshot.as_os_str(),
        "--particles".as_ref(),
        "200".as_ref(),
    ]));
    assert!(
        stdout.lines().any(|l| l == l1_line),
        "{l1_line:?} not in\n{stdout}"
    );
    let l1: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("L1(rho)"))
        .unwrap_or_else(|| panic!("{stdout}"))
        .trim()
        .parse()
        .unwrap();
    assert_eq!(l1.to_string(), mine["l1_rho"]);

    // A missing snapshot and a bad number are named with their row.
    std::fs::write(peer.join("runs.csv"), runs.replace("n200.csv", "gone.csv")).unwrap();
    let refused = || {
        let out = sphgas(&[
            "bench".as_ref(),
            seed_tube().as_os_str(),
            "--particles".as_ref(),
            "100".as_ref(),
            "--output".as_ref(),
            out.as_os_str(),
            "--peer-results".as_ref(),
            peer.as_os_str(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
        text(&out.stderr)
    };
    let e = refused();
    assert!(
        e.contains("runs.csv: row 1 (line 2)") && e.contains("gone.csv"),
        "{e}"
    );
    std::fs::write(
        peer.join("runs.csv"),
        runs.replace(",400,", ",four hundred,"),
    )
    .unwrap();
    let e = refused();
    assert!(
        e.contains("row 1 (line 2), column steps: not a whole number"),
        "{e}"
    );
    std::fs::write(peer.join("runs.csv"), runs).unwrap();
    std::fs::write(
        peer.join("n200.csv"),
        "id,x,vx,rho,p,e,m,h\n0,0.1,0,1,1,oops,0.001,0.01\n",
    )
    .unwrap();
    let e = refused();
    assert!(
        e.contains("n200.csv") && e.contains("column e: not a number"),
        "{e}"
    );
}

/// A case whose measures read the run's history (the free seed tube's mass
/// in the box at its output times) is measured from the folder of states
/// `run --output` writes, to the suite's own values for the same run made
/// in this process; one file of it is refused with the folder's layout,
/// and a folder missing a state is refused by the file's name.
#[test]
fn a_folder_of_states_is_measured_as_the_suite_measures_the_run() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes/hard/seed_tube_free.toml");
    let scene = path.as_os_str();
    let dir = tempfile::tempdir().unwrap();
    let states = dir.path().join("states");
    assert_success(&sphgas(&[
        "run".as_ref(),
        scene,
        "--particles".as_ref(),
        "200".as_ref(),
        "--threads".as_ref(),
        "1".as_ref(),
        "--quiet".as_ref(),
        "--output".as_ref(),
        states.as_os_str(),
    ]));
    let stdout = assert_success(&sphgas(&[
        "measure".as_ref(),
        scene,
        states.as_os_str(),
        "--particles".as_ref(),
        "200".as_ref(),
    ]));
    // The free ends let the gas out of the box: final.csv holds what is left.
    let left = std::fs::read_to_string(states.join("final.csv"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .count()
        - 1;
    assert!(left < 200, "{left}");
    assert!(
        stdout.contains(&format!(
            "5 from t = 0 to 2.2, {left} gas particles at the end"
        )),
        "{stdout}"
    );
    let mut expected = sphgas::Scene::from_toml(&std::fs::read_to_string(&path).unwrap()).unwrap();
    expected.set_particle_count(200).unwrap();
    let run = sphgas::problem::suite::run_scene(expected, Some(1)).unwrap();
    let case = sphgas::problem::suite::case("seed_tube_free").unwrap();
    let judged = case.judge(std::slice::from_ref(&run)).unwrap().measures;
    assert_eq!(judged.len(), 4, "{judged:?}");
    for m in &judged {
        // "mass in box at t = 1" is a prefix of "… t = 1.6": match the name
        // and the space after it.
        let value: f64 = stdout
            .lines()
            .find_map(|l| l.strip_prefix(&format!("{} ", m.name)))
            .unwrap_or_else(|| panic!("{:?} not in\n{stdout}", m.name))
            .trim()
            .parse()
            .unwrap();
        // The same run (one thread either way), its states read back at
        // full precision: the same numbers.
        assert_eq!(value, m.value, "{}", m.name);
    }

    let refused = |what: &Path| {
        let out = sphgas(&["measure".as_ref(), scene, what.as_os_str()]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
        text(&out.stderr)
    };
    let e = refused(&states.join("final.csv"));
    assert!(
        e.contains(
            "one snapshot cannot give them: give the folder of the run's states \
             (snapshot_0000.csv, snapshot_0001.csv, snapshot_0002.csv, snapshot_0003.csv, final.csv)"
        ),
        "{e}"
    );
    std::fs::remove_file(states.join("snapshot_0002.csv")).unwrap();
    let e = refused(&states);
    assert!(
        e.contains("no snapshot_0002.csv, the state at t = 1 "),
        "{e}"
    );
}
