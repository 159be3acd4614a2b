//! `sphgas-mpi`: sphgas across MPI ranks (issue 15). So far one command,
//! `halo-check`, which splits a scene across the ranks it runs on and
//! checks that the halo exchange over MPI delivers every rank exactly the
//! halo the decomposition defines. Errors are reported once (by the lowest
//! rank that has one) and every rank exits with the same code: 2 for bad
//! input, 1 for a failed check.
//!
//! `mpirun -np 3 sphgas-mpi halo-check examples/scenes/sod_seed_2d.toml`

use clap::{Parser, Subcommand};
use mpi::collective::SystemOperation;
use mpi::traits::*;
use sphgas::decomposition::{Decomposition, RankBox};
use sphgas::search::Geometry;
use sphgas::Scene;
use sphgas_mpi::{exchange_halos, summation_density, HaloParticle};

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

/// A failed command: its message and exit code.
struct Failure {
    message: String,
    code: u8,
}

impl From<sphgas::Error> for Failure {
    fn from(e: sphgas::Error) -> Self {
        Failure {
            code: if e.is_bad_input() { 2 } else { 1 },
            message: e.to_string(),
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
/// message printed once, by the lowest rank that failed.
fn agree<C: Communicator>(comm: &C, failure: Option<&Failure>) -> u8 {
    let mine = failure.map_or(0i32, |f| f.code as i32);
    let mut code = 0i32;
    comm.all_reduce_into(&mine, &mut code, SystemOperation::max());
    let failed_at = if failure.is_some() {
        comm.rank()
    } else {
        comm.size()
    };
    let mut first = 0i32;
    comm.all_reduce_into(&failed_at, &mut first, SystemOperation::min());
    if let Some(f) = failure {
        if first == comm.rank() {
            eprintln!("sphgas-mpi: error: {}", f.message);
        }
    }
    code as u8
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
        });
    }
    let mut owned = 0u64;
    comm.all_reduce_into(&(mine.len() as u64), &mut owned, SystemOperation::sum());
    if owned != all.len() as u64 {
        return Err(Failure {
            message: format!("the ranks own {owned} of {} particles", all.len()),
            code: 1,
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
        });
    }
    Ok(())
}
