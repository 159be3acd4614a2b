//! `sphgas run`: headless run with a progress bar, CSV snapshots and the
//! summary (also what `sphgas watch` does without a terminal).

use super::summary::{write_summary, write_timings};
use super::RunOptions;
use crate::failure::Failure;
use crate::metrics::disk::DiskReference;
use crate::metrics::{riemann, RunStats};
use crate::scene::{build_sim, SceneSource};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sphgas::{io, Simulation};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    #[command(flatten)]
    pub options: RunOptions,
    /// Print where the time went: seconds per stage of the step (cell
    /// list, pair lists, density and h, rates, boundaries, other) and the
    /// work counted (force evaluations, Newton iterations on h).
    #[arg(long)]
    pub timings: bool,
}

/// Create the output directory if it is missing.
fn create_output_dir(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| Failure {
        message: format!("{}: {e}", dir.display()),
        bad_input: true,
    })
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    run_source(
        &SceneSource::File(args.scene.clone()),
        &args.options,
        args.timings,
    )
}

/// Run a scene headless to its t_end.
pub fn run_source(
    source: &SceneSource,
    options: &RunOptions,
    timings: bool,
) -> Result<(), Failure> {
    let scene = source.load(options.particles, options.t_end)?;
    let exact = riemann::exact_solution(&scene)?;
    let mut sim = build_sim(&scene, options.threads)?;
    let output = options.output_dir(source);
    if let Some(dir) = &output {
        create_output_dir(dir)?;
    }
    let write = |name: String, sim: &dyn Simulation| -> Result<(), Failure> {
        if let Some(dir) = &output {
            io::write_csv_file(&dir.join(name), &sim.snapshot())?;
        }
        Ok(())
    };
    write("snapshot_0000.csv".into(), sim.as_ref())?;

    let bar = if options.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr_with_hz(5));
        bar.set_style(
            ProgressStyle::with_template("{bar:40} t = {msg} [{elapsed_precise} < {eta_precise}]")
                .expect("valid template"),
        );
        bar
    };
    let t_end = scene.t_end;
    let mut outputs: Vec<f64> = scene
        .output_times
        .iter()
        .copied()
        .filter(|&t| t < t_end)
        .collect();
    outputs.push(t_end);
    let mut stats = RunStats {
        disk_start: DiskReference::of(&scene).map(|d| d.totals(&sim.snapshot())),
        ..RunStats::default()
    };
    let started = Instant::now();
    for (k, &t_out) in outputs.iter().enumerate() {
        while sim.time() < t_out {
            let info = sim.step_until(t_out).map_err(|e| {
                bar.abandon();
                Failure::from(e)
            })?;
            stats.record(&info);
            if info.step % 16 == 0 {
                bar.set_position((1000.0 * info.time / t_end) as u64);
                bar.set_message(format!(
                    "{:.4} / {t_end}  step {}  dt {:.3e}",
                    info.time, info.step, info.dt
                ));
            }
        }
        if k + 1 < outputs.len() {
            write(format!("snapshot_{:04}.csv", k + 1), sim.as_ref())?;
        }
    }
    stats.wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    write("final.csv".into(), sim.as_ref())?;

    let out = &mut std::io::stdout().lock();
    write_summary(
        out,
        &scene,
        sim.as_ref(),
        options.threads,
        &stats,
        output.as_deref(),
        exact.as_ref(),
    )
    .and_then(|()| {
        if timings {
            write_timings(out, &sim.timings(), sim.steps())
        } else {
            Ok(())
        }
    })
    .map_err(|e| Failure {
        message: format!("stdout: {e}"),
        bad_input: false,
    })
}
