//! Checkpoints of a distributed run (`sphgas-mpi run --checkpoint-every`):
//! one file a rank, `checkpoint.rank-R-of-K.ckpt` in one folder, each the
//! rank's part ([`sphgas::Sim::part_checkpoint`]: every row it holds, its
//! partition's regions and counters) with the run record as its host text.
//! A run restarts on the same number of ranks (`--restart DIR`) and goes on
//! bit for bit as it would have.

use sphgas::{Error, Result};
use std::path::{Path, PathBuf};

/// When checkpoints are due: the one-process CLI's intervals
/// (`90s`/`10m`/`2h` wall clock, a bare number simulation time).
pub use sphgas::io::checkpoint::{next_multiple, parse_interval, Interval};

/// The file of rank `rank`'s part of a run on `ranks` ranks in `dir`.
pub fn part_file(dir: &Path, rank: usize, ranks: usize) -> PathBuf {
    dir.join(format!("checkpoint.rank-{rank:04}-of-{ranks:04}.ckpt"))
}

/// The rank counts of the part files in `dir` (sorted, each once).
pub fn ranks_in(dir: &Path) -> Vec<usize> {
    let mut found: Vec<usize> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let rest = name
                .strip_prefix("checkpoint.rank-")?
                .strip_suffix(".ckpt")?;
            let (_, of) = rest.split_once("-of-")?;
            of.parse().ok()
        })
        .collect();
    found.sort_unstable();
    found.dedup();
    found
}

/// The folder of a `--restart` argument: the folder itself, or the folder
/// of one of its part files.
pub fn restart_dir(path: &Path) -> PathBuf {
    if path.is_file() {
        path.parent().unwrap_or(Path::new(".")).to_path_buf()
    } else {
        path.to_path_buf()
    }
}

/// What a restart needs besides the engine's state: the scene (its text
/// and the folder its relative paths are in), the run's settings and the
/// rank count. Stored as every part's host text.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    pub ranks: usize,
    pub scene_text: String,
    pub scene_dir: PathBuf,
    /// `--particles`: the scene rescaled to about this many gas particles.
    pub particles: Option<usize>,
    pub t_end: f64,
    pub output: Option<PathBuf>,
    pub checkpoint_every: Option<String>,
    pub checkpoint_dir: PathBuf,
    pub threads: usize,
}

const RECORD_HEAD: &str = "sphgas-mpi run record 1";
const SCENE_MARK: &str = "--- scene ---";

impl RunRecord {
    pub fn to_text(&self) -> String {
        let path = |p: &Option<PathBuf>| p.as_ref().map_or("-".into(), |p| p.display().to_string());
        format!(
            "{RECORD_HEAD}\nranks={}\nparticles={}\nt_end={:?}\noutput={}\ncheckpoint_every={}\n\
             checkpoint_dir={}\nthreads={}\nscene_dir={}\n{SCENE_MARK}\n{}",
            self.ranks,
            self.particles.map_or("-".into(), |n| n.to_string()),
            self.t_end,
            path(&self.output),
            self.checkpoint_every.as_deref().unwrap_or("-"),
            self.checkpoint_dir.display(),
            self.threads,
            self.scene_dir.display(),
            self.scene_text
        )
    }

    /// The record of [`RunRecord::to_text`]; an error names what is wrong.
    pub fn from_text(text: &str) -> Result<Self> {
        let bad = |reason: String| Error::Checkpoint {
            file: "checkpoint".into(),
            reason: format!("its run record: {reason}"),
        };
        let (head, scene) = text
            .split_once(&format!("\n{SCENE_MARK}\n"))
            .ok_or_else(|| bad("not written by sphgas-mpi run".into()))?;
        let mut lines = head.lines();
        if lines.next() != Some(RECORD_HEAD) {
            return Err(bad("not written by sphgas-mpi run".into()));
        }
        let mut value = |key: &str| -> Result<String> {
            let line = lines.next().unwrap_or_default();
            line.strip_prefix(key)
                .and_then(|l| l.strip_prefix('='))
                .map(str::to_string)
                .ok_or_else(|| bad(format!("`{key}` missing (found `{line}`)")))
        };
        let number = |key: &str, v: String| {
            v.parse::<f64>()
                .map_err(|_| bad(format!("`{key}` is `{v}`")))
        };
        let ranks = value("ranks")?;
        let ranks = ranks
            .parse()
            .map_err(|_| bad(format!("`ranks` is `{ranks}`")))?;
        let optional = |v: String| (v != "-").then_some(v);
        let particles = match optional(value("particles")?) {
            None => None,
            Some(n) => Some(
                n.parse()
                    .map_err(|_| bad(format!("`particles` is `{n}`")))?,
            ),
        };
        let t_end = number("t_end", value("t_end")?)?;
        let output = optional(value("output")?).map(PathBuf::from);
        let checkpoint_every = optional(value("checkpoint_every")?);
        let checkpoint_dir = PathBuf::from(value("checkpoint_dir")?);
        let threads = number("threads", value("threads")?)? as usize;
        let scene_dir = PathBuf::from(value("scene_dir")?);
        Ok(RunRecord {
            ranks,
            scene_text: scene.to_string(),
            scene_dir,
            particles,
            t_end,
            output,
            checkpoint_every,
            checkpoint_dir,
            threads,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_record_reads_back_and_a_foreign_text_is_refused() {
        let record = RunRecord {
            ranks: 3,
            scene_text: "dimension = 1\n[gas]\ngamma = 1.4\n".into(),
            scene_dir: "/a/b".into(),
            particles: Some(3000),
            t_end: 0.1 + 0.2,
            output: None,
            checkpoint_every: Some("10m".into()),
            checkpoint_dir: "out/x".into(),
            threads: 2,
        };
        assert_eq!(RunRecord::from_text(&record.to_text()).unwrap(), record);
        let err = RunRecord::from_text("scene = \"x\"")
            .unwrap_err()
            .to_string();
        assert!(err.contains("not written by sphgas-mpi run"), "{err}");
    }
}
