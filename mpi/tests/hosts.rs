//! The C and Fortran hosts of `sphgas_mpi_create` (examples/c/mpi_tube.c,
//! examples/fortran/mpi_tube.f90), compiled with Open MPI's `mpicc` and
//! `mpifort` against `libsphgas_mpi.a` and run under `mpirun -np 1, 2, 3`:
//! each rank adds its own share of the tube's particles, and the ranks'
//! own particles after t = 0.1 must be one process's (the C host compares
//! every density by id within 1e-10, the Fortran host the count, mass and
//! density sum). Measured: densities 1.4e-14 apart on 2 ranks.

mod common;

use common::{mpirun_program, text};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The static library next to the binary (the crate's own build), and
/// what a Rust static library needs of the system.
fn link_args() -> Vec<String> {
    let dir = Path::new(env!("CARGO_BIN_EXE_sphgas-mpi"))
        .parent()
        .unwrap();
    let lib = dir.join("libsphgas_mpi.a");
    assert!(lib.exists(), "{} (built with the crate)", lib.display());
    let mut args = vec![lib.display().to_string()];
    args.extend(["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl"].map(String::from));
    args
}

#[track_caller]
fn compile(compiler: &str, sources: &[PathBuf], exe: &Path, extra: &[String]) {
    let out = Command::new(compiler)
        .args(sources)
        .args(extra)
        .args(link_args())
        .arg("-o")
        .arg(exe)
        .output()
        .unwrap_or_else(|e| panic!("{compiler}: {e} (apt-get install libopenmpi-dev)"));
    assert!(
        out.status.success(),
        "{compiler} {sources:?}:\n{}",
        text(&out.stderr)
    );
}

#[track_caller]
fn run_on_ranks(exe: &Path, expect: &str) {
    for ranks in [1, 2, 3] {
        let out = mpirun_program(ranks, exe, &[], Duration::from_secs(120));
        let stdout = text(&out.stdout);
        assert!(
            out.status.success(),
            "{} on {ranks}: {:?}\n{stdout}\n{}",
            exe.display(),
            out.status,
            text(&out.stderr)
        );
        assert!(
            stdout.contains(&format!("400 particles on {ranks} rank(s)"))
                && stdout.contains(expect),
            "{stdout}"
        );
        eprint!("{stdout}");
    }
}

#[test]
fn the_c_host_on_ranks_is_one_process() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c-host");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("mpi_tube");
    let include = format!("-I{}", root().join("include").display());
    compile(
        "mpicc",
        &[root().join("examples/c/mpi_tube.c")],
        &exe,
        &[include, "-Wall".into(), "-Werror".into()],
    );
    run_on_ranks(&exe, "largest density difference");
}

#[test]
fn the_fortran_host_on_ranks_is_one_process() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fortran-host");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("mpi_tube_f");
    let modules = format!("-J{}", dir.display());
    compile(
        "mpifort",
        &[
            root().join("include/sphgas.f90"),
            root().join("include/sphgas_mpi.f90"),
            root().join("examples/fortran/mpi_tube.f90"),
        ],
        &exe,
        &[modules],
    );
    run_on_ranks(&exe, "density sum difference");
}
