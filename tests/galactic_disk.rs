//! The seed's galactic gas disk (section 3) in its quasi-isothermal halo:
//! `examples/scenes/galactic_disk.toml` (2D, 20 000 particles, Σ from 1 at
//! the centre to 0.013 at R_max = 5 L, so h varies ninefold), run for two
//! turns at R = L, must keep its radial profile, its mass and angular
//! momentum, move no particle too fast, and let its edge spread gently into
//! the vacuum; without the halo it must fly apart. The thin 3D variant
//! holds its vertical structure for a quarter turn.

use sphgas::problem::disk::{DiskReference, PROFILE_INNER};
use sphgas::{QuasiIsothermalHalo, Scene, Sim, Snapshot, SphericalMass};

const DISK: &str = include_str!("../examples/scenes/galactic_disk.toml");
const CENTRE: [f64; 2] = [0.0, 0.0];
const R_MAX: f64 = 5.0;
/// Relative drift of the total energy, the halo's potential energy included,
/// over two turns (measured: 2.2e-5).
const ENERGY_DRIFT: f64 = 3e-5;

fn halo() -> QuasiIsothermalHalo {
    QuasiIsothermalHalo::new(1.0, 0.3708, 1.0, 1.0, 100.0).unwrap()
}

/// The largest |v| / (2 v_c(R) + c) over the gas particles.
fn speed_ratio(sim: &Sim<2>) -> f64 {
    let p = sim.particles();
    let halo = halo();
    (0..sim.gas_count())
        .map(|i| {
            let r = p.position[i].norm();
            p.velocity[i].norm() / (2.0 * halo.circular_speed(r) + p.sound_speed[i])
        })
        .fold(0.0, f64::max)
}

/// What two turns of the disk did.
struct TwoTurns {
    particles: usize,
    steps: u64,
    wall_seconds: f64,
    /// Worst |Σ(t)/Σ(0) − 1| over the annuli inside 0.8 R_max.
    profile: f64,
    /// Σ(t)/Σ(0) in every annulus.
    ratios: Vec<f64>,
    mass_change: f64,
    angular_momentum_drift: f64,
    energy_drift: f64,
    /// Largest |v| / (2 v_c + c) after any step.
    fastest: f64,
    initial_edge: f64,
    /// Largest R of any particle after any step.
    outermost: f64,
    /// Share of the mass beyond R_max at the end.
    beyond: f64,
    /// Largest |v_R| at the end.
    radial_speed: f64,
}

/// Run the scene's disk with about `particles` particles for two turns at R = L.
fn two_turns(particles: Option<usize>) -> TwoTurns {
    two_turns_of(DISK, particles)
}

/// [`two_turns`] of the scene `text`.
fn two_turns_of(text: &str, particles: Option<usize>) -> TwoTurns {
    let mut scene = Scene::from_toml(text).unwrap();
    if let Some(n) = particles {
        scene.set_particle_count(n).unwrap();
    }
    let mut sim = scene.build_sim::<2>().unwrap();
    sim.prepare().unwrap();
    let start = sim.snapshot();
    let disk = DiskReference::of(&scene).unwrap();
    assert_eq!((disk.centre, disk.radius()), (CENTRE, R_MAX));
    let (l0, m0, e0) = (
        start.angular_momentum_z(CENTRE),
        sim.totals().mass,
        sim.totals().energy(),
    );
    // One turn at R = L: 2π L / v_φ(L).
    let turn = 2.0 * std::f64::consts::PI / halo().circular_speed(1.0);
    assert!(
        (2.0 * turn - scene.t_end).abs() < 0.02 * turn,
        "t_end = {}",
        scene.t_end
    );
    let (mut fastest, mut outermost) = (0.0f64, 0.0f64);
    let clock = std::time::Instant::now();
    while sim.time() < scene.t_end {
        sim.step_until(scene.t_end).unwrap();
        fastest = fastest.max(speed_ratio(&sim));
        let p = sim.particles();
        outermost = (0..sim.gas_count()).fold(outermost, |a, i| a.max(p.position[i].norm()));
    }
    let wall_seconds = clock.elapsed().as_secs_f64();
    let end = sim.snapshot();
    // Σ(t)/Σ(0) per annulus (NaN for one empty at t = 0: none is).
    let ratios: Vec<f64> = disk
        .profile_ratios(&start, &end)
        .into_iter()
        .map(|r| r.unwrap_or(f64::NAN))
        .collect();
    TwoTurns {
        particles: end.len(),
        steps: sim.steps(),
        wall_seconds,
        profile: disk.profile_error(&start, &end),
        ratios,
        mass_change: sim.totals().mass - m0,
        angular_momentum_drift: end.angular_momentum_z(CENTRE) / l0 - 1.0,
        energy_drift: sim.totals().energy() / e0 - 1.0,
        fastest,
        initial_edge: (0..start.len())
            .map(|k| start.radius(k, CENTRE))
            .fold(0.0, f64::max),
        outermost,
        beyond: (0..end.len())
            .filter(|&k| end.radius(k, CENTRE) > R_MAX)
            .map(|k| end.mass[k])
            .sum::<f64>()
            / m0,
        radial_speed: (0..end.len())
            .map(|k| {
                let (x, y) = (end.x(k, 0), end.x(k, 1));
                ((x * end.v(k, 0) + y * end.v(k, 1)) / x.hypot(y).max(1e-300)).abs()
            })
            .fold(0.0, f64::max),
    }
}

#[test]
fn the_disk_keeps_its_profile_for_two_turns() {
    let r = two_turns(None);
    println!(
        "{} particles, {} steps: profile within {:.4} inside 0.8 R_max, L_z drift {:.3e}, \
         energy drift (with the halo's) {:.3e}, fastest |v|/(2 v_c + c) {:.3}, outermost R \
         {:.3} -> {:.3}, mass beyond R_max {:.4}, max |v_R| {:.4}",
        r.particles,
        r.steps,
        r.profile,
        r.angular_momentum_drift,
        r.energy_drift,
        r.fastest,
        r.initial_edge,
        r.outermost,
        r.beyond,
        r.radial_speed
    );
    println!("Σ(t)/Σ(0) in annuli of 0.25: {:.3?}", r.ratios);
    // Measured: 0.0084 (the issue asks for 0.10), the worst annulus at
    // R = 3.75–4.0, where the edge's rarefaction has arrived. (0.014 with
    // each annulus the plain mean of its particles, which jumped by 2 % in
    // one step when a ring of particles crossed R = 2.0.)
    assert!(r.profile < 0.009, "profile moved by {}", r.profile);
    assert_eq!(r.mass_change, 0.0, "mass");
    // Measured: 2.3e-5 (asked: 1e-3).
    let drift = r.angular_momentum_drift;
    assert!(drift.abs() < 3e-5, "angular momentum drift {drift}");
    assert!(
        r.energy_drift.abs() < ENERGY_DRIFT,
        "energy drift {}",
        r.energy_drift
    );
    // Measured: 0.48 (asked: < 1).
    assert!(r.fastest < 0.5, "a particle at {} of 2 v_c + c", r.fastest);
    // The edge spreads gently: the outer ring (R = 4.89) reaches 5.11 at
    // most; 0.86 % of the mass is beyond R_max after two turns; the fastest
    // radial motion is 0.037, well below the sound speed 0.13.
    assert!(r.outermost < 5.2, "outermost particle at {}", r.outermost);
    assert!(r.beyond < 0.011, "{} of the mass beyond R_max", r.beyond);
    assert!(r.radial_speed < 0.05, "radial speed {}", r.radial_speed);
}

/// The leapfrog at courant 0.6: a step in which nothing leaves the disk
/// keeps its rates for the next, and angular momentum is kept to round-off.
#[test]
fn the_leapfrog_keeps_the_disk_and_its_angular_momentum() {
    let text = format!("{DISK}\n[scheme]\nintegrator = \"kdk\"\ncourant = 0.6\n");
    let r = two_turns_of(&text, None);
    println!(
        "leapfrog: {} steps, profile within {:.4}, L_z drift {:.3e}, energy drift {:.3e}, fastest {:.3}",
        r.steps, r.profile, r.angular_momentum_drift, r.energy_drift, r.fastest
    );
    // Measured: 143 steps (RK2 at 0.3: 406), profile 0.0084 (0.0139 and
    // RK2's 0.0144 with the plain annulus means), L_z drift 7.2e-14 (RK2
    // 2.3e-5).
    assert!(r.steps < 150, "{} steps", r.steps);
    assert!(r.profile < 0.009, "profile moved by {}", r.profile);
    assert!(
        r.angular_momentum_drift.abs() < 1e-12,
        "L_z drift {}",
        r.angular_momentum_drift
    );
    assert!(
        r.energy_drift.abs() < ENERGY_DRIFT,
        "energy drift {}",
        r.energy_drift
    );
    assert!(r.fastest < 0.5, "a particle at {} of 2 v_c + c", r.fastest);
}

/// The disk's cheap setting (docs/performance.md, "The disk at a smaller
/// error than the old revision's"): the Wendland C2 kernel (21 neighbours
/// instead of the quintic spline's 41) at Courant 0.8 keeps the profile
/// and L_z below the errors of the revision before the speed work
/// (346518e: 0.0151 and 2.3e-5 in 406 RK2 steps).
#[test]
fn the_wendland_c2_kernel_at_courant_0_8_keeps_the_disk() {
    let text = format!("{DISK}\n[scheme]\nkernel = \"wendland_c2\"\ncourant = 0.8\n");
    let r = two_turns_of(&text, None);
    println!(
        "Wendland C2, Courant 0.8: {} steps, profile within {:.4}, L_z drift {:.3e}, energy drift {:.3e}, fastest {:.3}",
        r.steps, r.profile, r.angular_momentum_drift, r.energy_drift, r.fastest
    );
    // Measured: 151 steps, profile 0.0104, L_z drift 7e-14.
    assert!(r.steps < 155, "{} steps", r.steps);
    assert!(r.profile < 0.011, "profile moved by {}", r.profile);
    assert!(
        r.angular_momentum_drift.abs() < 1e-12,
        "L_z drift {}",
        r.angular_momentum_drift
    );
    assert!(
        r.energy_drift.abs() < ENERGY_DRIFT,
        "energy drift {}",
        r.energy_drift
    );
    assert_eq!(r.mass_change, 0.0, "mass");
}

/// Σ(R, t)/Σ(R, 0) over the two turns, read both ways: at the annuli's
/// centres with cloud-in-cell weights (the profile of the tests) and as the
/// plain mean of the particles inside each annulus, which jumps when a ring
/// crosses an annulus' edge (prints the worst inner annulus of each every
/// eighth of a turn; docs/validation.md, "How Σ(R) is read").
/// `cargo test --release --test accuracy galactic_disk::profile_in_time -- --ignored --nocapture`
#[test]
#[ignore]
fn profile_in_time() {
    let scene = Scene::from_toml(DISK).unwrap();
    let mut sim = scene.build_sim::<2>().unwrap();
    sim.prepare().unwrap();
    let disk = DiskReference::of(&scene).unwrap();
    let start = sim.snapshot();
    let plain = |s: &Snapshot| {
        s.radial_profile(CENTRE, R_MAX, sphgas::problem::disk::PROFILE_ANNULI, |k| {
            s.density[k]
        })
    };
    // The worst |ratio − 1| over the inner annuli and where it is.
    let worst = |a: Vec<Option<f64>>, b: Vec<Option<f64>>| {
        a.iter()
            .zip(&b)
            .take(PROFILE_INNER)
            .enumerate()
            .map(|(k, (a, b))| (k, (b.unwrap_or(0.0) / a.unwrap_or(f64::NAN) - 1.0).abs()))
            .fold((0, 0.0f64), |w, x| if x.1 > w.1 { x } else { w })
    };
    println!("| t | cloud-in-cell: worst | annulus | plain means: worst | annulus |");
    println!("|---:|---:|---:|---:|---:|");
    let sixteenth = scene.t_end / 16.0;
    for k in 1..=16 {
        while sim.time() < k as f64 * sixteenth {
            sim.step_until(k as f64 * sixteenth).unwrap();
        }
        let now = sim.snapshot();
        let (a, e) = worst(
            disk.surface_density_profile(&start),
            disk.surface_density_profile(&now),
        );
        let (b, f) = worst(plain(&start), plain(&now));
        println!("| {:.2} | {e:.4} | {a} | {f:.4} | {b} |", sim.time());
    }
}

/// Speed against error: the two-turn run at several resolutions (prints a
/// table; wall times are the machine's, so nothing is asserted on them).
/// `cargo test --release --test accuracy galactic_disk:: -- --ignored --nocapture`
#[test]
#[ignore]
fn speed_against_error() {
    println!("| particles | steps | wall s | particle-steps/s | Σ worst inside 0.8 R_max | at R | L_z drift | energy drift | outermost R |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for n in [5_000, 10_000, 20_000, 40_000] {
        let r = two_turns(Some(n));
        let worst = (0..PROFILE_INNER)
            .max_by(|&a, &b| {
                (r.ratios[a] - 1.0)
                    .abs()
                    .total_cmp(&(r.ratios[b] - 1.0).abs())
            })
            .unwrap();
        println!(
            "| {} | {} | {:.1} | {:.3e} | {:.4} | {:.2}–{:.2} | {:.2e} | {:.2e} | {:.3} |",
            r.particles,
            r.steps,
            r.wall_seconds,
            r.particles as f64 * r.steps as f64 / r.wall_seconds,
            r.profile,
            worst as f64 * 0.25,
            worst as f64 * 0.25 + 0.25,
            r.angular_momentum_drift,
            r.energy_drift,
            r.outermost
        );
    }
}

#[test]
fn without_its_halo_the_disk_flies_apart() {
    let mut scene = Scene::from_toml(DISK).unwrap();
    scene.set_particle_count(5000).unwrap();
    let mut sim = scene.build_sim::<2>().unwrap();
    sim.set_external_acceleration(None);
    sim.prepare().unwrap();
    let start = sim.snapshot();
    let median = |s: &Snapshot| {
        let mut r: Vec<f64> = (0..s.len()).map(|k| s.radius(k, CENTRE)).collect();
        r.sort_by(f64::total_cmp);
        r[r.len() / 2]
    };
    // Each particle alone would coast on its tangent: R(t) = (R0² + v² t²)^½.
    let turn = 2.0 * std::f64::consts::PI / halo().circular_speed(1.0);
    sim.advance_to(turn).unwrap();
    let end = sim.snapshot();
    let mut coast: Vec<f64> = (0..start.len())
        .map(|k| {
            let v2 = start.v(k, 0).powi(2) + start.v(k, 1).powi(2);
            (start.radius(k, CENTRE).powi(2) + v2 * turn * turn).sqrt()
        })
        .collect();
    coast.sort_by(f64::total_cmp);
    let inside = (0..end.len())
        .filter(|&k| end.radius(k, CENTRE) < R_MAX)
        .count() as f64
        / end.len() as f64;
    let (r0, r1, ballistic) = (median(&start), median(&end), coast[coast.len() / 2]);
    println!("median R {r0:.3} -> {r1:.3} (coasting: {ballistic:.3}); {inside:.3} of the particles inside R_max");
    // Measured: 1.74 -> 8.67 against 8.4 coasting (pressure adds a little),
    // 13 % of the particles still inside R_max.
    assert!(r1 > 4.0 * r0, "median radius {r0} -> {r1}");
    assert!(
        (r1 / ballistic - 1.0).abs() < 0.06,
        "{r1} vs coasting {ballistic}"
    );
    assert!(inside < 0.2, "{inside} still inside");
}

/// The scene in 3D: the thin variant (isothermal layers in z).
fn thin_3d() -> Scene {
    let text = DISK
        .replace("dimension = 2", "dimension = 3")
        .replace("lo = [-8.0, -8.0]", "lo = [-8.0, -8.0, -4.0]")
        .replace("hi = [8.0, 8.0]", "hi = [8.0, 8.0, 4.0]")
        + "\n[boundary.z]\nlow = \"free\"\nhigh = \"free\"\n";
    Scene::from_toml(&text).unwrap()
}

#[test]
fn the_thin_3d_disk_has_the_isothermal_height_and_keeps_it_roughly() {
    let scene = thin_3d();
    let mut sim = scene.build_sim::<3>().unwrap();
    sim.prepare().unwrap();
    let halo = halo();
    // H = c / ν with ν² = g(R)/R in a spherical potential.
    let height = |r: f64| 0.1 / (halo.pull(r) / r).sqrt();
    // The rms height in annuli of 0.5 out to 2.5, over H at the annulus's middle.
    let thickness = |s: &Snapshot| -> Vec<f64> {
        s.radial_profile(CENTRE, 2.5, 5, |k| s.x(k, 2).powi(2))
            .iter()
            .enumerate()
            .map(|(b, z2)| z2.unwrap().sqrt() / height((b as f64 + 0.5) * 0.5))
            .collect()
    };
    let start = sim.snapshot();
    let (m0, l0, z0) = (
        sim.totals().mass,
        start.angular_momentum_z(CENTRE),
        thickness(&start),
    );
    // A third of a vertical oscillation at the centre (2π/ν = 5.0).
    sim.advance_to(1.6).unwrap();
    let end = sim.snapshot();
    let z1 = thickness(&end);
    let drift = end.angular_momentum_z(CENTRE) / l0 - 1.0;
    println!("{} particles; rms height / H at t = 0: {z0:.3?}, at t = 1.6: {z1:.3?}; L_z drift {drift:.2e}", end.len());
    assert_eq!(sim.totals().mass, m0);
    // Measured: within 1.4 % of H at t = 0 (the layers keep the second
    // moment); after t = 1.6 the inner disk is 0.85–0.91 H thick: with
    // h ≈ H (four layers at the centre) the SPH density of the column is
    // smoothed and the pressure holds it less than the exact state would
    // (0.88–0.97 H with c = 0.2 and 40 000 particles).
    assert!(z0.iter().all(|z| (z - 1.0).abs() < 0.02), "{z0:?}");
    assert!(z1.iter().all(|z| (0.83..1.0).contains(z)), "{z1:?}");
    // Measured: 1.8e-5.
    assert!(drift.abs() < 3e-5, "angular momentum drift {drift}");
}
