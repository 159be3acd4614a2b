//! What a C or Fortran user does: scripts/install.sh into a prefix, then
//! build the examples with pkg-config and run them. Tools a fresh machine
//! may lack (pkg-config, gfortran, valgrind; CI installs them) make the
//! tests that need them print a notice and pass.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use sphgas_ffi_tests::root;

const EXPECTED: &str = "sod: t = 0.100000 steps = ";
const EXPECTED_REST: &str = " particles = 400 mass = 1.000000 max density = ";

fn have(tool: &str) -> bool {
    let found = Command::new(tool).arg("--version").output().is_ok();
    if !found {
        eprintln!("NOTICE: `{tool}` not found: skipping (CI installs it)");
    }
    found
}

fn run(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The libraries cargo built with this test (the `sphgas` dependency's
/// cdylib and staticlib sit next to the test binary, in target/<profile>/deps).
fn built_libraries() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap().to_path_buf();
    assert!(
        deps.join("libsphgas.so").exists(),
        "no libsphgas.so in {}",
        deps.display()
    );
    deps
}

/// A prefix installed once per test run by scripts/install.sh.
fn prefix() -> &'static Path {
    static PREFIX: OnceLock<tempfile::TempDir> = OnceLock::new();
    PREFIX
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            run(Command::new("bash")
                .arg(root().join("scripts/install.sh"))
                .arg(dir.path())
                .env("SPHGAS_LIB_DIR", built_libraries()));
            dir
        })
        .path()
}

fn pkg_config(args: &[&str]) -> Vec<String> {
    let out = run(Command::new("pkg-config")
        .args(args)
        .env("PKG_CONFIG_PATH", prefix().join("lib/pkgconfig")));
    String::from_utf8(out.stdout)
        .unwrap()
        .split_whitespace()
        .map(String::from)
        .collect()
}

fn check_output(out: &Output) -> String {
    let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
    assert!(
        text.starts_with(EXPECTED) && text.contains(EXPECTED_REST),
        "unexpected output: {text}"
    );
    text
}

fn work_dir() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

/// The C example, built against the shared library the way the README says.
fn c_example() -> PathBuf {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        let exe = work_dir().join("sod_c");
        run(Command::new("cc")
            .arg(root().join("examples/c/sod.c"))
            .args(pkg_config(&["--cflags", "--libs", "sphgas"]))
            .arg("-o")
            .arg(&exe));
        exe
    })
    .clone()
}

#[test]
fn install_layout_and_soname() {
    let p = prefix();
    for f in [
        "include/sphgas.h",
        "include/sphgas.f90",
        "lib/libsphgas.a",
        "lib/libsphgas.so",
        "lib/libsphgas.so.1",
        "lib/pkgconfig/sphgas.pc",
    ] {
        assert!(p.join(f).exists(), "{f} not installed");
    }
    let abi = sphgas::ffi::SPHGAS_ABI_VERSION;
    assert_eq!(
        std::fs::read_link(p.join("lib/libsphgas.so")).unwrap(),
        Path::new(&format!("libsphgas.so.{abi}"))
    );
    if Command::new("readelf").arg("--version").output().is_ok() {
        let out = run(Command::new("readelf")
            .arg("-d")
            .arg(p.join("lib/libsphgas.so")));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains(&format!("[libsphgas.so.{abi}]")),
            "soname: {text}"
        );
    }
}

#[test]
fn c_example_builds_with_pkg_config_and_runs() {
    if !have("pkg-config") || !have("cc") {
        return;
    }
    let out = run(Command::new(c_example()).env("LD_LIBRARY_PATH", prefix().join("lib")));
    check_output(&out);
}

#[test]
fn c_example_links_statically() {
    if !have("pkg-config") || !have("cc") {
        return;
    }
    let exe = work_dir().join("sod_static");
    let libs: Vec<String> = pkg_config(&["--static", "--libs-only-l", "sphgas"])
        .into_iter()
        .filter(|l| l != "-lsphgas")
        .collect();
    run(Command::new("cc")
        .arg(root().join("examples/c/sod.c"))
        .args(pkg_config(&["--cflags", "sphgas"]))
        .arg(prefix().join("lib/libsphgas.a"))
        .args(libs)
        .arg("-o")
        .arg(&exe));
    check_output(&run(&mut Command::new(&exe)));
}

/// The Fortran example prints exactly what the C example prints.
#[test]
fn fortran_example_matches_the_c_example() {
    if !have("pkg-config") || !have("cc") || !have("gfortran") {
        return;
    }
    let exe = work_dir().join("sod_fortran");
    run(Command::new("gfortran")
        .args(["-std=f2003", "-Wall", "-Werror"])
        .arg(root().join("examples/fortran/sod.f90"))
        .args(pkg_config(&["--cflags", "--libs", "sphgas-fortran"]))
        .arg("-o")
        .arg(&exe));
    let lib = prefix().join("lib");
    let fortran = check_output(&run(Command::new(&exe).env("LD_LIBRARY_PATH", &lib)));
    let c = check_output(&run(Command::new(c_example()).env("LD_LIBRARY_PATH", &lib)));
    assert_eq!(fortran, c);
}

/// A Fortran host saves a checkpoint, restores it and continues to the
/// same bits (examples/fortran/restart.f90).
#[test]
fn fortran_host_checkpoints_and_restores() {
    if !have("pkg-config") || !have("cc") || !have("gfortran") {
        return;
    }
    let exe = work_dir().join("restart_fortran");
    run(Command::new("gfortran")
        .args(["-std=f2003", "-Wall", "-Werror"])
        .arg(root().join("examples/fortran/restart.f90"))
        .args(pkg_config(&["--cflags", "--libs", "sphgas-fortran"]))
        .arg("-o")
        .arg(&exe));
    let file = work_dir().join("fortran.ckpt");
    let out = run(Command::new(&exe)
        .arg(root().join("examples/scenes/sod_seed_1d.toml"))
        .arg(&file)
        .env("LD_LIBRARY_PATH", prefix().join("lib")));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("restart: identical after") && text.contains(" 1000 particles"),
        "{text}"
    );
}

/// The C host under valgrind's memcheck: no invalid access, no definite leak.
#[test]
fn c_example_is_valgrind_clean() {
    if !have("pkg-config") || !have("cc") || !have("valgrind") {
        return;
    }
    let out = run(Command::new("valgrind")
        .args([
            "-q",
            "--error-exitcode=1",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite",
            "--show-leak-kinds=definite",
        ])
        .arg(c_example())
        .env("LD_LIBRARY_PATH", prefix().join("lib")));
    check_output(&out);
}

/// The C test programs (the `c_api` test binary built with this one) under
/// memcheck: the error paths, views, callbacks and the poisoned handle.
#[test]
fn c_tests_are_valgrind_clean() {
    if !have("valgrind") {
        return;
    }
    let deps = built_libraries();
    let newest = std::fs::read_dir(&deps)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            name.starts_with("c_api-") && !name.ends_with(".d")
        })
        .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok());
    let Some(binary) = newest else {
        eprintln!("NOTICE: the c_api test binary is not built: skipping");
        return;
    };
    run(Command::new("valgrind")
        .args([
            "-q",
            "--error-exitcode=1",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite",
            "--show-leak-kinds=definite",
        ])
        .arg(binary.path())
        .args(["--test-threads=1", "-q"]));
}
