//! The C and Fortran hosts of `sphgas_mpi_create` (examples/c/mpi_tube.c,
//! examples/fortran/mpi_tube.f90), compiled with Open MPI's `mpicc` and
//! `mpifort` against `libsphgas_mpi.a` and run under `mpirun -np 1, 2, 3`:
//! each rank adds its own share of the tube's particles, and the ranks'
//! own particles after t = 0.1 must be one process's (the C host compares
//! every density by id within 1e-10, the Fortran host the count, mass and
//! density sum). Measured: densities 1.4e-14 apart on 2 ranks. The C host
//! also saves every rank's part at t = 0.05 and resumes it
//! (`sphgas_mpi_checkpoint_restore`): the same bytes at t = 0.1.

mod common;

use common::{mpirun_program, text};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The static library next to the binary, and what a Rust static library
/// needs of the system. `cargo test` builds the crate's library as an rlib
/// only, so the static library is built here (`cargo build --lib`, in the
/// binary's target directory and profile: nothing to do when it is fresh).
fn link_args() -> Vec<String> {
    let lib = built().join("libsphgas_mpi.a");
    assert!(lib.exists(), "{} (built with the crate)", lib.display());
    let mut args = vec![lib.display().to_string()];
    args.extend(SYSTEM_LIBS.map(String::from));
    args
}

/// What a Rust static library needs of the system.
const SYSTEM_LIBS: [&str; 6] = ["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl"];

/// The folder of the crate's libraries, built (`cargo build --lib` in the
/// binary's target directory and profile) on the first call.
fn built() -> &'static Path {
    static BUILT: std::sync::OnceLock<()> = std::sync::OnceLock::new();
    let dir = Path::new(env!("CARGO_BIN_EXE_sphgas-mpi"))
        .parent()
        .unwrap();
    BUILT.get_or_init(|| {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut build = Command::new(cargo);
        build
            .args(["build", "--lib", "--manifest-path"])
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
            .arg("--target-dir")
            .arg(dir.parent().unwrap());
        if dir.file_name() == Some("release".as_ref()) {
            build.arg("--release");
        }
        let out = build.output().expect("cargo");
        assert!(
            out.status.success(),
            "cargo build --lib: {}",
            text(&out.stderr)
        );
    });
    dir
}

/// `compiler` on `sources`, linked with the static library.
#[track_caller]
fn compile(compiler: &str, sources: &[PathBuf], exe: &Path, extra: &[String]) {
    compile_linked(compiler, sources, exe, extra, link_args())
}

#[track_caller]
fn compile_linked(
    compiler: &str,
    sources: &[PathBuf],
    exe: &Path,
    extra: &[String],
    link: Vec<String>,
) {
    let out = Command::new(compiler)
        .args(sources)
        .args(extra)
        .args(link)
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
fn run_on_ranks(exe: &Path, args: &[&std::ffi::OsStr], expect: &[&str]) {
    for ranks in [1, 2, 3] {
        let out = mpirun_program(ranks, exe, args, Duration::from_secs(120));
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
                && expect.iter().all(|e| stdout.contains(e)),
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
    // With a folder: each rank's part saved at t = 0.05, resumed, stepped
    // to t = 0.1 again, the same bytes on every rank.
    run_on_ranks(
        &exe,
        &[dir.as_os_str()],
        &[
            "largest density difference",
            "the same bytes as the run that went on",
        ],
    );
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
    run_on_ranks(&exe, &[], &["density sum difference"]);
}

/// The shared library is named for itself, `libsphgas_mpi.so.<ABI
/// version>` (not libsphgas's soname, which Cargo would pass on from the
/// library crate's build script), and the C host linked against it runs on
/// 2 ranks as with the static library.
#[test]
fn the_shared_library_has_its_own_soname_and_a_host_runs_on_it() {
    let shared = built().join("libsphgas_mpi.so");
    let soname = format!("libsphgas_mpi.so.{}", sphgas::ffi::SPHGAS_ABI_VERSION);
    let out = Command::new("readelf")
        .arg("-d")
        .arg(&shared)
        .output()
        .expect("readelf (binutils)");
    let dynamic = text(&out.stdout);
    assert!(dynamic.contains(&format!("[{soname}]")), "{dynamic}");
    // The soname's link, as an install makes it.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("shared-host");
    std::fs::create_dir_all(&dir).unwrap();
    let link = dir.join(&soname);
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&shared, &link).unwrap();
    let exe = dir.join("mpi_tube");
    let include = format!("-I{}", root().join("include").display());
    let linked = vec![
        link.display().to_string(),
        format!("-Wl,-rpath,{}", dir.display()),
        "-lm".into(),
    ];
    compile_linked(
        "mpicc",
        &[root().join("examples/c/mpi_tube.c")],
        &exe,
        &[include, "-Wall".into(), "-Werror".into()],
        linked,
    );
    let needed = text(
        &Command::new("readelf")
            .arg("-d")
            .arg(&exe)
            .output()
            .unwrap()
            .stdout,
    );
    assert!(needed.contains(&format!("[{soname}]")), "{needed}");
    let out = mpirun_program(2, &exe, &[], Duration::from_secs(120));
    let stdout = text(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("400 particles on 2 rank(s)"),
        "{:?}\n{stdout}\n{}",
        out.status,
        text(&out.stderr)
    );
}

/// sphgas_mpi_create with a NULL `out`, then a bad dimension, on one rank
/// only (mpi/tests/c/refused_create.c): every rank gets the error, none
/// waits in the collective duplicate for the rank that left, within the
/// timeout.
#[test]
fn a_create_refused_on_one_rank_is_refused_on_every_rank() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("refused-create");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("refused_create");
    let include = format!("-I{}", root().join("include").display());
    compile(
        "mpicc",
        &[root().join("mpi/tests/c/refused_create.c")],
        &exe,
        &[include, "-Wall".into(), "-Werror".into()],
    );
    for ranks in [1, 2, 3] {
        let out = mpirun_program(ranks, &exe, &[], Duration::from_secs(60));
        let stdout = text(&out.stdout);
        assert!(
            out.status.success() && stdout.contains("refused on every rank"),
            "{ranks} rank(s): {:?}\n{stdout}\n{}",
            out.status,
            text(&out.stderr)
        );
        eprint!("{stdout}");
    }
}
