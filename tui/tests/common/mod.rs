//! What several CLI tests share: the example scenes, and a Python with the
//! field's own readers in a virtual environment the test makes itself with
//! pip. (Each test crate uses a part of it.)
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// `examples/scenes/NAME`.
pub fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name)
}

/// A Python with `packages` (pip requirements, pinned) in the virtual
/// environment `name` under the target directory, made once (again when
/// `check`, a Python statement such as `import meshio`, fails). `None`,
/// said on stderr, only when the package index cannot be reached; any other
/// failure to install fails the test.
pub fn python_with(name: &str, packages: &[&str], check: &str) -> Option<PathBuf> {
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let python = venv.join("bin/python");
    let has = |python: &Path| {
        Command::new(python)
            .args(["-c", check])
            .status()
            .is_ok_and(|s| s.success())
    };
    if has(&python) {
        return Some(python);
    }
    let made = Command::new("python3")
        .args(["-m", "venv"])
        .arg(&venv)
        .status();
    assert!(made.is_ok_and(|s| s.success()), "python3 -m venv failed");
    let pip = Command::new(&python)
        .args(["-m", "pip", "install", "-q"])
        .args(packages)
        .output()
        .unwrap();
    if !pip.status.success() {
        let why = String::from_utf8_lossy(&pip.stderr);
        let offline = [
            "connection",
            "Network",
            "resolve",
            "No matching distribution",
            "Could not find a version",
        ];
        assert!(
            offline.iter().any(|w| why.contains(w)),
            "pip install {packages:?} failed for another reason than the network:\n{why}"
        );
        eprintln!(
            "NOTICE: the package index cannot be reached; the read-back by {packages:?} is \
             skipped:\n{why}"
        );
        return None;
    }
    assert!(has(&python), "{check} fails after pip install {packages:?}");
    Some(python)
}
