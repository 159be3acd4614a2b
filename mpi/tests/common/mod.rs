//! What the MPI tests share: the example scenes, `mpirun` of the binary
//! with a timeout (a hang fails the test), output as text.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

pub fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name)
}

/// `mpirun -np ranks sphgas-mpi args…`, killed after `limit`.
pub fn mpirun_within(ranks: usize, args: &[&std::ffi::OsStr], limit: Duration) -> Output {
    mpirun_program(
        ranks,
        env!("CARGO_BIN_EXE_sphgas-mpi").as_ref(),
        args,
        limit,
    )
}

/// `mpirun -np ranks program args…`, killed after `limit`.
pub fn mpirun_program(
    ranks: usize,
    program: &Path,
    args: &[&std::ffi::OsStr],
    limit: Duration,
) -> Output {
    let mut child = Command::new("mpirun")
        .args(["--oversubscribe", "-np", &ranks.to_string()])
        .arg(program)
        .args(args)
        // Open MPI refuses to run as root (CI) without these.
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun (Open MPI: apt-get install openmpi-bin libopenmpi-dev)");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!(
                "mpirun -np {ranks} {} {args:?}: no end after {limit:?}",
                program.display()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

/// [`mpirun_within`] two minutes.
pub fn mpirun(ranks: usize, args: &[&std::ffi::OsStr]) -> Output {
    mpirun_within(ranks, args, Duration::from_secs(120))
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}
