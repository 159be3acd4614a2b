//! `sphgas-mpi`: sphgas across MPI ranks (issue 15). `run` steps a scene
//! with its gas split across the ranks it runs on ([`MpiPartition`]) and
//! writes the snapshots `sphgas run` writes, gathered on rank 0;
//! `halo-check` checks the halo exchange against the decomposition's own
//! halo. Errors are reported once (by the rank that failed, the lowest if
//! several did) and every rank exits with the same code: 2 for bad input,
//! 1 for a failed run or check.
//!
//! `mpirun -np 2 sphgas-mpi run examples/scenes/sod_seed_2d.toml --output out/strip`

use clap::{Parser, Subcommand};
use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use sphgas::decomposition::{Decomposition, RankBox};
use sphgas::search::Geometry;
use sphgas::Scene;
use sphgas::Sim;
use sphgas_mpi::checkpoint::{self, next_multiple, parse_interval, Interval, RunRecord};
use sphgas_mpi::partition::MpiPartition;
use sphgas_mpi::{exchange_halos, gather_snapshot, sum_totals, summation_density, HaloParticle};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// The largest relative difference allowed between a rank's summation
/// density and one process's: the sums' order differs, nothing else.
const DENSITY_AGREEMENT: f64 = 1e-12;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "sphgas-mpi", version, about = "sphgas across MPI ranks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene with its gas split across the ranks (orthogonal
    /// recursive bisection of the initial gas by count): the snapshots of
    /// `sphgas run` (snapshot_0000.csv, one per output time, final.csv),
    /// gathered and written by rank 0, and one summary line.
    Run {
        /// Scene file (TOML); none with --restart.
        #[arg(required_unless_present = "restart")]
        scene: Option<PathBuf>,
        /// Rescale the scene to about N gas particles (as `sphgas run --particles`).
        #[arg(long, value_name = "N", conflicts_with = "restart")]
        particles: Option<usize>,
        /// Folder for the snapshots (none written without it).
        #[arg(long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Worker threads per rank.
        #[arg(long)]
        threads: Option<usize>,
        /// Stop at this time instead of the scene's t_end.
        #[arg(long, value_name = "T")]
        t_end: Option<f64>,
        /// One process without a partition (the reference a distributed
        /// run is compared with); only on one rank.
        #[arg(long)]
        serial: bool,
        /// Bisect the gas again when the largest rank's own gas exceeds
        /// LIMIT times the mean (`off`: keep the first regions).
        #[arg(
            long,
            value_name = "LIMIT",
            default_value = "1.1",
            conflicts_with = "restart"
        )]
        rebalance: String,
        /// Write every rank's part (checkpoint.rank-R-of-K.ckpt) every
        /// INTERVAL and at the end: with a unit (90s, 10m, 2h) wall-clock
        /// time between steps, a bare number simulation time (the steps
        /// land on its multiples).
        #[arg(long, value_name = "INTERVAL")]
        checkpoint_every: Option<String>,
        /// Where the checkpoint files go (default: the output folder).
        #[arg(long, value_name = "DIR")]
        checkpoint_dir: Option<PathBuf>,
        /// Resume the run whose part files are in DIR (or DIR is one of
        /// them), on as many ranks as wrote them.
        #[arg(long, value_name = "DIR")]
        restart: Option<PathBuf>,
    },
    /// Split the scene's gas across the ranks (orthogonal recursive
    /// bisection), exchange the halos over MPI and check each rank received
    /// exactly its halo, bit for bit, and that the summation density of its
    /// particles from them is one process's to round-off.
    HaloCheck {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Rescale the scene to about N gas particles (as `sphgas run --particles`).
        #[arg(long, value_name = "N")]
        particles: Option<usize>,
    },
}

/// The signals that stop a run after its current step, with a checkpoint.
const STOP_SIGNALS: [i32; 3] = [
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGHUP,
];

/// The last stop signal this rank received (0: none).
static STOP: std::sync::OnceLock<Arc<AtomicUsize>> = std::sync::OnceLock::new();

/// Catch the stop signals: the first is noted for the step loop, a second
/// one while it is handled ends the process at once (code 128 + signal).
fn catch_stop_signals() -> std::io::Result<()> {
    let received = Arc::new(AtomicUsize::new(0));
    let once = Arc::new(AtomicBool::new(false));
    for sig in STOP_SIGNALS {
        signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, once.clone())?;
        signal_hook::flag::register(sig, once.clone())?;
        signal_hook::flag::register_usize(sig, received.clone(), sig as usize)?;
    }
    let _ = STOP.set(received);
    Ok(())
}

fn stop_signal() -> usize {
    STOP.get().map_or(0, |s| s.load(Ordering::SeqCst))
}

/// The failure of a run stopped by `signal` after a step: every rank's part
/// saved when `saved` (in the run's checkpoint folder), the state as
/// `interrupted.csv` in the output folder; the code is 128 + the signal.
fn interrupted<const D: usize>(
    comm: &SimpleCommunicator,
    sim: &Sim<D>,
    plan: &Plan,
    signal: i32,
    saved: bool,
) -> Failure {
    let name = match signal {
        signal_hook::consts::SIGTERM => "SIGTERM",
        signal_hook::consts::SIGINT => "SIGINT",
        signal_hook::consts::SIGHUP => "SIGHUP",
        _ => "a signal",
    };
    let dir = &plan.record.checkpoint_dir;
    let resume = if saved {
        format!(
            "every rank's part is in {}: resume with `mpirun -np {} sphgas-mpi run --restart {}`",
            dir.display(),
            comm.size(),
            dir.display()
        )
    } else {
        "no checkpoint written (a --serial run, or neither --checkpoint-dir nor --output)".into()
    };
    Failure {
        message: format!(
            "stopped by {name} at t = {} after step {}; {resume}",
            sim.time(),
            sim.steps()
        ),
        code: (128 + signal).min(255) as u8,
        elsewhere: false,
    }
}

/// A failed command: its message and exit code, and whether the failure
/// was another rank's (reported there).
#[derive(Clone)]
struct Failure {
    message: String,
    code: u8,
    elsewhere: bool,
}

impl From<sphgas::Error> for Failure {
    fn from(e: sphgas::Error) -> Self {
        Failure {
            code: if e.is_bad_input() { 2 } else { 1 },
            elsewhere: matches!(e, sphgas::Error::Part { .. }),
            message: e.to_string(),
        }
    }
}

impl Failure {
    fn bad_input(message: String) -> Self {
        Failure {
            message,
            code: 2,
            elsewhere: false,
        }
    }
}

fn main() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("sphgas-mpi: error: MPI could not be initialised");
        return ExitCode::from(1);
    };
    let world = universe.world();
    if let Err(e) = catch_stop_signals() {
        eprintln!("sphgas-mpi: error: cannot catch signals: {e}");
        return ExitCode::from(1);
    }
    let result = match Cli::try_parse() {
        Ok(cli) => match cli.command {
            Command::HaloCheck { scene, particles } => halo_check(&world, &scene, particles),
            Command::Run {
                scene,
                particles,
                output,
                threads,
                t_end,
                serial,
                rebalance,
                checkpoint_every,
                checkpoint_dir,
                restart,
            } => run(
                &world,
                &RunArgs {
                    scene,
                    particles,
                    output,
                    threads,
                    t_end,
                    serial,
                    rebalance,
                    checkpoint_every,
                    checkpoint_dir,
                    restart,
                },
            ),
        },
        Err(e) => {
            if world.rank() == 0 {
                let _ = e.print();
            }
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let code = agree(&world, result.as_ref().err());
    ExitCode::from(code)
}

/// Every rank's outcome made one: the largest exit code of all ranks, the
/// message printed once, by the lowest rank that failed of its own (a
/// rank stopped by another's failure does not repeat it).
fn agree<C: Communicator>(comm: &C, failure: Option<&Failure>) -> u8 {
    let mine = failure.map_or(0i32, |f| f.code as i32);
    let mut code = 0i32;
    comm.all_reduce_into(&mine, &mut code, SystemOperation::max());
    let failed_at = match failure {
        Some(f) if !f.elsewhere => comm.rank(),
        Some(_) => comm.size() + comm.rank(),
        None => 2 * comm.size(),
    };
    let mut first = 0i32;
    comm.all_reduce_into(&failed_at, &mut first, SystemOperation::min());
    if let Some(f) = failure {
        if first % comm.size() == comm.rank() && first < 2 * comm.size() {
            eprintln!("sphgas-mpi: error: {}", f.message);
        }
    }
    code as u8
}

struct RunArgs {
    scene: Option<PathBuf>,
    particles: Option<usize>,
    output: Option<PathBuf>,
    threads: Option<usize>,
    t_end: Option<f64>,
    serial: bool,
    rebalance: String,
    checkpoint_every: Option<String>,
    checkpoint_dir: Option<PathBuf>,
    restart: Option<PathBuf>,
}

/// What a run does besides stepping, from its options (or, on a restart,
/// from the run record and the options that override it).
struct Plan {
    scene: Scene,
    record: RunRecord,
    every: Option<Interval>,
    rebalance: Option<f64>,
}

fn run(comm: &SimpleCommunicator, args: &RunArgs) -> Result<(), Failure> {
    if args.serial && comm.size() > 1 {
        return Err(Failure::bad_input(format!(
            "--serial runs on one rank, not {}",
            comm.size()
        )));
    }
    if args.serial && (args.checkpoint_every.is_some() || args.restart.is_some()) {
        return Err(Failure::bad_input(
            "--serial is the one-process reference: it writes no checkpoints and resumes none"
                .into(),
        ));
    }
    if let Some(t) = args.t_end {
        if !(t.is_finite() && t > 0.0) {
            return Err(Failure::bad_input(format!("--t-end {t}: must be positive")));
        }
    }
    if let Some(dir) = &args.restart {
        return restart(comm, args, &checkpoint::restart_dir(dir));
    }
    let path = args
        .scene
        .as_ref()
        .expect("clap requires a scene without --restart");
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))?;
    let scene_dir = path
        .parent()
        .unwrap_or(std::path::Path::new(""))
        .to_path_buf();
    let mut scene = Scene::from_toml_in(&text, &scene_dir)?;
    if let Some(n) = args.particles {
        scene.set_particle_count(n)?;
    }
    if let Some(t) = args.t_end {
        scene.set_t_end(t)?;
    }
    let rebalance = match args.rebalance.as_str() {
        "off" => None,
        limit => Some(
            limit
                .parse::<f64>()
                .ok()
                .filter(|l| l.is_finite() && *l > 1.0)
                .ok_or_else(|| {
                    Failure::bad_input(format!(
                        "--rebalance {limit}: a limit above 1 on the largest rank's gas over \
                         the mean, or `off`"
                    ))
                })?,
        ),
    };
    let every = interval(&args.checkpoint_every)?;
    let checkpoint_dir = args.checkpoint_dir.clone().or(args.output.clone());
    if every.is_some() && checkpoint_dir.is_none() {
        return Err(Failure::bad_input(
            "--checkpoint-every needs --checkpoint-dir or --output".into(),
        ));
    }
    // The record keeps the scene's text as written and the rescaling.
    let record = RunRecord {
        ranks: comm.size() as usize,
        scene_text: text,
        scene_dir: std::fs::canonicalize(&scene_dir).unwrap_or(scene_dir),
        particles: args.particles,
        t_end: scene.t_end,
        output: args.output.clone(),
        checkpoint_every: args.checkpoint_every.clone(),
        checkpoint_dir: checkpoint_dir.unwrap_or_default(),
        threads: args.threads.unwrap_or(1),
    };
    let plan = Plan {
        scene,
        record,
        every,
        rebalance,
    };
    match plan.scene.dimension {
        1 => start::<1>(comm, plan, args.serial),
        2 => start::<2>(comm, plan, args.serial),
        3 => start::<3>(comm, plan, args.serial),
        d => Err(Failure::bad_input(format!("dimension {d}"))),
    }
}

fn interval(text: &Option<String>) -> Result<Option<Interval>, Failure> {
    text.as_deref()
        .map(parse_interval)
        .transpose()
        .map_err(|e| Failure::bad_input(format!("--checkpoint-every {e}")))
}

/// Every rank's result of a local action (writing a file on rank 0) made
/// one, so that no rank steps on into a collective call that another has
/// left: `Err` on every rank if any failed.
fn together<C: Communicator>(comm: &C, result: Result<(), Failure>) -> Result<(), Failure> {
    let mine = result.as_ref().err().map_or(0i32, |f| f.code as i32);
    let mut code = 0i32;
    comm.all_reduce_into(&mine, &mut code, SystemOperation::max());
    match result {
        Err(f) => Err(f),
        Ok(()) if code != 0 => Err(Failure {
            message: "another rank failed".into(),
            code: code as u8,
            elsewhere: true,
        }),
        Ok(()) => Ok(()),
    }
}

/// A new run: every rank builds its own part of the scene (the gas in its
/// region of the bisection of the whole gas by count), or with `serial`
/// the whole scene.
fn start<const D: usize>(
    comm: &SimpleCommunicator,
    plan: Plan,
    serial: bool,
) -> Result<(), Failure> {
    let mut stats = None;
    let mut sim = if serial {
        plan.scene.build_sim::<D>()?
    } else {
        let (rank, size) = (comm.rank() as usize, comm.size() as usize);
        let (mut sim, split) = plan.scene.build_part::<D>(rank, size)?;
        let part = MpiPartition::for_part(comm, &sim, split)?.with_rebalance(plan.rebalance)?;
        stats = Some(part.stats());
        sim.set_partition(Box::new(part))?;
        sim
    };
    sim.set_threads(plan.record.threads)?;
    let clock = Instant::now();
    sim.prepare()?;
    steps(comm, sim, &plan, stats, serial, clock, true)
}

/// A resumed run: every rank reads its part file.
fn restart(
    comm: &SimpleCommunicator,
    args: &RunArgs,
    dir: &std::path::Path,
) -> Result<(), Failure> {
    let (rank, size) = (comm.rank() as usize, comm.size() as usize);
    let path = checkpoint::part_file(dir, rank, size);
    let read = || -> Result<sphgas::io::checkpoint::CheckpointFile, Failure> {
        if !path.exists() {
            let found = checkpoint::ranks_in(dir);
            return Err(Failure::bad_input(match found.as_slice() {
                [] => format!("{}: no checkpoint of sphgas-mpi run there", dir.display()),
                _ => format!(
                    "{}: the checkpoint was written on {} rank(s), this run has {size}: \
                     restart it with mpirun -np {}",
                    dir.display(),
                    found
                        .iter()
                        .map(|k| k.to_string())
                        .collect::<Vec<_>>()
                        .join(" or "),
                    found[0]
                ),
            }));
        }
        Ok(sphgas::io::checkpoint::CheckpointFile::read(&path)?)
    };
    // No rank goes on to a collective call before every rank has its file.
    let file = read();
    together(comm, file.as_ref().map(|_| ()).map_err(Failure::clone))?;
    let file = file?;
    let record = RunRecord::from_text(&file.host_text().map_err(|reason| {
        Failure::from(sphgas::Error::Checkpoint {
            file: path.display().to_string(),
            reason,
        })
    })?)
    .map_err(|e| Failure::from(e.in_checkpoint_file(&path)))?;
    let mut scene = Scene::from_toml_in(&record.scene_text, &record.scene_dir)?;
    if let Some(n) = record.particles {
        scene.set_particle_count(n)?;
    }
    let mut record = record;
    if let Some(t) = args.t_end {
        record.t_end = t;
    }
    scene.set_t_end(record.t_end)?;
    if let Some(o) = &args.output {
        record.output = Some(o.clone());
    }
    if let Some(e) = &args.checkpoint_every {
        record.checkpoint_every = Some(e.clone());
    }
    if let Some(d) = &args.checkpoint_dir {
        record.checkpoint_dir = d.clone();
    }
    if let Some(t) = args.threads {
        record.threads = t;
    }
    let every = interval(&record.checkpoint_every)?;
    let plan = Plan {
        scene,
        record,
        every,
        rebalance: None,
    };
    match file.dimension {
        1 => resume::<1>(comm, plan, &file, &path),
        2 => resume::<2>(comm, plan, &file, &path),
        _ => resume::<3>(comm, plan, &file, &path),
    }
}

fn resume<const D: usize>(
    comm: &SimpleCommunicator,
    plan: Plan,
    file: &sphgas::io::checkpoint::CheckpointFile,
    path: &std::path::Path,
) -> Result<(), Failure> {
    let external = plan
        .scene
        .potential::<D>()?
        .map(|p| Box::new(p) as Box<dyn sphgas::ExternalAcceleration<D>>);
    let mut stats = None;
    // The partition's communicator now, while every rank is here: what
    // follows until `together` is local, so a rank that fails cannot leave
    // the others in a collective call.
    let own = comm.duplicate();
    let resumed = Sim::<D>::from_part_checkpoint(file, external, |sim, bytes| {
        let part = MpiPartition::resume(own, sim, bytes)?;
        stats = Some(part.stats());
        Ok(Box::new(part))
    })
    .map_err(|e| e.in_checkpoint_file(path));
    together(
        comm,
        resumed
            .as_ref()
            .map(|_| ())
            .map_err(|e| Failure::from(e.clone())),
    )?;
    let mut sim = resumed?.sim;
    sim.set_threads(plan.record.threads)?;
    // Every rank's file must be of the same moment of the same run.
    let mine = [sim.time(), sim.steps() as f64];
    let (mut low, mut high) = ([0.0f64; 2], [0.0f64; 2]);
    comm.all_reduce_into(&mine[..], &mut low[..], SystemOperation::min());
    comm.all_reduce_into(&mine[..], &mut high[..], SystemOperation::max());
    if low != high {
        return Err(Failure::bad_input(format!(
            "the ranks' checkpoint files are of different moments (t = {} to {}, steps {} to \
             {}): a run stopped while it wrote them",
            low[0], high[0], low[1], high[1]
        )));
    }
    steps(comm, sim, &plan, stats, false, Instant::now(), false)
}

/// Step to the end: snapshots at the output times (gathered, written by
/// rank 0), checkpoints when due and at the end, the summary.
fn steps<const D: usize>(
    comm: &SimpleCommunicator,
    mut sim: Sim<D>,
    plan: &Plan,
    stats: Option<std::sync::Arc<std::sync::Mutex<sphgas_mpi::partition::ExchangeStats>>>,
    serial: bool,
    clock: Instant,
    fresh: bool,
) -> Result<(), Failure> {
    let scene = &plan.scene;
    let provenance = sphgas::io::Provenance {
        scene: scene.name.clone().unwrap_or_default(),
        scheme: sim.scheme().to_toml(),
        revision: format!("sphgas-mpi {}", env!("CARGO_PKG_VERSION")),
    };
    let info = sphgas::Simulation::snapshot_info(&sim, provenance);
    let output = plan.record.output.clone();
    let write = |sim: &Sim<D>, name: &str| -> Result<(), Failure> {
        let snapshot = gather_snapshot(comm, 0, &sim.snapshot());
        let written = match (&output, snapshot) {
            (Some(dir), Some(s)) => std::fs::create_dir_all(dir)
                .map_err(|e| sphgas::Error::Io(format!("{}: {e}", dir.display())))
                .and_then(|()| {
                    sphgas::io::write_snapshot_file(
                        &dir.join(format!("{name}.csv")),
                        sphgas::io::Format::Csv,
                        &s,
                        &info,
                    )
                })
                .map_err(Failure::from),
            _ => Ok(()),
        };
        together(comm, written)
    };
    let host = plan.record.to_text();
    let (rank, size) = (comm.rank() as usize, comm.size() as usize);
    let save = |sim: &mut Sim<D>| -> Result<(), Failure> {
        let dir = &plan.record.checkpoint_dir;
        let saved = std::fs::create_dir_all(dir)
            .map_err(|e| sphgas::Error::Io(format!("{}: {e}", dir.display())))
            .and_then(|()| sim.part_checkpoint(&host))
            .and_then(|file| file.write(&checkpoint::part_file(dir, rank, size)))
            .map_err(Failure::from);
        together(comm, saved)
    };
    if fresh {
        write(&sim, "snapshot_0000")?;
    }
    let outputs: Vec<(usize, f64)> = scene
        .output_times
        .iter()
        .copied()
        .enumerate()
        .filter(|&(_, t)| t > sim.time())
        .collect();
    let mut next_output = outputs.iter().peekable();
    let mut last_saved = Instant::now();
    let mut last = None;
    while sim.time() < scene.t_end {
        let output_at = next_output.peek().map(|&&(_, t)| t);
        let checkpoint_at = match plan.every {
            Some(Interval::Sim(dt)) => Some(next_multiple(dt, sim.time())),
            _ => None,
        };
        let stop = [output_at, checkpoint_at, Some(scene.t_end)]
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min);
        while sim.time() < stop {
            last = Some(sim.step_until(stop)?);
            // One decision for all ranks after every step (the clocks
            // differ, and a signal may reach one rank only): a wall-clock
            // checkpoint due, and the largest stop signal received.
            let due = match plan.every {
                Some(Interval::Wall(every)) => last_saved.elapsed() >= every,
                _ => false,
            };
            let mine = [due as i32, stop_signal() as i32];
            let mut all = [0i32; 2];
            comm.all_reduce_into(&mine[..], &mut all[..], SystemOperation::max());
            if all[1] != 0 {
                let checkpoint = !serial && !plan.record.checkpoint_dir.as_os_str().is_empty();
                if checkpoint {
                    save(&mut sim)?;
                }
                write(&sim, "interrupted")?;
                return Err(interrupted(comm, &sim, plan, all[1], checkpoint));
            }
            if all[0] != 0 && sim.time() < scene.t_end {
                save(&mut sim)?;
                last_saved = Instant::now();
            }
        }
        if let Some(&&(k, t)) = next_output.peek() {
            if sim.time() >= t {
                write(&sim, &format!("snapshot_{:04}", k + 1))?;
                next_output.next();
            }
        }
        if checkpoint_at == Some(stop) && sim.time() < scene.t_end {
            save(&mut sim)?;
        }
    }
    write(&sim, "final")?;
    if plan.every.is_some() {
        save(&mut sim)?;
    }
    summary(comm, &sim, stats, serial, clock, last)
}

fn summary<const D: usize>(
    comm: &SimpleCommunicator,
    sim: &Sim<D>,
    stats: Option<std::sync::Arc<std::sync::Mutex<sphgas_mpi::partition::ExchangeStats>>>,
    serial: bool,
    clock: Instant,
    last: Option<sphgas::StepInfo>,
) -> Result<(), Failure> {
    let totals = sum_totals(comm, &sim.totals());
    let exchanged = stats
        .and_then(|s| s.lock().ok().map(|s| *s))
        .unwrap_or_default();
    // The largest rank's copies per exchange and exchange seconds, the
    // migrations summed.
    let per_exchange = exchanged.copies as f64 / exchanged.exchanges.max(1) as f64;
    let mut largest = [0.0f64; 2];
    comm.all_reduce_into(
        &[per_exchange, exchanged.seconds][..],
        &mut largest[..],
        SystemOperation::max(),
    );
    let mut migrated = 0u64;
    comm.all_reduce_into(&exchanged.migrated, &mut migrated, SystemOperation::sum());
    // The gas this rank owns (all of it on one process).
    let own = sim.gas_count() as u64;
    let (mut gas, mut own_max) = (0u64, 0u64);
    comm.all_reduce_into(&own, &mut gas, SystemOperation::sum());
    comm.all_reduce_into(&own, &mut own_max, SystemOperation::max());
    if comm.rank() == 0 {
        let steps = last.map_or(sim.steps(), |i| i.step);
        println!(
            "{gas} gas particles in {D}D on {} rank(s){}: t = {} after {steps} steps in {:.3} s; \
             mass {:.15e}, energy {:.15e}",
            comm.size(),
            if serial { " (serial)" } else { "" },
            sim.time(),
            clock.elapsed().as_secs_f64(),
            totals.mass,
            totals.energy(),
        );
        if !serial {
            let mean = gas as f64 / comm.size() as f64;
            println!(
                "exchanges: {} (depth {} bands), at most {:.0} copies a rank an exchange, \
                 {migrated} particles migrated, at most {:.3} s in exchanges and reductions; \
                 {} rebalance(s), imbalance (largest rank's gas over the mean) {:.3} at the \
                 end, at most {:.3}",
                exchanged.exchanges,
                sim.halo_depth(),
                largest[0],
                largest[1],
                exchanged.rebalances,
                if mean > 0.0 {
                    own_max as f64 / mean
                } else {
                    1.0
                },
                exchanged.imbalance_max,
            );
        }
    }
    Ok(())
}

fn halo_check<C: Communicator>(
    comm: &C,
    path: &std::path::Path,
    particles: Option<usize>,
) -> Result<(), Failure> {
    let mut scene = Scene::from_file(path)?;
    if let Some(n) = particles {
        scene.set_particle_count(n)?;
    }
    match scene.dimension {
        1 => check::<C, 1>(comm, &scene),
        2 => check::<C, 2>(comm, &scene),
        3 => check::<C, 3>(comm, &scene),
        d => Err(Failure {
            message: format!("dimension {d}"),
            code: 2,
            elsewhere: false,
        }),
    }
}

fn check<C: Communicator, const D: usize>(comm: &C, scene: &Scene) -> Result<(), Failure> {
    let (me, size) = (comm.rank() as usize, comm.size() as usize);
    // Every rank builds the same initial state (the scene is deterministic)
    // and the same decomposition of it.
    let mut sim = scene.build_sim::<D>()?;
    sim.set_threads(1)?;
    sim.prepare()?;
    let p = sim.particles();
    let gas: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i].is_gas()).collect();
    let support = sim.scheme().kernel_for(D).support();
    let all: Vec<HaloParticle<D>> = gas
        .iter()
        .map(|&i| HaloParticle {
            id: p.id[i],
            position: p.position[i],
            radius: support * p.smoothing_length[i],
            mass: p.mass[i],
            smoothing_length: p.smoothing_length[i],
        })
        .collect();
    let position: Vec<_> = all.iter().map(|q| q.position).collect();
    let radius: Vec<f64> = all.iter().map(|q| q.radius).collect();
    let domain = RankBox {
        lo: sim.domain().lo,
        hi: sim.domain().hi,
    };
    let geometry = Geometry::new(&domain.lo, &domain.hi, sim.boundaries().wrapping());
    let d = Decomposition::bisect(&position, &vec![1.0; all.len()], &domain, size)?;
    let halos = d.halos(&position, &radius, &geometry);
    // What this rank has, and what the exchange brings it.
    let mine: Vec<HaloParticle<D>> = d.owned(me).iter().map(|&i| all[i as usize]).collect();
    let mut received = exchange_halos(comm, &d, &mine, &geometry);
    received.sort_by_key(|q| q.id);
    let mut expected: Vec<HaloParticle<D>> = halos[me].iter().map(|&j| all[j as usize]).collect();
    expected.sort_by_key(|q| q.id);
    let ok = received == expected;
    // The summation density of this rank's particles from its own and its
    // halo's, against the same sum over the whole gas on one process.
    let kernel = sim.scheme().kernel_for(D);
    let wrapping = sim.boundaries().wrapping();
    let serial = summation_density(&all, all.len(), kernel, &domain, &geometry, wrapping)?;
    let mut local = mine.clone();
    local.extend_from_slice(&received);
    let distributed = summation_density(&local, mine.len(), kernel, &domain, &geometry, wrapping)?;
    let owned_index = d.owned(me);
    let worst = owned_index
        .iter()
        .zip(&distributed)
        .map(|(&i, &rho)| ((rho - serial[i as usize]) / serial[i as usize]).abs())
        .fold(0.0f64, f64::max);
    let mut worst_all = 0.0f64;
    comm.all_reduce_into(&worst, &mut worst_all, SystemOperation::max());
    // Rank 0 prints one line per rank.
    let line = [mine.len() as u64, received.len() as u64, ok as u64];
    if me == 0 {
        let mut lines = vec![0u64; 3 * size];
        comm.process_at_rank(0)
            .gather_into_root(&line[..], &mut lines[..]);
        println!(
            "{} gas particles in {D}D on {size} rank(s): {}",
            all.len(),
            scene.name.as_deref().unwrap_or("the scene")
        );
        for (r, l) in lines.chunks_exact(3).enumerate() {
            println!(
                "rank {r}: {} owned, {} in its halo received: {}",
                l[0],
                l[1],
                if l[2] == 1 {
                    "exactly its halo"
                } else {
                    "NOT its halo"
                }
            );
        }
        println!(
            "summation density of every rank's particles against one process: \
             largest relative difference {worst_all:.3e}"
        );
    } else {
        comm.process_at_rank(0).gather_into(&line[..]);
    }
    // Round-off only: the sums run in another order on a rank.
    if worst_all.is_nan() || worst_all >= DENSITY_AGREEMENT {
        return Err(Failure {
            message: format!(
                "the summation density on {size} ranks differs from one process's by \
                 {worst_all:e} (relative)"
            ),
            code: 1,
            elsewhere: false,
        });
    }
    let mut owned = 0u64;
    comm.all_reduce_into(&(mine.len() as u64), &mut owned, SystemOperation::sum());
    if owned != all.len() as u64 {
        return Err(Failure {
            message: format!("the ranks own {owned} of {} particles", all.len()),
            code: 1,
            elsewhere: false,
        });
    }
    if !ok {
        return Err(Failure {
            message: format!(
                "rank {me} received {} particles, its halo has {}",
                received.len(),
                expected.len()
            ),
            code: 1,
            elsewhere: false,
        });
    }
    Ok(())
}
