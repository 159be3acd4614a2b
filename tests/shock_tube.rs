//! The seed's shock tube (section 4) against the exact Riemann solution.
//! L1 = mean over gas particles with x in [−0.4, 0.4] of |f − f_exact| at
//! t = 0.3. Every threshold is the measured value plus a small margin
//! (measured values in the comments; docs/validation.md has the table).

use crate::common::*;

fn l1_1d(text: &str, n: usize) -> sphgas::L1Errors {
    let o = run(&scene(text, Some(n)));
    let e = o.l1.unwrap();
    println!(
        "N = {n}: L1 rho {:.5} p {:.5} v {:.5} ({} steps, energy drift {:.2e})",
        e.density,
        e.pressure,
        e.velocity,
        o.steps,
        relative_energy_drift(&o)
    );
    e
}

/// Default scheme (summation density, adaptive h; in 1D the quintic
/// spline at η = 1.0 with the grad-h terms; the own-pressure energy
/// equation), N = 200.
#[test]
fn seed_tube_1d_n200() {
    let e = l1_1d(SOD_1D, 200);
    // measured: rho 0.02372, p 0.01124, v 0.00635 (the cubic spline at
    // η = 2 without the grad-h terms, the 1D default before: 0.03749,
    // 0.01730, 0.00990; with the seed's symmetric energy equation, the
    // default before issue 12: 0.03667, 0.01735, 0.00993)
    assert!(e.density < 0.0240, "{e:?}");
    assert!(e.pressure < 0.0115, "{e:?}");
    assert!(e.velocity < 0.0065, "{e:?}");
}

/// N = 1 000: the issue asks for L1(ρ) ≤ 0.009; the default scheme gets 0.0048.
#[test]
fn seed_tube_1d_n1000() {
    let e = l1_1d(SOD_1D, 1000);
    // measured: rho 0.00477, p 0.00233, v 0.00132 (the cubic spline
    // without the grad-h terms: 0.00764, 0.00343, 0.00189; with the
    // symmetric energy equation: 0.00744, 0.00346, 0.00190)
    assert!(e.density < 0.0049, "{e:?}");
    assert!(e.density <= 0.009);
    assert!(e.pressure < 0.0024, "{e:?}");
    assert!(e.velocity < 0.00135, "{e:?}");
}

/// The same tube with the Wendland C4 kernel (`kernel = "wendland_c4"`, η 2,
/// without the grad-h terms): more accurate than the cubic spline in every
/// field (the quintic spline with them, the 1D default, is more accurate
/// still).
#[test]
fn seed_tube_1d_n1000_wendland_c4() {
    let text = SOD_1D.replace(
        "[boundary.x]",
        "[scheme]\nkernel = \"wendland_c4\"\ngrad_h = false\n\n[boundary.x]",
    );
    let e = l1_1d(&text, 1000);
    // measured: rho 0.00694, p 0.00297, v 0.00185 (cubic spline 0.00764,
    // 0.00343, 0.00189; Wendland C2 0.01021, 0.00416, 0.00238)
    assert!(e.density < 0.0072, "{e:?}");
    assert!(e.pressure < 0.0031, "{e:?}");
    assert!(e.velocity < 0.0019, "{e:?}");
}

/// N = 10 000, the finest run of every `cargo test`: the error still
/// falls like 1/N (3.0× from N = 3 000 in the validation table).
#[test]
fn seed_tube_1d_n10000() {
    let e = l1_1d(SOD_1D, 10_000);
    // measured: rho 4.90e-4, p 2.54e-4, v 1.49e-4 in 11 810 steps
    // (`sphgas run examples/scenes/sod_seed_1d.toml --particles 10000`,
    // 34 s on 2 cores)
    assert!(e.density < 0.000505, "{e:?}");
    assert!(e.pressure < 0.000262, "{e:?}");
    assert!(e.velocity < 0.000154, "{e:?}");
}

/// The seed's N = 30 000 (1D, about 35 000 steps, 6 minutes on one core):
/// not in every `cargo test` (it was half of CI's test time), run with
/// `cargo test --release --test accuracy shock_tube:: -- --ignored`.
#[test]
#[ignore]
fn seed_tube_1d_n30000() {
    let e = l1_1d(SOD_1D, 30_000);
    // measured: rho 0.00016, p 0.00008, v 0.00004 (`sphgas run
    // examples/scenes/sod_seed_1d.toml --particles 30000`, 70 830 steps;
    // the thresholds allow for the summary's two digits). The cubic spline
    // at η = 2, the 1D default before, with h solved to 10⁻³ (which let h
    // lag and jump, `adaptive_density`): 0.000311, 0.000195, 0.000144 in
    // 54 382 steps.
    assert!(e.density < 0.00018, "{e:?}");
    assert!(e.pressure < 0.00009, "{e:?}");
    assert!(e.velocity < 0.00005, "{e:?}");
}

/// The seed's own scheme (continuity density, fixed h = 2Δx) on the same
/// tube: less accurate, as docs/validation.md explains.
#[test]
fn seed_scheme_1d_n1000() {
    let e = l1_1d(SOD_1D_PAPER, 1000);
    // measured: rho 0.01625, p 0.01299, v 0.01181
    assert!(e.density < 0.0168, "{e:?}");
    assert!(e.pressure < 0.0135, "{e:?}");
    assert!(e.velocity < 0.0122, "{e:?}");
}

/// The 2D strip (30 140 gas particles, periodic in y, Morris walls at the x
/// ends) with the default scheme (in 2D the quintic spline at η = 1.2):
/// L1(ρ) along x within 1.5× of the 1D figure at the same spacing (1D with
/// 548 particles has Δx = 1/548, the 2D lattice 1/548 too).
#[test]
fn seed_tube_2d_matches_1d_at_the_same_spacing() {
    let o = run(&scene(SOD_2D, None));
    let e2 = o.l1.unwrap();
    let drift = relative_energy_drift(&o);
    let e1 = l1_1d(SOD_1D, 548);
    println!(
        "2D: L1 rho {:.5} p {:.5} v {:.5} ({} steps), energy drift {drift:.2e}; 1D at the same spacing: rho {:.5}",
        e2.density, e2.pressure, e2.velocity, o.steps, e1.density
    );
    // measured: rho 0.00981, p 0.00403, v 0.00300 in 868 steps, energy
    // drift 7.4e-14; 1D at N = 548 rho 0.00848 (0.009828, 0.004049,
    // 0.003010 in 1 303 steps when its Δt took h, not 1.5 h)
    assert!(e2.density < 0.0100, "{e2:?}");
    assert!(e2.pressure < 0.0042, "{e2:?}");
    assert!(e2.velocity < 0.0031, "{e2:?}");
    assert!(o.steps < 880, "{} steps", o.steps);
    assert!(e2.density < 1.5 * e1.density);
    assert!(drift < 1e-3, "energy drift {drift:e}");
}

/// The strip with the cubic spline at η = 1.3, the 2D default before the
/// quintic spline (docs/validation.md, "Lattice stability in 2D"): every L1
/// error about 1.5× the default's.
#[test]
fn seed_tube_2d_with_the_cubic_spline() {
    let mut sc = scene(SOD_2D, None);
    sc.override_scheme("kernel = \"cubic_spline\"\neta = 1.3")
        .unwrap();
    let o = run(&sc);
    let e = o.l1.unwrap();
    println!(
        "2D, cubic spline, η = 1.3: L1 rho {:.5} p {:.5} v {:.5} ({} steps)",
        e.density, e.pressure, e.velocity, o.steps
    );
    // measured: rho 0.01503, p 0.00888, v 0.00492 in 1 201 steps (before h
    // was solved to 10⁻⁶: 0.01499, 0.00886, 0.00491)
    assert!(e.density < 0.0153, "{e:?}");
    assert!(e.pressure < 0.0093, "{e:?}");
    assert!(e.velocity < 0.0052, "{e:?}");
}
