//! `sphgas-mpi halo-check` under `mpirun -np 1, 2, 3`: every rank receives
//! exactly its halo, and the summation density of its particles from it is
//! one process's to round-off, for the seed tube, the 2D strip (walls, periodic y), a
//! recycling flow (the strip with recycling x) and the galactic disk; a bad
//! scene is reported once and every rank exits 2. Every run has a timeout:
//! a hang fails the test.

mod common;

use common::{mpirun, scene, text};
use std::path::Path;

#[track_caller]
fn every_rank_gets_its_halo(path: &Path, ranks: usize) {
    let out = mpirun(
        ranks,
        &[
            "halo-check".as_ref(),
            path.as_os_str(),
            "--particles".as_ref(),
            "3000".as_ref(),
        ],
    );
    let stdout = text(&out.stdout);
    assert!(
        out.status.success(),
        "{} on {ranks}: {:?}\n{stdout}\n{}",
        path.display(),
        out.status,
        text(&out.stderr)
    );
    let lines: Vec<&str> = stdout.lines().filter(|l| l.starts_with("rank ")).collect();
    assert_eq!(lines.len(), ranks, "{stdout}");
    assert!(
        lines.iter().all(|l| l.ends_with("exactly its halo")),
        "{stdout}"
    );
    // The density of every rank's particles from its halo is one process's
    // to round-off (sphgas-mpi fails above 1e-12; measured: at most 9e-16).
    let prefix = "summation density of every rank's particles against one process: \
                  largest relative difference ";
    let difference: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix(prefix))
        .unwrap_or_else(|| panic!("no density line\n{stdout}"))
        .parse()
        .unwrap();
    assert!(difference < 1e-14, "{}: {difference}", path.display());
    // One rank has no halo; more ranks each have one.
    let halo = |l: &str| -> usize {
        l.split(", ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(
        lines.iter().all(|l| (halo(l) == 0) == (ranks == 1)),
        "{stdout}"
    );
}

#[test]
fn halos_of_the_reference_scenes_on_one_two_and_three_ranks() {
    let dir = std::env::temp_dir().join(format!("sphgas-mpi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let strip = std::fs::read_to_string(scene("sod_seed_2d.toml")).unwrap();
    let recycle = strip.replace(
        "[boundary.x]\nlow = \"morris_wall\"\nhigh = \"morris_wall\"",
        "[boundary.x]\nlow = \"recycle\"\nhigh = \"recycle\"\n\
         inflow = { density = 1.0, pressure = 1.0, velocity = [1.0, 0.0] }",
    );
    assert_ne!(recycle, strip, "the strip's walls were not found");
    let recycle_path = dir.join("recycle_2d.toml");
    std::fs::write(&recycle_path, recycle).unwrap();
    for path in [
        scene("sod_seed_1d.toml"),
        scene("sod_seed_2d.toml"),
        recycle_path,
        scene("galactic_disk.toml"),
    ] {
        for ranks in 1..=3 {
            every_rank_gets_its_halo(&path, ranks);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_scene_is_reported_once_and_every_rank_exits_2() {
    let dir = std::env::temp_dir().join(format!("sphgas-mpi-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"bad\"\ndimension = 2\nt_end = 1\nnot_a_key = 3\n",
    )
    .unwrap();
    let out = mpirun(3, &["halo-check".as_ref(), bad.as_os_str()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.matches("sphgas-mpi: error:").count(), 1, "{stderr}");
    assert!(
        stderr.contains("not_a_key") || stderr.contains("domain"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}
