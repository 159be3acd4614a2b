//! `sphgas measure`: the scene's error measures of a snapshot file, ours or
//! another code's, by the code `bench` measures every run with
//! ([`crate::metrics::measures`]), so that a peer's output can be checked
//! by hand; a folder of a run's states for the measures that read its
//! history.

use super::summary::write_l1;
use crate::failure::Failure;
use crate::metrics::measures::{
    foreign_history, foreign_run, history_layout, read_snapshot, SceneReference,
};
use crate::scene::SceneSource;
use clap::Args;
use std::io::Write;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct MeasureArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    /// The state to measure: a CSV file with our snapshots' columns
    /// (id,x[,y[,z]],vx[,vy[,vz]],rho,p,e,m,h; positions, m, rho and e or p
    /// are enough); or a folder of such files at t = 0, the scene's output
    /// times and t_end, named as `run --output` names them
    /// (snapshot_0000.csv, snapshot_0001.csv, …, final.csv), for a scene
    /// whose measures read the run's history (Kelvin–Helmholtz's growth).
    pub snapshot: PathBuf,
    /// The particle count the run was rescaled to (as `run --particles`):
    /// the initial state that drifts are measured from.
    #[arg(long, value_name = "N")]
    pub particles: Option<usize>,
    /// The snapshot's time, as `run --t-end`; default: the scene's t_end.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
}

pub fn measure(args: &MeasureArgs) -> Result<(), Failure> {
    let source = SceneSource::File(args.scene.clone());
    let scene = source.load(args.particles, args.t_end)?;
    let reference = SceneReference::of(&scene, &source.stem())?;
    let folder = args.snapshot.is_dir();
    let run = if folder {
        foreign_history(&scene, &args.snapshot)?
    } else if reference.needs_history(&scene) {
        return Err(Failure {
            message: format!(
                "the measures of {} read the states at the scene's output times; one snapshot \
                 cannot give them: give the folder of the run's states ({})",
                source.stem(),
                history_layout(&scene)
            ),
            bad_input: true,
        });
    } else {
        foreign_run(
            &scene,
            read_snapshot(&scene, &args.snapshot, scene.t_end)?,
            0,
            0,
        )?
    };
    let count = run.last_snapshot().len();
    let measures = reference.measure(&run)?;
    let out = &mut std::io::stdout().lock();
    (|| -> std::io::Result<()> {
        writeln!(
            out,
            "scene            {}",
            scene.name.as_deref().unwrap_or("(unnamed)")
        )?;
        if folder {
            writeln!(
                out,
                "states           {}: {} from t = 0 to {}, {count} gas particles at the end",
                args.snapshot.display(),
                run.snapshots.len(),
                scene.t_end
            )?;
        } else {
            writeln!(
                out,
                "snapshot         {}: {count} gas particles at t = {}",
                args.snapshot.display(),
                scene.t_end
            )?;
        }
        if let (Some(e), Some(exact)) = (&measures.l1, &reference.riemann) {
            write_l1(out, e, exact)?;
        }
        if measures.values.is_empty() {
            writeln!(out, "measures         none: the scene has no reference")?;
        }
        for (name, value) in &measures.values {
            writeln!(out, "{:<16} {value}", name)?;
        }
        Ok(())
    })()
    .map_err(|e| Failure {
        message: format!("stdout: {e}"),
        bad_input: false,
    })
}
