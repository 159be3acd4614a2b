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
use mpi::traits::*;
use sphgas::decomposition::{Decomposition, RankBox};
use sphgas::search::Geometry;
use sphgas::Scene;
use sphgas_mpi::partition::MpiPartition;
use sphgas_mpi::{exchange_halos, gather_snapshot, sum_totals, summation_density, HaloParticle};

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
        /// Scene file (TOML).
        scene: PathBuf,
        /// Rescale the scene to about N gas particles (as `sphgas run --particles`).
        #[arg(long, value_name = "N")]
        particles: Option<usize>,
        /// Folder for the snapshots (none written without it).
        #[arg(long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Worker threads per rank.
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Stop at this time instead of the scene's t_end.
        #[arg(long, value_name = "T")]
        t_end: Option<f64>,
        /// One process without a partition (the reference a distributed
        /// run is compared with); only on one rank.
        #[arg(long)]
        serial: bool,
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

/// A failed command: its message and exit code, and whether the failure
/// was another rank's (reported there).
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
            } => run(
                &world,
                &RunArgs {
                    scene,
                    particles,
                    output,
                    threads,
                    t_end,
                    serial,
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
    scene: PathBuf,
    particles: Option<usize>,
    output: Option<PathBuf>,
    threads: usize,
    t_end: Option<f64>,
    serial: bool,
}

fn run(comm: &mpi::topology::SimpleCommunicator, args: &RunArgs) -> Result<(), Failure> {
    let mut scene = Scene::from_file(&args.scene)?;
    if let Some(n) = args.particles {
        scene.set_particle_count(n)?;
    }
    if let Some(t) = args.t_end {
        if !(t.is_finite() && t > 0.0) {
            return Err(Failure::bad_input(format!("--t-end {t}: must be positive")));
        }
        scene.t_end = t;
        scene.output_times.retain(|&o| o < t);
    }
    if args.serial && comm.size() > 1 {
        return Err(Failure::bad_input(format!(
            "--serial runs on one rank, not {}",
            comm.size()
        )));
    }
    match scene.dimension {
        1 => run_in::<1>(comm, &scene, args),
        2 => run_in::<2>(comm, &scene, args),
        3 => run_in::<3>(comm, &scene, args),
        d => Err(Failure::bad_input(format!("dimension {d}"))),
    }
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

fn run_in<const D: usize>(
    comm: &mpi::topology::SimpleCommunicator,
    scene: &Scene,
    args: &RunArgs,
) -> Result<(), Failure> {
    let mut sim = scene.build_sim::<D>()?;
    sim.set_threads(args.threads)?;
    let clock = std::time::Instant::now();
    let mut stats = None;
    let mut depth = 0;
    if !args.serial {
        let part = MpiPartition::for_sim(comm, &sim)?;
        depth = part.depth();
        stats = Some(part.stats());
        sim.set_partition(Box::new(part))?;
    }
    sim.prepare()?;
    let provenance = sphgas::io::Provenance {
        scene: scene.name.clone().unwrap_or_default(),
        scheme: sim.scheme().to_toml(),
        revision: format!("sphgas-mpi {}", env!("CARGO_PKG_VERSION")),
    };
    let info = sphgas::Simulation::snapshot_info(&sim, provenance);
    let write = |sim: &sphgas::Sim<D>, name: &str| -> Result<(), Failure> {
        let snapshot = gather_snapshot(comm, 0, &sim.snapshot());
        let written = match (&args.output, snapshot) {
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
    write(&sim, "snapshot_0000")?;
    let mut last = None;
    for (k, &t) in scene.output_times.iter().enumerate() {
        if let Some(info) = sim.advance_to(t)? {
            last = Some(info);
        }
        write(&sim, &format!("snapshot_{:04}", k + 1))?;
    }
    if let Some(info) = sim.advance_to(scene.t_end)? {
        last = Some(info);
    }
    write(&sim, "final")?;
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
    let mut gas = 0u64;
    comm.all_reduce_into(
        &(sim.snapshot().len() as u64),
        &mut gas,
        SystemOperation::sum(),
    );
    if comm.rank() == 0 {
        let steps = last.map_or(0, |i| i.step);
        println!(
            "{gas} gas particles in {D}D on {} rank(s){}: t = {} after {steps} steps in {:.3} s; \
             mass {:.15e}, energy {:.15e}",
            comm.size(),
            if args.serial { " (serial)" } else { "" },
            sim.time(),
            clock.elapsed().as_secs_f64(),
            totals.mass,
            totals.energy(),
        );
        if !args.serial {
            println!(
                "exchanges: {} (depth {} bands), at most {:.0} copies a rank an exchange, \
                 {migrated} particles migrated, at most {:.3} s in exchanges and reductions",
                exchanged.exchanges, depth, largest[0], largest[1]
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
