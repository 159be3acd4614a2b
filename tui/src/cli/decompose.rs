//! `sphgas decompose`: how a scene would split across MPI ranks (issue 15)
//! and what that costs a step, before any cluster is involved. For each
//! rank count the scene's gas is split by orthogonal recursive bisection
//! ([`sphgas::decomposition`]), each rank's halo is found, and a cost model
//! puts the measured per-particle cost of a step beside the messages and
//! bytes the halo exchanges need on a given network.

use crate::failure::Failure;
use crate::scene::SceneSource;
use clap::Args;
use sphgas::decomposition::{Decomposition, DecompositionStats, RankBox};
use sphgas::search::Geometry;
use sphgas::{Scene, Vector};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct DecomposeArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    /// Rescale the scene to about N gas particles (as `run --particles`).
    #[arg(long, value_name = "N")]
    pub particles: Option<usize>,
    /// Rank counts to split into.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1,2,4,8,16,32,64,128,256,512,1024"
    )]
    pub ranks: Vec<usize>,
    /// A network, `LABEL:LATENCY_US:GBYTES_PER_S` (repeat for more); default:
    /// a cluster interconnect (2 µs, 10 GB/s) and Ethernet (50 µs, 1 GB/s).
    #[arg(long = "network", value_name = "SPEC")]
    pub networks: Vec<String>,
    /// Particles of the run that measures the cost of a step (one thread).
    #[arg(long, default_value_t = 20_000)]
    pub cost_particles: usize,
    /// Steps of that run.
    #[arg(long, default_value_t = 10)]
    pub cost_steps: u64,
    /// Write the report (markdown) to this file as well.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
}

/// A network of the model: the time of one message and the bandwidth.
#[derive(Clone, Debug)]
struct Network {
    label: String,
    latency: f64,
    bandwidth: f64,
}

fn networks(specs: &[String]) -> Result<Vec<Network>, Failure> {
    if specs.is_empty() {
        return Ok(vec![
            Network {
                label: "interconnect".into(),
                latency: 2e-6,
                bandwidth: 10e9,
            },
            Network {
                label: "ethernet".into(),
                latency: 50e-6,
                bandwidth: 1e9,
            },
        ]);
    }
    specs
        .iter()
        .map(|s| {
            let bad = || Failure {
                message: format!(
                    "--network {s:?}: expected LABEL:LATENCY_US:GBYTES_PER_S with positive numbers"
                ),
                bad_input: true,
            };
            let parts: Vec<&str> = s.split(':').collect();
            let [label, latency, bandwidth] = parts[..] else {
                return Err(bad());
            };
            let latency: f64 = latency.parse().map_err(|_| bad())?;
            let bandwidth: f64 = bandwidth.parse().map_err(|_| bad())?;
            if !(latency > 0.0 && bandwidth > 0.0 && latency.is_finite() && bandwidth.is_finite()) {
                return Err(bad());
            }
            Ok(Network {
                label: label.to_string(),
                latency: latency * 1e-6,
                bandwidth: bandwidth * 1e9,
            })
        })
        .collect()
}

/// The exchange `sphgas-mpi` runs (mpi/src/partition.rs), as a cost: per
/// force evaluation one exchange of a status and an H allreduce, an
/// all-to-all of counts and a variable all-to-all of records for the
/// migrants, the same for the copies, and the density round's decision (a
/// status and a flag allreduce); per step the time step's (a status and
/// two allreduces).
struct Exchange {
    /// Force evaluations (exchanges) a step: 1 for the leapfrog, 2 for RK2.
    per_step: f64,
    /// Bands of copies (`Sim::halo_depth`) and their width in units of
    /// the largest h (`Sim::search_reach`).
    depth: usize,
    reach: f64,
    /// Bytes a copy takes: the particle row (with the `owned` column), the
    /// row saved at the start of the step, the rates, the half-kick energy.
    record_bytes: f64,
}

impl Exchange {
    fn of<const D: usize>(sim: &sphgas::Sim<D>) -> Self {
        let row = sim.particles().packed_len() + 1;
        Exchange {
            per_step: match sim.scheme().integrator {
                sphgas::Integrator::Kdk => 1.0,
                sphgas::Integrator::Rk2 => 2.0,
            },
            depth: sim.halo_depth(),
            reach: sim.search_reach(),
            record_bytes: ((2 * row + sphgas::hydro::Rates::<D>::PACKED_LEN + 1) * 8) as f64,
        }
    }

    /// Seconds of communication a step on `ranks` ranks, each receiving
    /// `copies` copies from `sources` ranks, on `net`.
    fn seconds(&self, ranks: usize, sources: f64, copies: f64, net: &Network) -> f64 {
        if ranks == 1 {
            return 0.0;
        }
        let log = (ranks as f64).log2().ceil();
        let all_to_all = (ranks - 1) as f64;
        let per_exchange = 4.0 * log + 2.0 * all_to_all + 2.0 * sources;
        (self.per_step * per_exchange + 3.0 * log) * net.latency
            + self.per_step * copies * self.record_bytes / net.bandwidth
    }
}

pub fn decompose(args: &DecomposeArgs) -> Result<u8, Failure> {
    let nets = networks(&args.networks)?;
    if args.ranks.is_empty() || args.ranks.contains(&0) {
        return Err(Failure {
            message: "--ranks: rank counts must be at least 1".into(),
            bad_input: true,
        });
    }
    let source = SceneSource::File(args.scene.clone());
    let scene = source.load(args.particles, None)?;
    let text = match scene.dimension {
        1 => report::<1>(args, &scene, &nets)?,
        2 => report::<2>(args, &scene, &nets)?,
        3 => report::<3>(args, &scene, &nets)?,
        d => {
            return Err(Failure {
                message: format!("dimension {d}"),
                bad_input: true,
            })
        }
    };
    print!("{text}");
    if let Some(path) = &args.report {
        std::fs::write(path, &text).map_err(|e| Failure {
            message: format!("{}: {e}", path.display()),
            bad_input: false,
        })?;
    }
    Ok(0)
}

/// Wall seconds of a step per gas particle, on one thread: the scene at
/// `particles`, `steps` steps after its preparation.
fn step_cost<const D: usize>(scene: &Scene, particles: usize, steps: u64) -> Result<f64, Failure> {
    let mut scene = scene.clone();
    scene.set_particle_count(particles)?;
    let mut sim = scene.build_sim::<D>()?;
    sim.set_threads(1)?;
    sim.prepare()?;
    sim.step()?; // the first step sizes the buffers
    let clock = Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    Ok(clock.elapsed().as_secs_f64() / (steps as f64 * sim.gas_count() as f64))
}

fn report<const D: usize>(
    args: &DecomposeArgs,
    scene: &Scene,
    nets: &[Network],
) -> Result<String, Failure> {
    let mut sim = scene.build_sim::<D>()?;
    sim.prepare()?;
    let p = sim.particles();
    let gas: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i].is_gas()).collect();
    let position: Vec<Vector<D>> = gas.iter().map(|&i| p.position[i]).collect();
    let exchange = Exchange::of(&sim);
    let widest_h = gas
        .iter()
        .map(|&i| p.smoothing_length[i])
        .fold(0.0, f64::max);
    let band = exchange.depth as f64 * exchange.reach * widest_h;
    let radius = vec![band; gas.len()];
    let work = vec![1.0; gas.len()];
    let domain = RankBox {
        lo: sim.domain().lo,
        hi: sim.domain().hi,
    };
    let geometry = Geometry::new(&domain.lo, &domain.hi, sim.boundaries().wrapping());
    let cost = step_cost::<D>(
        scene,
        args.cost_particles.min(gas.len()).max(1),
        args.cost_steps,
    )?;
    let surface = (D as f64 - 1.0) / D as f64;

    let mut out = String::new();
    let w = &mut out;
    let ranks: Vec<String> = args.ranks.iter().map(usize::to_string).collect();
    let _ = writeln!(
        w,
        "# {} across ranks\n",
        scene.name.as_deref().unwrap_or("the scene")
    );
    let _ =
        writeln!(
        w,
        "Generated by `sphgas decompose {}{} --ranks {}{}` (revision {}); do not edit by hand.\n",
        args.scene.display(),
        args.particles.map_or(String::new(), |n| format!(" --particles {n}")),
        ranks.join(","),
        args.networks.iter().map(|n| format!(" --network {n}")).collect::<String>(),
        env!("SPHGAS_REVISION"),
    );
    let _ = writeln!(
        w,
        "{} gas particles in {D}D, split by orthogonal recursive bisection of their count \
         (`sphgas::decomposition`). A rank's halo is what `sphgas-mpi` sends it: every \
         particle of another rank within {} bands of {:.3}·H of its box (H the largest h, \
         {widest_h:.4e} here; the scheme's halo depth and pair reach), {:.0} bytes a copy (the \
         row, the row saved at the start of the step, the rates). The cost of a step: \
         {:.3} µs per particle on one thread, measured by stepping the scene at {} particles \
         for {} steps on this machine; compute = that × the largest rank's particles. \
         Communication, {} exchange(s) a step (one per force evaluation), each: two \
         allreduces (status, H), an all-to-all of counts and one of records for the migrants \
         and again for the copies (the counts' all-to-all K − 1 messages, the records' one \
         from every rank a halo comes from), the density round's two allreduces; a step's \
         time step three more; each allreduce ⌈log₂ K⌉ messages deep; the copies' bytes over \
         the network's bandwidth (the migrants' are left out: a few a step). Compute and \
         communication are not overlapped.\n",
        gas.len(),
        exchange.depth,
        exchange.reach,
        exchange.record_bytes,
        cost * 1e6,
        args.cost_particles.min(gas.len()),
        args.cost_steps,
        exchange.per_step,
    );
    for n in nets {
        let _ = writeln!(
            w,
            "- network `{}`: {} µs a message, {} GB/s",
            n.label,
            n.latency * 1e6,
            n.bandwidth / 1e9
        );
    }
    let _ = writeln!(w);
    let mut head = "| ranks | particles a rank, max | imbalance | halo, max | halo / owned, max | ranks a halo comes from, max | compute ms a step |".to_string();
    let mut rule = "|---:|---:|---:|---:|---:|---:|---:|".to_string();
    for n in nets {
        let _ = write!(
            head,
            " `{}`: communication ms | / compute | N (a rank) below which communication is the larger |",
            n.label
        );
        rule.push_str("---:|---:|---:|");
    }
    let _ = writeln!(w, "{head}\n{rule}");
    for &k in &args.ranks {
        let d = Decomposition::bisect(&position, &work, &domain, k)?;
        let halos = d.halos(&position, &radius, &geometry);
        let s = DecompositionStats::of(&d, &work, &halos);
        let compute = s.owned_max as f64 * cost;
        let _ = write!(
            w,
            "| {k} | {} | {:.3} | {} | {:.3} | {} | {:.3} |",
            s.owned_max,
            s.imbalance,
            s.halo_max,
            s.halo_per_owned_max,
            s.sources_max,
            compute * 1e3
        );
        // The halo as κ n^((D−1)/D) of the largest rank's n, measured here:
        // the particle count at which the two costs meet, at this rank count.
        let kappa = s.halo_max as f64 / (s.owned_max.max(1) as f64).powf(surface);
        for net in nets {
            let sources = s.sources_max as f64;
            let comm = exchange.seconds(k, sources, s.halo_max as f64, net);
            let meet = if k == 1 {
                "–".to_string()
            } else {
                let gap =
                    |n: f64| n * cost - exchange.seconds(k, sources, kappa * n.powf(surface), net);
                // gap < 0 for small n, > 0 for large: bisect on log n.
                let (mut lo, mut hi) = (1.0f64, 1e12f64);
                if gap(lo) >= 0.0 {
                    hi = lo;
                }
                for _ in 0..200 {
                    let mid = (lo * hi).sqrt();
                    if gap(mid) < 0.0 {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                format!("{:.3e} ({:.0} a rank)", hi * k as f64, hi)
            };
            let _ = write!(
                w,
                " {:.3} | {:.3} | {meet} |",
                comm * 1e3,
                comm / compute.max(1e-300)
            );
        }
        let _ = writeln!(w);
    }
    let _ = writeln!(
        w,
        "\nThe last column of a network: the total gas particles at which, on that many ranks, \
         communication takes as long as computation (with the halo scaled as κ n^((D−1)/D) \
         from the largest rank's n and halo above, and the same number of neighbour ranks); \
         with fewer particles communication dominates the step."
    );
    Ok(out)
}
