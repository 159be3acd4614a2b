//! `sphgas run`: headless run with a progress bar, CSV snapshots and a summary.

use crate::Failure;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sphgas::{io, riemann_l1, Scene, StepInfo, TimestepLimiter};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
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

/// Load a scene and apply the command-line overrides.
pub fn load_scene(
    path: &Path,
    particles: Option<usize>,
    t_end: Option<f64>,
) -> Result<Scene, Failure> {
    let mut scene = Scene::from_file(path)?;
    if let Some(n) = particles {
        scene.set_particle_count(n)?;
    }
    if let Some(t) = t_end {
        scene.set_t_end(t)?;
    }
    Ok(scene)
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let scene = load_scene(&args.scene, args.particles, args.t_end)?;
    let exact = match scene.riemann_problem()? {
        Some(p) => Some(p.solve().map_err(|e| Failure {
            message: format!("exact solution: {e}"),
            bad_input: true,
        })?),
        None => None,
    };
    let mut sim = scene.build()?;
    sim.set_threads(args.threads)?;
    sim.prepare()?;
    let output = if args.no_output {
        None
    } else {
        Some(args.output.clone().unwrap_or_else(|| {
            let stem = args
                .scene
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
            PathBuf::from("out").join(stem)
        }))
    };
    if let Some(dir) = &output {
        std::fs::create_dir_all(dir).map_err(|e| Failure {
            message: format!("{}: {e}", dir.display()),
            bad_input: true,
        })?;
    }
    let write = |name: String, sim: &dyn sphgas::Simulation| -> Result<(), Failure> {
        if let Some(dir) = &output {
            io::write_csv_file(&dir.join(name), &sim.snapshot())?;
        }
        Ok(())
    };
    write("snapshot_0000.csv".into(), sim.as_ref())?;

    let bar = if args.quiet {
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
    let started = Instant::now();
    let mut particle_steps: u64 = 0;
    let mut limiters = [0u64; TimestepLimiter::ALL.len()];
    let mut last: Option<StepInfo> = None;
    for (k, &t_out) in outputs.iter().enumerate() {
        while sim.time() < t_out {
            let info = sim.step_until(t_out).map_err(|e| {
                bar.abandon();
                Failure::from(e)
            })?;
            particle_steps += info.particle_count as u64;
            limiters[info.limiter.index()] += 1;
            if info.step % 16 == 0 {
                bar.set_position((1000.0 * info.time / t_end) as u64);
                bar.set_message(format!(
                    "{:.4} / {t_end}  step {}  dt {:.3e}",
                    info.time, info.step, info.dt
                ));
            }
            last = Some(info);
        }
        if k + 1 < outputs.len() {
            write(format!("snapshot_{:04}.csv", k + 1), sim.as_ref())?;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    write("final.csv".into(), sim.as_ref())?;

    let totals = sim.totals();
    println!(
        "scene            {}",
        scene.name.as_deref().unwrap_or("(unnamed)")
    );
    println!(
        "particles        {} gas + {} wall, {}D, threads {}",
        sim.gas_count(),
        sim.wall_count(),
        sim.dimension(),
        if args.threads == 0 {
            "all".to_string()
        } else {
            args.threads.to_string()
        }
    );
    println!("t                {}", sim.time());
    let by: Vec<String> = TimestepLimiter::ALL
        .iter()
        .filter(|l| limiters[l.index()] > 0 || **l != TimestepLimiter::Wall)
        .map(|l| format!("{} {}", l.name(), limiters[l.index()]))
        .collect();
    println!(
        "steps            {} (dt limited by {})",
        sim.steps(),
        by.join(", ")
    );
    if let Some(info) = last {
        println!("last dt          {:.4e}", info.dt);
    }
    println!("wall seconds     {wall:.3}");
    println!(
        "particle-steps/s {:.4e}",
        particle_steps as f64 / wall.max(1e-9)
    );
    println!(
        "totals           mass {:.12}  energy {:.12}  momentum_x {:.3e}",
        totals.mass,
        totals.energy(),
        totals.momentum[0]
    );
    if let Some(dir) = &output {
        println!("snapshots        {}", dir.display());
    }
    if let Some(exact) = exact {
        let e = riemann_l1(&sim.snapshot(), &exact);
        println!(
            "L1 errors        rho {:.5}  p {:.5}  v {:.5}  (mean over {} gas particles with x in [-0.4, 0.4])",
            e.density, e.pressure, e.velocity, e.count
        );
    }
    Ok(())
}
