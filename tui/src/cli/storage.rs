//! Where a run writes, checked before its first step: each directory (the
//! output, the checkpoint's) must take a file — a probe is written, synced
//! and removed, so a read-only or full directory is named at the start,
//! not hours in — and each file system must have room for what the run
//! will write there: the snapshots to come (the first one's size in each
//! format, CSV numbers counted at full precision, times their number) and
//! the checkpoint twice (the new one is written beside the old before it
//! replaces it). A run that does not fit
//! is refused with the numbers, unless `--ignore-disk-space`.

use crate::failure::Failure;
use sphgas::memory::format_bytes;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// Bytes a run will write into one directory.
#[derive(Clone, Debug)]
pub struct Need {
    pub dir: PathBuf,
    pub bytes: u64,
    /// What the bytes are, for the message (`12 snapshots of 96 kB`).
    pub what: String,
}

/// The bytes free to an unprivileged writer on `dir`'s file system.
pub fn free_bytes(dir: &Path) -> std::io::Result<u64> {
    use std::os::unix::ffi::OsStrExt;
    let path = std::ffi::CString::new(dir.as_os_str().as_bytes())
        .map_err(|_| std::io::Error::other("a NUL byte in the path"))?;
    // SAFETY: statvfs writes only into `stat`; `path` is NUL-terminated.
    let mut stat: libc::statvfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statvfs(path.as_ptr(), &mut stat) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok((stat.f_bavail as u64).saturating_mul(stat.f_frsize as u64))
}

/// Write, sync and remove a small file in `dir`: the error names the
/// directory and the reason (a read-only file system, no permission, a
/// full disk).
pub fn probe(dir: &Path) -> Result<(), Failure> {
    use std::io::Write;
    let path = dir.join(format!(".sphgas-probe{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&path)?;
        f.write_all(b"sphgas checks that this directory takes files\n")?;
        f.sync_all()
    })();
    let _ = std::fs::remove_file(&path);
    written.map_err(|e| Failure {
        message: format!("{} does not take files: {e}", dir.display()),
        bad_input: true,
    })
}

/// Probe every directory of `needs`, then check that each file system has
/// room for the needs of its directories together (unless `ignore_space`);
/// returns a line for each file system, `out/sod: needs up to 1.20 MB
/// (…), 34.1 GB free`.
pub fn check(needs: &[Need], ignore_space: bool) -> Result<Vec<String>, Failure> {
    let mut by_device: Vec<(u64, Vec<&Need>)> = Vec::new();
    for need in needs {
        probe(&need.dir)?;
        let device = std::fs::metadata(&need.dir)
            .map_err(|e| Failure {
                message: format!("{}: {e}", need.dir.display()),
                bad_input: true,
            })?
            .dev();
        match by_device.iter_mut().find(|(d, _)| *d == device) {
            Some((_, list)) => list.push(need),
            None => by_device.push((device, vec![need])),
        }
    }
    let mut lines = Vec::new();
    for (_, list) in by_device {
        let dir = &list[0].dir;
        let free = free_bytes(dir).map_err(|e| Failure {
            message: format!("{}: cannot read the free space: {e}", dir.display()),
            bad_input: false,
        })?;
        let bytes: u64 = list.iter().map(|n| n.bytes).sum();
        let mut dirs: Vec<String> = list.iter().map(|n| n.dir.display().to_string()).collect();
        dirs.dedup();
        let what: Vec<&str> = list.iter().map(|n| n.what.as_str()).collect();
        let line = format!(
            "{}: needs up to {} ({}), {} free",
            dirs.join(" and "),
            format_bytes(bytes),
            what.join("; "),
            format_bytes(free)
        );
        if bytes > free && !ignore_space {
            return Err(Failure {
                message: format!(
                    "not enough disk space: {line}. Free some, write fewer snapshots (the \
                     scene's output_times, --format), write them elsewhere (--output, \
                     --checkpoint-dir), or run anyway with --ignore-disk-space"
                ),
                bad_input: true,
            });
        }
        lines.push(line);
    }
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_writable_directory_passes_and_its_free_space_is_read() {
        let dir = tempfile::tempdir().unwrap();
        probe(dir.path()).unwrap();
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "the probe is removed"
        );
        assert!(free_bytes(dir.path()).unwrap() > 0);
        let need = |bytes| Need {
            dir: dir.path().to_path_buf(),
            bytes,
            what: "snapshots".into(),
        };
        let lines = check(&[need(10)], false).unwrap();
        assert!(
            lines[0].contains("needs up to 10 B (snapshots)"),
            "{lines:?}"
        );
        let refused = check(&[need(u64::MAX / 2)], false).unwrap_err();
        assert!(
            refused.message.starts_with("not enough disk space"),
            "{}",
            refused.message
        );
        assert!(refused.bad_input);
        check(&[need(u64::MAX / 2)], true).unwrap();
    }

    #[test]
    fn a_missing_directory_is_named() {
        let e = probe(Path::new("/no/such/dir")).unwrap_err();
        assert!(
            e.message.starts_with("/no/such/dir does not take files"),
            "{}",
            e.message
        );
    }
}
