//! The kick–drift–kick leapfrog (`integrator = "kdk"`) on the seed tube:
//! one force evaluation a step, RK2's accuracy at the same Courant number,
//! and the same accuracy at twice the step; total energy conserved to
//! round-off (the compatible energy update); the same bytes for one and
//! two threads.

use crate::common::*;

/// The seed's RK2 at the default Courant number.
fn rk2() -> String {
    format!("{SOD_1D}\n[scheme]\nintegrator = \"rk2\"\n")
}

fn leapfrog(courant: f64) -> String {
    format!("{SOD_1D}\n[scheme]\nintegrator = \"kdk\"\ncourant = {courant}\n")
}

fn per_step(o: &Outcome, count: u64) -> f64 {
    count as f64 / o.steps as f64
}

#[test]
fn the_leapfrog_matches_rk2_on_the_seed_tube_with_one_force_evaluation_a_step() {
    let rk2 = run(&scene(&rk2(), None));
    let kdk = run(&scene(&leapfrog(0.3), None));
    let (a, b) = (rk2.l1.unwrap(), kdk.l1.unwrap());
    let evaluations = per_step(&kdk, kdk.sim.timings().force_evaluations);
    println!(
        "RK2 L1 {:.5} {:.5} {:.5} ({} steps, {:.2} evaluations a step); KDK {:.5} {:.5} {:.5} ({} steps, {evaluations:.3})",
        a.density, a.pressure, a.velocity, rk2.steps,
        per_step(&rk2, rk2.sim.timings().force_evaluations),
        b.density, b.pressure, b.velocity, kdk.steps
    );
    // The same Δt criteria: the step counts agree to two (2 352 and 2 354
    // measured with the 1D default, 1 801 and 1 802 with the cubic spline;
    // the energies, and so the sound speeds, differ in the last digits).
    assert!(
        rk2.steps.abs_diff(kdk.steps) <= 2,
        "{} {}",
        rk2.steps,
        kdk.steps
    );
    assert_eq!(rk2.sim.timings().force_evaluations, 2 * rk2.steps);
    // Measured: 1.001 (one evaluation a step, and one more for the first;
    // the rows are reordered between a drift and its evaluation, with the
    // rates; a wall reflection would add one).
    assert!(
        evaluations < 1.002,
        "{evaluations} force evaluations a step"
    );
    // Measured: KDK 0.00479 0.00235 0.00132 against RK2's 0.00480 0.00236
    // 0.00133 (the cubic spline, the 1D default before: 0.00763 0.00343
    // 0.00188 against 0.00764 0.00343 0.00189).
    assert!(b.density < 0.00484 && b.pressure < 0.00238 && b.velocity < 0.00134);
    assert!((b.density - a.density).abs() < 0.02 * a.density);
    let de = relative_energy_drift(&kdk);
    println!(
        "KDK energy drift {de:e}, RK2 {:e}",
        relative_energy_drift(&rk2)
    );
    // Measured: 9.2e-15, round-off, with the compatible energy update (the
    // default); 6.2e-7 with the mean of the two dE/dt (RK2: 8.3e-7).
    assert!(de < 3e-14, "energy drift {de:e}");
}

#[test]
fn the_leapfrog_keeps_its_accuracy_at_twice_the_courant_number() {
    let kdk = run(&scene(&leapfrog(0.6), None));
    let e = kdk.l1.unwrap();
    let de = relative_energy_drift(&kdk);
    println!(
        "KDK courant 0.6: L1 {:.5} {:.5} {:.5}, {} steps, energy drift {de:e}",
        e.density, e.pressure, e.velocity, kdk.steps
    );
    // Measured: 1 177 steps (RK2 at 0.3: 2 352), L1 0.00480 0.00237
    // 0.00135, the energy drift 6.3e-15 (the cubic spline: 901 steps, L1
    // 0.00764 0.00345 0.00190, 1.1e-14; with the mean of the two dE/dt
    // instead of the compatible update, second order in Δt: 8.2e-6, 6.2e-7
    // at 0.3).
    assert!(kdk.steps < 1182);
    assert!(e.density < 0.00485 && e.pressure < 0.00240 && e.velocity < 0.00137);
    assert!(de < 3e-14, "energy drift {de:e}");
}

#[test]
fn the_leapfrog_gives_the_same_bytes_for_one_and_two_threads() {
    let text = format!("{SOD_2D}\n[scheme]\nintegrator = \"kdk\"\n");
    let csv = |threads: usize| csv_after(&text, 8000, 0.03, threads);
    let one = csv(1);
    assert!(one.len() > 100_000);
    assert!(one == csv(2), "CSV output differs between 1 and 2 threads");
}
