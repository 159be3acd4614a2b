//! `sphgas run`: headless run with a progress bar, CSV snapshots and a summary.
//! The options and the summary are shared with `sphgas watch`.

use crate::metrics::disk::DiskInfo;
use crate::metrics::{relative_change, riemann, RunStats};
use crate::failure::Failure;
use crate::scene::{build_sim, SceneSource};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sphgas::exact::RiemannSolution;
use sphgas::{io, Scene, Simulation, TimestepLimiter};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    #[command(flatten)]
    pub options: RunOptions,
}

/// The options `run` and `watch` share.
#[derive(Args, Debug, Clone, Default)]
pub struct RunOptions {
    /// Rescale the lattice so the run has about N gas particles.
    #[arg(long, value_name = "N")]
    pub particles: Option<usize>,
    /// Stop at this time instead of the scene's t_end.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Directory for snapshot_NNNN.csv and final.csv (created if missing);
    /// default: out/<scene file name without .toml>.
    #[arg(long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Write no files.
    #[arg(long, conflicts_with = "output")]
    pub no_output: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl RunOptions {
    /// The output directory, or `None` with `--no-output`.
    pub fn output_dir(&self, source: &SceneSource) -> Option<PathBuf> {
        if self.no_output {
            None
        } else {
            Some(
                self.output
                    .clone()
                    .unwrap_or_else(|| PathBuf::from("out").join(source.stem())),
            )
        }
    }
}

/// Create the output directory if it is missing.
pub fn create_output_dir(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| Failure {
        message: format!("{}: {e}", dir.display()),
        bad_input: true,
    })
}

/// The summary both commands print at the end.
pub fn write_summary(
    out: &mut dyn Write,
    scene: &Scene,
    sim: &dyn Simulation,
    threads: usize,
    stats: &RunStats,
    output: Option<&Path>,
    exact: Option<&RiemannSolution>,
) -> std::io::Result<()> {
    let totals = sim.totals();
    writeln!(
        out,
        "scene            {}",
        scene.name.as_deref().unwrap_or("(unnamed)")
    )?;
    writeln!(
        out,
        "particles        {} gas + {} wall, {}D, threads {}",
        sim.gas_count(),
        sim.wall_count(),
        sim.dimension(),
        if threads == 0 {
            "all".to_string()
        } else {
            threads.to_string()
        }
    )?;
    writeln!(out, "t                {}", sim.time())?;
    // The wall criterion is listed only when it limited a step.
    let by: Vec<String> = TimestepLimiter::ALL
        .iter()
        .filter(|l| stats.limiters[l.index()] > 0 || **l != TimestepLimiter::Wall)
        .map(|l| format!("{} {}", l.name(), stats.limiters[l.index()]))
        .collect();
    writeln!(
        out,
        "steps            {} (dt limited by {})",
        sim.steps(),
        by.join(", ")
    )?;
    if let Some(info) = stats.last {
        writeln!(out, "last dt          {:.4e}", info.dt)?;
    }
    writeln!(out, "wall seconds     {:.3}", stats.wall)?;
    writeln!(out, "steps/s          {:.2}", stats.steps_per_second())?;
    writeln!(
        out,
        "particle-steps/s {:.4e}",
        stats.particle_steps_per_second()
    )?;
    writeln!(
        out,
        "totals           mass {:.12}  energy {:.12}  momentum_x {:.3e}",
        totals.mass,
        totals.energy(),
        totals.momentum[0]
    )?;
    if let Some(disk) = DiskInfo::of(scene) {
        let now = disk.totals(&sim.snapshot());
        let drift = stats.disk_start.map_or(String::new(), |start| {
            format!(
                " (drift {:.3e} since t = 0)",
                relative_change(start.angular_momentum, now.angular_momentum)
            )
        });
        writeln!(
            out,
            "disk             L_z {:.9}{drift}  M(<R_max) {:.4} of the disk",
            now.angular_momentum,
            disk.mass_fraction(&now)
        )?;
    }
    if let Some(dir) = output {
        writeln!(out, "snapshots        {}", dir.display())?;
    }
    if let Some(exact) = exact {
        let e = riemann::l1(&sim.snapshot(), exact);
        writeln!(
            out,
            "L1 errors        rho {:.5}  p {:.5}  v {:.5}  (mean over {} gas particles with x in [-0.4, 0.4])",
            e.density, e.pressure, e.velocity, e.count
        )?;
    }
    Ok(())
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    run_source(&SceneSource::File(args.scene.clone()), &args.options)
}

/// Run a scene headless to its t_end.
pub fn run_source(source: &SceneSource, options: &RunOptions) -> Result<(), Failure> {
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
        disk_start: DiskInfo::of(&scene).map(|d| d.totals(&sim.snapshot())),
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

    write_summary(
        &mut std::io::stdout().lock(),
        &scene,
        sim.as_ref(),
        options.threads,
        &stats,
        output.as_deref(),
        exact.as_ref(),
    )
    .map_err(|e| Failure {
        message: format!("stdout: {e}"),
        bad_input: false,
    })
}
