//! Hard cases of the stability suite (issue 12), one at a time as the
//! scheme learns them. Toro's test 3 (ρ 1|1, p 1000|0.01, γ 1.4, t 0.012,
//! 2 000 particles between Morris walls): the seed's energy equation drives
//! the cold particle at the contact negative in the first step; Price's
//! artificial conductivity (`conductivity = α_u`) keeps it positive and
//! removes the pressure blip at the contact that the own-pressure energy
//! equation leaves. Thresholds are the measured values with a small margin.

use sphgas::{Error, Scene, Snapshot};

const TORO_3: &str = r#"
name = "Toro 3"
dimension = 1
t_end = 0.012
reference = "riemann"
l1_window = [0.1, 0.9]
[domain]
lo = [0.0]
hi = [1.0]
[gas]
gamma = 1.4
[scheme]
SCHEME
[boundary.x]
low = "morris_wall"
high = "morris_wall"
[[region]]
lo = [0.0]
hi = [0.5]
particles = 1000
density = 1.0
pressure = 1000.0
[[region]]
lo = [0.5]
hi = [1.0]
particles = 1000
density = 1.0
pressure = 0.01
"#;

/// Toro 3 with `scheme` lines: the run's end state, or the error it stopped with.
fn toro_3(scheme: &str) -> (Scene, Result<Snapshot, Error>) {
    let scene = Scene::from_toml(&TORO_3.replace("SCHEME", scheme)).unwrap();
    let mut sim = scene.build().unwrap();
    let end = sim.advance_to(scene.t_end).map(|_| sim.snapshot());
    (scene, end)
}

/// The largest pressure between the contact and the shock region
/// (x in [0.6, 0.85] at t = 0.012), over p*.
fn contact_peak(scene: &Scene, s: &Snapshot) -> f64 {
    let p_star = scene.riemann().unwrap().unwrap().solution.star_pressure();
    let peak = (0..s.len())
        .filter(|&k| (0.6..0.85).contains(&s.x(k, 0)))
        .map(|k| s.pressure[k])
        .fold(0.0, f64::max);
    peak / p_star
}

#[test]
fn toro_3_breaks_the_seed_energy_equation_at_the_first_step() {
    match toro_3("").1 {
        Err(Error::Unstable { time, quantity, .. }) => {
            assert_eq!(time, 0.0);
            assert_eq!(quantity, "internal_energy");
        }
        other => panic!(
            "expected the named unstable step, got {:?}",
            other.map(|s| s.len())
        ),
    }
}

#[test]
fn toro_3_own_pressure_energy_leaves_a_pressure_blip_at_the_contact() {
    let (scene, end) = toro_3("energy = \"asymmetric\"");
    let s = end.unwrap();
    let peak = contact_peak(&scene, &s);
    let l1 = scene.riemann().unwrap().unwrap().l1(&s);
    println!("asymmetric: peak {peak:.3} p*, L1 rho {:.5}", l1.density);
    // measured: 1.807 p* (833 against 461), L1 rho 0.01795
    assert!(peak > 1.7, "{peak}");
}

#[test]
fn toro_3_runs_with_conductivity_and_has_no_blip() {
    for (scheme, l1_max, peak_max) in [
        // measured: peak 1.0096 p*, L1 rho 0.04313
        ("conductivity = 1.0", 0.045, 1.02),
        // measured: peak 1.0145 p*, L1 rho 0.03554
        ("energy = \"asymmetric\"\nconductivity = 0.5", 0.037, 1.025),
    ] {
        let (scene, end) = toro_3(scheme);
        let s = end.unwrap_or_else(|e| panic!("{scheme}: {e}"));
        let peak = contact_peak(&scene, &s);
        let l1 = scene.riemann().unwrap().unwrap().l1(&s);
        println!("{scheme:?}: peak {peak:.4} p*, L1 rho {:.5}", l1.density);
        assert!(peak < peak_max, "{scheme}: {peak}");
        assert!(l1.density < l1_max, "{scheme}: {l1:?}");
        assert!(s.internal_energy.iter().all(|&e| e > 0.0));
    }
}
