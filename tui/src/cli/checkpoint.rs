//! `run --checkpoint-every`, `--checkpoint-dir` and `--restart`: when
//! checkpoints are due, what the CLI stores beside the engine's state (the
//! scene's text and the run's overrides, so that a checkpoint alone
//! resumes the run), and a run rebuilt from one.

use crate::failure::Failure;
use serde::{Deserialize, Serialize};
use sphgas::io::checkpoint::CheckpointFile;
use sphgas::problem::DiskTotals;
use sphgas::{Scene, Simulation};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The file name a run's checkpoints go to (replaced atomically each time).
pub const CHECKPOINT_FILE: &str = "checkpoint.ckpt";

pub use sphgas::io::checkpoint::{next_multiple, parse_interval, Interval};

/// What the CLI keeps in a checkpoint beside the engine's state (TOML).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct RunRecord {
    /// The scene file's text, and where its relative paths start.
    pub scene: String,
    pub scene_dir: PathBuf,
    /// The scene file's stem (the default output directory's name).
    pub stem: String,
    /// `--particles` of the original run, if given.
    pub particles: Option<usize>,
    /// The run's t_end.
    pub t_end: f64,
    /// Where its snapshots went (`None`: `--no-output`).
    pub output: Option<PathBuf>,
    /// L_z and mass within R_max of the disk at t = 0 (the summary's drift).
    pub disk_start: Option<[f64; 2]>,
    /// `--checkpoint-every` and the checkpoints' directory: a resumed run
    /// goes on writing them as the original did (unless told otherwise).
    pub checkpoint_every: Option<String>,
    pub checkpoint_dir: Option<PathBuf>,
}

impl RunRecord {
    pub fn disk_totals(&self) -> Option<DiskTotals> {
        self.disk_start.map(|[l, m]| DiskTotals {
            angular_momentum: l,
            mass_within: m,
        })
    }
}

/// When the next checkpoint is due, and where it goes.
#[derive(Debug)]
pub struct Schedule {
    every: Interval,
    pub path: PathBuf,
    next_time: f64,
    last_wall: Instant,
}

impl Schedule {
    /// Checkpoints `every` into `dir`, the first one due after `time`.
    pub fn new(every: Interval, dir: &Path, time: f64) -> Self {
        let next_time = match every {
            Interval::Sim(dt) => next_multiple(dt, time),
            Interval::Wall(_) => f64::INFINITY,
        };
        Schedule {
            every,
            path: dir.join(CHECKPOINT_FILE),
            next_time,
            last_wall: Instant::now(),
        }
    }

    /// The step limit before `t_out`: the next simulation-time checkpoint if earlier.
    pub fn limit(&self, t_out: f64) -> f64 {
        t_out.min(self.next_time)
    }

    /// After a step that reached `time`: whether a checkpoint is due now
    /// (and the next one scheduled).
    pub fn due(&mut self, time: f64) -> bool {
        match self.every {
            Interval::Sim(dt) => {
                if time < self.next_time {
                    return false;
                }
                self.next_time = next_multiple(dt, time);
                true
            }
            Interval::Wall(every) => {
                if self.last_wall.elapsed() < every {
                    return false;
                }
                self.last_wall = Instant::now();
                true
            }
        }
    }
}

/// Write the checkpoint of `sim` with `record` to `path`.
pub fn save(sim: &mut dyn Simulation, record: &RunRecord, path: &Path) -> Result<(), Failure> {
    file(sim, record)?.write(path).map_err(|e| Failure {
        message: format!("checkpoint not written: {e}"),
        bad_input: false,
    })
}

/// The size in bytes of the checkpoint [`save`] would write now.
pub fn size(sim: &mut dyn Simulation, record: &RunRecord) -> Result<u64, Failure> {
    Ok(file(sim, record)?.to_bytes().len() as u64)
}

fn file(sim: &mut dyn Simulation, record: &RunRecord) -> Result<CheckpointFile, Failure> {
    let host = toml::to_string(record).expect("a run record is TOML");
    Ok(sim.checkpoint(&host)?)
}

/// A run resumed from the checkpoint at `path`: its scene (overrides of
/// the original run applied, `t_end` replaced by the given one), the
/// simulation and the record.
pub fn load(
    path: &Path,
    t_end: Option<f64>,
) -> Result<(Scene, Box<dyn Simulation>, RunRecord), Failure> {
    let file = CheckpointFile::read(path)?;
    // The host text first: the scene it holds resumes the simulation.
    let record = host_record(&file, path)?;
    let mut scene = Scene::from_toml_in(&record.scene, &record.scene_dir)?;
    if let Some(n) = record.particles {
        scene.set_particle_count(n)?;
    }
    scene.set_t_end(t_end.unwrap_or(record.t_end))?;
    let (sim, _) = scene
        .resume(&file)
        .map_err(|e| e.in_checkpoint_file(path))?;
    Ok((scene, sim, record))
}

/// The record a checkpoint's host text holds: the payload opens with it.
fn host_record(file: &CheckpointFile, path: &Path) -> Result<RunRecord, Failure> {
    let bad = |reason: String| Failure {
        message: format!("checkpoint {}: {reason}", path.display()),
        bad_input: true,
    };
    let host = file.host_text().map_err(bad)?;
    toml::from_str(&host).map_err(|e| {
        bad(format!(
            "it was not written by `sphgas run` (no run record: {e})"
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn intervals_read_as_wall_clock_with_a_unit_and_simulation_time_without() {
        assert_eq!(parse_interval("0.25").unwrap(), Interval::Sim(0.25));
        assert_eq!(
            parse_interval("90s").unwrap(),
            Interval::Wall(Duration::from_secs(90))
        );
        assert_eq!(
            parse_interval("2m").unwrap(),
            Interval::Wall(Duration::from_secs(120))
        );
        assert_eq!(
            parse_interval("1.5h").unwrap(),
            Interval::Wall(Duration::from_secs(5400))
        );
        for text in ["0.25", "90s", "5400s"] {
            assert_eq!(parse_interval(text).unwrap().to_string(), text);
        }
        assert!(parse_interval("-1").unwrap_err().contains("positive"));
        assert!(parse_interval("soon").unwrap_err().contains("not a number"));
    }

    #[test]
    fn simulation_time_checkpoints_fall_on_the_multiples() {
        let mut s = Schedule::new(Interval::Sim(0.1), Path::new("."), 0.0);
        assert_eq!(s.limit(1.0), 0.1);
        assert!(!s.due(0.05));
        assert!(s.due(0.1));
        assert!((s.limit(1.0) - 0.2).abs() < 1e-15);
        // Resumed at a checkpoint's time: the next one is the next multiple.
        let s = Schedule::new(Interval::Sim(0.1), Path::new("."), 0.30000000000000004);
        assert!((s.limit(1.0) - 0.4).abs() < 1e-15);
    }
}
