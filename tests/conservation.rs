//! Conservation on the seed tube: mass exact, energy drift < 1e-3 relative,
//! momentum at round-off where the set-up is symmetric or periodic.

mod common;
use common::*;

#[test]
fn seed_tube_1d_conserves_mass_and_energy() {
    for text in [SOD_1D, SOD_1D_PAPER] {
        let o = run(&scene(text, None));
        let dm = (o.end.mass - o.start.mass).abs() / o.start.mass;
        assert!(dm < 1e-14, "mass drift {dm:e}");
        let de = relative_energy_drift(&o);
        println!("energy drift {de:e} ({} steps)", o.steps);
        // The issue asks for < 1e-3; measured 8.2e-7 (default) and 5.6e-7 (seed scheme).
        assert!(de < 2e-6, "energy drift {de:e}");
    }
}

/// The seed tube mirrored about x = 0 (low | high | low pressure) between
/// walls: the total momentum stays zero to round-off.
#[test]
fn symmetric_tube_keeps_zero_momentum() {
    let text = SOD_1D
        .replace(
            "lo = [-0.5]\nhi = [0.0]\nparticles = 500",
            "lo = [-0.25]\nhi = [0.25]\nparticles = 500",
        )
        .replace(
            "lo = [0.0]\nhi = [0.5]\nparticles = 500\ndensity = 1.0\npressure = 0.1",
            "lo = [0.25]\nhi = [0.5]\nparticles = 250\ndensity = 1.0\npressure = 0.1\n\n\
             [[region]]\nlo = [-0.5]\nhi = [-0.25]\nparticles = 250\ndensity = 1.0\npressure = 0.1",
        )
        .replace("reference = \"riemann\"\n", "");
    let o = run(&scene(&text, None));
    // Scale: the momentum of either half, Σ m |v| / 2.
    let snap = o.sim.snapshot();
    let scale: f64 = (0..snap.len())
        .map(|k| snap.mass[k] * snap.v(k, 0).abs())
        .sum::<f64>()
        / 2.0;
    let p = o.end.momentum[0];
    println!("momentum {p:e}, scale {scale:e}");
    assert!(scale > 0.05);
    assert!(p.abs() < 1e-13 * scale, "momentum {p:e} vs scale {scale:e}");
}

/// In a periodic box every pair force is antisymmetric: the total momentum
/// of the (asymmetric) seed tube is conserved to round-off.
#[test]
fn periodic_tube_conserves_momentum() {
    let text = SOD_1D
        .replace("\"morris_wall\"", "\"periodic\"")
        .replace("reference = \"riemann\"\n", "");
    let o = run(&scene(&text, None));
    let snap = o.sim.snapshot();
    let scale: f64 = (0..snap.len())
        .map(|k| snap.mass[k] * snap.v(k, 0).abs())
        .sum();
    let p = o.end.momentum[0];
    println!("momentum {p:e}, scale {scale:e}");
    assert!(scale > 0.1);
    assert!(p.abs() < 1e-13 * scale, "momentum {p:e} vs scale {scale:e}");
    let de = relative_energy_drift(&o);
    assert!(de < 1e-3, "energy drift {de:e}");
}
