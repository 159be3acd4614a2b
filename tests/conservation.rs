//! Conservation on the seed tube: mass exact, energy drift < 1e-3 relative,
//! momentum at round-off where the set-up is symmetric or periodic (1D and 2D).

use crate::common::*;

#[test]
fn seed_tube_1d_conserves_mass_and_energy() {
    for text in [SOD_1D, SOD_1D_PAPER] {
        let o = run(&scene(text, None));
        let dm = (o.end.mass - o.start.mass).abs() / o.start.mass;
        assert!(dm < 1e-14, "mass drift {dm:e}");
        let de = relative_energy_drift(&o);
        println!("energy drift {de:e} ({} steps)", o.steps);
        // The issue asks for < 1e-3; measured 8.3e-7 (default; 8.2e-7 with
        // the symmetric energy equation) and 5.7e-7 (seed scheme).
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

/// The seed tube in 2D, periodic in x and y: 100 × 8 lattice (Δ = 0.01 on
/// [-0.5, 0.5] × [0, 0.08]), the jump 1 | 0.1 at x = 0 and, by periodicity,
/// a second jump 0.1 | 1 at the box edge. Both shocks and fans cross the
/// periodic seam in x; every pair force is antisymmetric, so the total
/// momentum stays zero to round-off in both components. Eight rows, not
/// four: with four the kernel support (2h = 2.6Δ) is longer than half the
/// period (2Δ), a neighbour two rows away is within reach through both
/// images but the minimum-image pair list counts it once, and the initial
/// density comes out 1 % low (measured 0.9900; momentum still at round-off).
#[test]
fn periodic_tube_2d_conserves_momentum() {
    periodic_tube_2d_conserves_momentum_with("", 1e-5);
}

/// Pressure–energy SPH (`formulation = "pressure_energy"`): the pair
/// forces stay antisymmetric and the compatible update keeps their work,
/// so momentum and energy are conserved as with the density–energy form.
#[test]
fn periodic_tube_2d_conserves_momentum_with_pressure_energy_sph() {
    // measured: energy drift 8.4e-16 in 156 steps
    periodic_tube_2d_conserves_momentum_with("formulation = \"pressure_energy\"", 1e-13);
}

fn periodic_tube_2d_conserves_momentum_with(scheme: &str, max_drift: f64) {
    let text = SOD_2D
        .replace("\"morris_wall\"", "\"periodic\"")
        .replace("reference = \"riemann\"\n", "")
        .replace("hi = [0.5, 0.1]", "hi = [0.5, 0.08]")
        .replace("hi = [0.0, 0.1]", "hi = [0.0, 0.08]")
        .replace("particles = 15000", "particles = 400")
        + &format!("\n[scheme]\n{scheme}\n");
    let s = scene(&text, None);
    assert_eq!(
        s.gas_particle_count(),
        800,
        "test bug: not a 100 x 8 lattice"
    );
    let o = run(&s);
    let snap = o.sim.snapshot();
    let scale: f64 = (0..snap.len())
        .map(|k| snap.mass[k] * snap.v(k, 0).abs())
        .sum();
    let [px, py, _] = o.end.momentum;
    println!("momentum ({px:e}, {py:e}), scale {scale:e}");
    // Measured: (-4.0e-18, -1.9e-19) against Σ m|v_x| = 3.4e-2 (the mass is 0.08).
    assert!(scale > 0.3 * o.start.mass);
    assert!(
        px.abs() < 1e-13 * scale,
        "momentum {px:e} vs scale {scale:e}"
    );
    assert!(
        py.abs() < 1e-13 * scale,
        "momentum {py:e} vs scale {scale:e}"
    );
    let de = relative_energy_drift(&o);
    println!("energy drift {de:e} ({} steps)", o.steps);
    // Asked: < 1e-3; measured 6.6e-6 (the default).
    assert!(de < max_drift, "energy drift {de:e}");
}
