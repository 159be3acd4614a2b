//! `sphgas suite`, run for real: the table, the exit codes (0 all pass,
//! 1 a case fails, 2 bad input) and the report (markdown + SVG figures).

use std::process::{Command, Output};

fn suite(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sphgas"))
        .arg("suite")
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("failed to start the sphgas binary")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn list_names_every_case() {
    let out = suite(&["--list"]);
    assert_eq!(out.status.code(), Some(0));
    let stdout = text(&out.stdout);
    for case in sphgas::problem::suite::cases() {
        assert!(stdout.contains(case.name), "{stdout}");
    }
}

#[test]
fn a_passing_case_exits_0_and_writes_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = suite(&["--case", "toro_2", "--report", dir.path().to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    assert!(stdout.starts_with("case"), "{stdout}");
    assert!(
        stdout.contains("toro_2") && stdout.contains("L1(ρ)"),
        "{stdout}"
    );
    assert!(stdout.contains("1 of 1 cases pass"), "{stdout}");
    let md = std::fs::read_to_string(dir.path().join("suite.md")).unwrap();
    assert!(md.contains("| case | D | particles |"), "{md}");
    assert!(md.contains("| toro_2 | 1 | 2000 |"), "{md}");
    assert!(md.contains("](suite/toro_2.svg)"), "{md}");
    let svg = std::fs::read_to_string(dir.path().join("suite/toro_2.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..100]);
    assert!(svg.contains("Toro 2 (123) at t = 0.15"));
    assert!(svg.contains("<polyline"), "the exact solution is a line");
}

#[test]
fn a_run_that_stops_fails_the_case_and_says_where() {
    // The seed's energy equation breaks at the first step of Toro's test 3.
    let out = suite(&[
        "--case",
        "toro_3",
        "--scheme",
        "energy = \"symmetric\"",
        "--scheme",
        "conductivity = 0.0",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("stopped at t = 0 of 0.012"), "{stdout}");
    assert!(
        stdout.contains("toro_3: unstable step at t = 0"),
        "{stdout}"
    );
    assert!(stdout.contains("0 of 1 cases pass"), "{stdout}");
}

#[test]
fn bad_input_exits_2_and_names_it() {
    for (args, mention) in [
        (&["--case", "toro_9"][..], "toro_1"),
        (
            &["--case", "toro_1", "--scheme", "colour = 1"][..],
            "scheme.colour",
        ),
        (
            &["--case", "toro_1", "--scheme", "courant = 2"][..],
            "scheme.courant",
        ),
    ] {
        let out = suite(args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.starts_with("sphgas: error:"), "{stderr}");
        assert!(stderr.contains(mention), "{args:?}: {stderr}");
    }
}
