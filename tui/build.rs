//! The git revision the binary is built from, as `SPHGAS_REVISION` at
//! compile time (`bench` writes it in every row): `git rev-parse
//! --short=12 HEAD`, with `-dirty` when `git status --porcelain` lists
//! anything, `unknown` without git or outside a checkout. Rebuilt when HEAD,
//! the branch it points to, the index or a source that goes into the binary
//! changes, so that it stays right (a change to a file that does not go
//! into the binary, such as the docs, does not rebuild it).
use std::path::Path;
use std::process::Command;

/// A git command's trimmed stdout, if it ran and succeeded.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Rebuild when `path` changes (a missing path would rebuild every time).
fn watch(path: &Path) {
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    // What goes into the binary: a change makes a checkout dirty.
    for path in [
        "src",
        "Cargo.toml",
        "../src",
        "../Cargo.toml",
        "../Cargo.lock",
        "../examples/scenes",
    ] {
        watch(Path::new(path));
    }
    // A worktree keeps HEAD and its index in its own git directory, the
    // branches in the common one.
    if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
        for file in ["HEAD", "index"] {
            watch(&Path::new(&dir).join(file));
        }
    }
    if let Some(common) = git(&["rev-parse", "--git-common-dir"]) {
        let common = Path::new(&common);
        watch(&common.join("packed-refs"));
        if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watch(&common.join(branch));
        }
    }
    let revision = match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(hash) if !hash.is_empty() => {
            let dirty = git(&["status", "--porcelain"]).is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{hash}-dirty")
            } else {
                hash
            }
        }
        _ => "unknown".to_string(),
    };
    println!("cargo:rustc-env=SPHGAS_REVISION={revision}");
}
