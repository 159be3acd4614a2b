//! The seed's solid-wall experiment (figs. 11–12): the seed tube (ρ = 1,
//! p = 1 | 0.1, γ = 5/3) between walls to t = 4, once with Morris walls and
//! once with Monaghan walls, in 1D and in a 2D strip (walls on x, periodic
//! in y). Asserted: no gas particle ever crosses a wall (checked after every
//! step), total mass exact, total energy conserved to < 1e-3, and the shock
//! reflected from the right wall moves at the exact reflected-shock speed
//! within 5 %. The figures for docs/validation.md's wall comparison are printed
//! (`cargo test --release --test accuracy walls:: -- --nocapture`).

use sphgas::exact::{RiemannProblem, State};
use sphgas::{Scene, Sim, Snapshot};

const GAMMA: f64 = 5.0 / 3.0;
const MORRIS_1D: &str = include_str!("../examples/scenes/walls_morris_1d.toml");
const MONAGHAN_1D: &str = include_str!("../examples/scenes/walls_monaghan_1d.toml");

/// The exact waves at the right wall: the incident shock, the state behind
/// it, and the shock reflected into that state (a Riemann problem between
/// the state and its mirror image).
struct Reflection {
    /// When the incident shock reaches x = 0.5.
    t_hit: f64,
    /// When the reflected shock meets the contact coming from the left.
    t_meet: f64,
    /// Speed of the reflected shock (negative: it moves left).
    speed: f64,
    /// Density and specific energy of the gas at rest behind it.
    density: f64,
    energy: f64,
    /// Density of the state it moves into.
    density_ahead: f64,
}

fn reflection() -> Reflection {
    let tube = RiemannProblem::new(
        State {
            density: 1.0,
            velocity: 0.0,
            pressure: 1.0,
        },
        State {
            density: 1.0,
            velocity: 0.0,
            pressure: 0.1,
        },
        GAMMA,
        0.0,
    )
    .solve()
    .unwrap();
    let (u2, p2, rho2) = (
        tube.star_velocity(),
        tube.star_pressure(),
        tube.star_density_right(),
    );
    let t_hit = 0.5 / tube.wave_speeds()[4];
    let ahead = State {
        density: rho2,
        velocity: u2,
        pressure: p2,
    };
    let mirror = State {
        velocity: -u2,
        ..ahead
    };
    let back = RiemannProblem::new(ahead, mirror, GAMMA, 0.5)
        .solve()
        .unwrap();
    let speed = back.wave_speeds()[0];
    let t_meet = (0.5 - speed * t_hit) / (u2 - speed);
    let density = back.star_density_left();
    Reflection {
        t_hit,
        t_meet,
        speed,
        density,
        energy: back.star_pressure() / ((GAMMA - 1.0) * density),
        density_ahead: rho2,
    }
}

/// The seed tube as a 2D strip [−0.5, 0.5] × [0, 8Δx], lattice spacing Δx,
/// walls of `kind` on x, periodic on y.
fn strip(kind: &str, spacing: f64) -> String {
    let width = 8.0 * spacing;
    format!(
        r#"dimension = 2
t_end = 4.0
[domain]
lo = [-0.5, 0.0]
hi = [0.5, {width}]
[gas]
gamma = 1.6666666666666667
[boundary.x]
low = "{kind}_wall"
high = "{kind}_wall"
[boundary.y]
low = "periodic"
high = "periodic"
[[region]]
lo = [-0.5, 0.0]
hi = [0.0, {width}]
spacing = {spacing}
density = 1.0
pressure = 1.0
[[region]]
lo = [0.0, 0.0]
hi = [0.5, {width}]
spacing = {spacing}
density = 1.0
pressure = 0.1
"#
    )
}

/// What a wall run is judged by.
#[derive(Debug, Default)]
struct WallRun {
    /// Largest distance of a gas particle beyond a wall after any step (0: none crossed).
    max_crossing: f64,
    /// Gas particles the walls had to reflect, and the deepest of them.
    reflections: usize,
    deepest_reflection: f64,
    /// Closest approach of gas to a wall plane over all steps.
    closest: f64,
    /// (t, relative energy drift) at t = 1, 2, 3, 4.
    energy_drift: Vec<(f64, f64)>,
    /// Largest |mass − initial mass|.
    mass_error: f64,
    /// Measured reflected-shock speed between t_hit and t_meet.
    reflected_speed: f64,
    /// Mean density and specific energy of the gas within 0.02 of the right
    /// wall at t = 0.75 (behind the reflected shock, at rest).
    near_wall_density: f64,
    near_wall_energy: f64,
    steps: u64,
    seconds: f64,
}

/// Position of the reflected shock: walking from the right wall to the
/// left over columns of width `bin`, where the column-mean density first
/// falls below the mean of the densities on its two sides (interpolated).
fn shock_position(s: &Snapshot, bin: f64, mid: f64) -> f64 {
    let nbins = (0.5 / bin).round() as usize;
    let mut sum = vec![0.0; nbins];
    let mut count = vec![0usize; nbins];
    for k in 0..s.len() {
        let x = s.x(k, 0);
        if (0.0..0.5).contains(&x) {
            let b = ((x / bin) as usize).min(nbins - 1);
            sum[b] += s.density[k];
            count[b] += 1;
        }
    }
    let centre = |b: usize| (b as f64 + 0.5) * bin;
    let mean = |b: usize| sum[b] / count[b].max(1) as f64;
    // Skip the columns next to the wall (wall effects), then walk left.
    for b in (0..nbins - 3).rev() {
        if mean(b) < mid && mean(b + 1) >= mid {
            let (r0, r1) = (mean(b), mean(b + 1));
            return centre(b) + bin * (mid - r0) / (r1 - r0);
        }
    }
    let profile: Vec<String> = (0..nbins).map(|b| format!("{:.2}", mean(b))).collect();
    panic!(
        "no reflected shock found at t = {}: {}",
        s.time,
        profile.join(" ")
    );
}

fn run_walls<const D: usize>(text: &str, bin: f64) -> WallRun {
    let exact = reflection();
    let scene = Scene::from_toml(text).unwrap();
    let mut sim: Sim<D> = scene.build_sim::<D>().unwrap();
    sim.prepare().unwrap();
    let (lo, hi) = (sim.domain().lo, sim.domain().hi);
    let start = sim.totals();
    let mut run = WallRun {
        closest: f64::INFINITY,
        ..Default::default()
    };
    let mid = 0.5 * (exact.density + exact.density_ahead);
    // Two shock positions inside (t_hit, t_meet), away from both ends.
    let t_first = exact.t_hit + 0.4 * (exact.t_meet - exact.t_hit);
    let t_second = exact.t_hit + 0.9 * (exact.t_meet - exact.t_hit);
    let mut stops = vec![t_first, 0.75, t_second, 1.0, 2.0, 3.0, 4.0];
    stops.sort_by(f64::total_cmp);
    let mut first_position = 0.0;
    let began = std::time::Instant::now();
    for &stop in &stops {
        while sim.time() < stop {
            sim.step_until(stop).unwrap();
            let p = sim.particles();
            for x in &p.position[..sim.gas_count()] {
                let beyond = (lo[0] - x[0]).max(x[0] - hi[0]);
                run.max_crossing = run.max_crossing.max(beyond);
                run.closest = run.closest.min((x[0] - lo[0]).min(hi[0] - x[0]));
            }
        }
        let snapshot = sim.snapshot();
        let totals = sim.totals();
        run.mass_error = run.mass_error.max((totals.mass - start.mass).abs());
        if stop == t_first {
            first_position = shock_position(&snapshot, bin, mid);
        } else if stop == t_second {
            run.reflected_speed =
                (shock_position(&snapshot, bin, mid) - first_position) / (t_second - t_first);
        } else if stop == 0.75 {
            let (mut rho, mut e, mut n) = (0.0, 0.0, 0);
            for k in 0..snapshot.len() {
                if snapshot.x(k, 0) > hi[0] - 0.02 {
                    rho += snapshot.density[k];
                    e += snapshot.internal_energy[k];
                    n += 1;
                }
            }
            run.near_wall_density = rho / n as f64;
            run.near_wall_energy = e / n as f64;
        } else {
            let drift = (totals.energy() - start.energy()) / start.energy();
            run.energy_drift.push((stop, drift));
        }
    }
    run.seconds = began.elapsed().as_secs_f64();
    let r = sim.wall_reflections();
    (run.reflections, run.deepest_reflection) = (r.count, r.deepest);
    run.steps = sim.steps();
    let e = &exact;
    println!(
        "{}D {} gas: steps {} ({:.1} s), max crossing {:.2e}, reflections {} (deepest {:.2e}), \
         closest {:.2e}, mass error {:.1e}, \
         energy drift {:?}, reflected shock {:.4} (exact {:.4}, {:+.2} %), next to the wall at \
         t = 0.75: density {:.3} (exact {:.3}, {:+.1} %), energy {:.4} (exact {:.4}, {:+.1} %)",
        D,
        sim.gas_count(),
        run.steps,
        run.seconds,
        run.max_crossing,
        run.reflections,
        run.deepest_reflection,
        run.closest,
        run.mass_error,
        run.energy_drift,
        run.reflected_speed,
        e.speed,
        100.0 * (run.reflected_speed / e.speed - 1.0),
        run.near_wall_density,
        e.density,
        100.0 * (run.near_wall_density / e.density - 1.0),
        run.near_wall_energy,
        e.energy,
        100.0 * (run.near_wall_energy / e.energy - 1.0),
    );
    run
}

/// The assertions of the experiment, the same for every wall kind.
fn assert_walls_hold(run: &WallRun, energy_tolerance: f64) {
    let exact = reflection();
    assert!(
        run.max_crossing <= 0.0,
        "a gas particle crossed a wall by {}",
        run.max_crossing
    );
    assert_eq!(run.mass_error, 0.0, "mass changed");
    for &(t, drift) in &run.energy_drift {
        assert!(
            drift.abs() < energy_tolerance,
            "energy drift {drift:e} at t = {t}"
        );
    }
    let error = (run.reflected_speed / exact.speed - 1.0).abs();
    assert!(
        error < 0.05,
        "reflected shock at {} against the exact {} ({:.1} %)",
        run.reflected_speed,
        exact.speed,
        100.0 * error
    );
}

#[test]
fn morris_walls_1d_hold_the_seed_tube_to_t_4() {
    let run = run_walls::<1>(MORRIS_1D, 0.004);
    assert_walls_hold(&run, 1e-3);
}

#[test]
fn monaghan_walls_1d_hold_the_seed_tube_to_t_4() {
    let run = run_walls::<1>(MONAGHAN_1D, 0.004);
    assert_walls_hold(&run, 1e-3);
}

#[test]
fn morris_walls_2d_strip_hold_the_seed_tube_to_t_4() {
    let run = run_walls::<2>(&strip("morris", 0.005), 0.01);
    assert_walls_hold(&run, 1e-3);
}

#[test]
fn monaghan_walls_2d_strip_hold_the_seed_tube_to_t_4() {
    // measured: energy drift −5.3e-6 at t = 4 since the repulsion is the
    // plane's (−2.2e-4 while each wall particle pushed along its own
    // separation).
    let run = run_walls::<2>(&strip("monaghan", 0.004), 0.008);
    assert_walls_hold(&run, 2e-5);
}

/// The 2D Monaghan strip at half the spacing (3 200 gas particles), for the
/// docs/validation.md's wall comparison; too slow for every CI run:
/// `cargo test --release --test accuracy walls:: -- --ignored --nocapture`.
#[test]
#[ignore]
fn monaghan_walls_2d_strip_at_half_the_spacing() {
    let run = run_walls::<2>(&strip("monaghan", 0.0025), 0.005);
    assert_walls_hold(&run, 1e-3);
}

/// The 2D Morris strip at half the spacing, the companion of the above.
#[test]
#[ignore]
fn morris_walls_2d_strip_at_half_the_spacing() {
    let run = run_walls::<2>(&strip("morris", 0.0025), 0.005);
    assert_walls_hold(&run, 1e-3);
}

/// The seed's own scheme (continuity density, fixed h) between Morris walls,
/// as the paper ran it.
#[test]
fn morris_walls_1d_hold_with_the_seed_scheme() {
    let text = format!(
        "{MORRIS_1D}\n[scheme]\ndensity = \"continuity\"\nsmoothing = \"fixed\"\neta = 2.0\nenergy = \"symmetric\"\n"
    );
    let run = run_walls::<1>(&text, 0.004);
    assert_walls_hold(&run, 1e-3);
}
