//! The scheme options beyond the seed (issue 12, §1), each off by default:
//! the Morris & Monaghan viscosity switch with Balsara's limiter, the
//! velocity signal of the artificial conductivity, the energy limiter of
//! the time step. Each is measured on top of the seed's energy equation
//! (eq. 8, `energy = "symmetric"`; the options were measured against it
//! before the default became the own-pressure form, tests/hard_cases.rs):
//! on Toro's test 3 (2 000 particles), on the seed tube (N = 1000, where
//! eq. 8 gives L1ρ 0.00744) and, for Balsara, on a Gresho vortex.
//! Thresholds are the measured values with a small margin.

use sphgas::{
    Boundaries, BoundaryKind, Domain, EnergyEquation, Error, IdealGas, Scene, SchemeConfig, Sim,
    Snapshot, Vector, Viscosity, ViscositySwitch,
};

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

/// The seed's energy equation, under every option measured here, on the
/// 1D default the options were measured against: the cubic spline at
/// η = 2 without the grad-h terms (the 1D default now has the quintic
/// spline at η = 1.0 with them).
const SEED_ENERGY: &str = "energy = \"symmetric\"\nkernel = \"cubic_spline\"\ngrad_h = false";

/// [`SEED_ENERGY`] and the `scheme` lines.
fn with_base(scheme: &str) -> String {
    format!("{SEED_ENERGY}\n{scheme}")
}

/// Toro 3 with [`with_base`]'s lines: the run's end state, or the error it
/// stopped with.
fn toro_3(scheme: &str) -> (Scene, Result<Snapshot, Error>) {
    let lines = with_base(scheme);
    let scene = Scene::from_toml(&TORO_3.replace("SCHEME", &lines)).unwrap();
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

/// Toro 3 must run with positive energy; returns (L1ρ over [0.1, 0.9], contact peak / p*).
fn toro_3_runs(scheme: &str) -> (f64, f64, Snapshot) {
    let (scene, end) = toro_3(scheme);
    let s = end.unwrap_or_else(|e| panic!("{scheme}: {e}"));
    assert!(s.internal_energy.iter().all(|&e| e > 0.0), "{scheme}");
    let peak = contact_peak(&scene, &s);
    let l1 = scene.riemann().unwrap().unwrap().l1(&s).density;
    println!("Toro 3 {scheme:?}: L1 rho {l1:.5}, peak {peak:.4} p*");
    (l1, peak, s)
}

/// The seed tube (examples/scenes/sod_seed_1d.toml, N = 1000) with
/// [`with_base`]'s lines: L1ρ over [−0.4, 0.4] and the end state.
fn seed_tube(scheme: &str) -> (f64, Snapshot) {
    let text = std::fs::read_to_string("examples/scenes/sod_seed_1d.toml").unwrap();
    assert!(!text.contains("[scheme]"));
    let scene = Scene::from_toml(&format!("{text}\n[scheme]\n{}\n", with_base(scheme))).unwrap();
    let mut sim = scene.build().unwrap();
    sim.advance_to(scene.t_end).unwrap();
    let s = sim.snapshot();
    let l1 = scene.riemann().unwrap().unwrap().l1(&s).density;
    println!("seed tube {scheme:?}: L1 rho {l1:.5}");
    (l1, s)
}

const MM: &str = "viscosity = { switch = \"morris_monaghan\" }";
const CD: &str = "viscosity = { switch = \"cullen_dehnen\" }";
const VELOCITY: &str = "conductivity_signal = \"velocity\"";

#[test]
fn the_new_keys_are_checked_and_named() {
    for (scheme, key) in [
        (
            "viscosity = { switch = \"morris_monaghan\", alpha_min = 2.0 }",
            "scheme.viscosity.alpha_min",
        ),
        (
            "viscosity = { switch = \"morris_monaghan\", alpha_min = -0.1 }",
            "scheme.viscosity.alpha_min",
        ),
        (
            "viscosity = { switch = \"morris_monaghan\", sigma = 0.0 }",
            "scheme.viscosity.sigma",
        ),
        (
            "viscosity = { switch = \"morris_monaghan\", alpha = 0.0 }",
            "scheme.viscosity.alpha",
        ),
        ("viscosity = { balsara = true }", "scheme.viscosity.balsara"),
        (
            "viscosity = { switch = \"cullen_dehnen\", sigma = -1.0 }",
            "scheme.viscosity.sigma",
        ),
        (
            "viscosity = { switch = \"cullen\" }",
            "unknown variant `cullen`",
        ),
        (
            "conductivity_signal = \"velocity\"",
            "scheme.conductivity_signal",
        ),
        (
            "conductivity = 1.0\nconductivity_signal = \"speed\"",
            "unknown variant `speed`",
        ),
        (
            "conductivity_switch = \"laplacian\"",
            "scheme.conductivity_switch",
        ),
        (
            "conductivity = 0.1\nconductivity_switch = \"laplacian\"\nconductivity_sigma = 0.0",
            "scheme.conductivity_sigma",
        ),
        (
            "conductivity = 0.1\nconductivity_switch = \"compression\"",
            "unknown variant `compression`",
        ),
        (
            "formulation = \"pressure_energy\"\nenergy = \"symmetric\"",
            "scheme.energy",
        ),
        (
            "formulation = \"pressure_energy\"\ngrad_h = true",
            "scheme.grad_h",
        ),
        (
            "formulation = \"pressure_energy\"\ndensity = \"continuity\"",
            "scheme.density",
        ),
        ("energy_limiter = 1.0", "scheme.energy_limiter"),
        ("energy_limiter = -0.5", "scheme.energy_limiter"),
    ] {
        let err = Scene::from_toml(&TORO_3.replace("SCHEME", scheme)).err();
        let msg = err.map(|e| e.to_string()).unwrap_or_default();
        assert!(msg.contains(key), "{scheme}: {msg:?}");
    }
}

/// The Gresho–Chan vortex (ρ = 1, γ = 5/3, v_φ peaking at 1 at r = 0.2, in
/// pressure balance) on a periodic n × n lattice of [0, 1]², run to `t`:
/// the mean α of the particles inside r = 0.4 (the vortex; the flow there
/// is steady shear, nothing to shock).
fn gresho_mean_alpha(n: usize, viscosity: Viscosity, t: f64) -> f64 {
    let mut b = Boundaries::<2>::default();
    for a in 0..2 {
        b.low[a] = BoundaryKind::Periodic;
        b.high[a] = BoundaryKind::Periodic;
    }
    let domain = Domain::new(Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1.0, 1.0)).unwrap();
    let gamma = 5.0 / 3.0;
    let scheme = SchemeConfig {
        viscosity,
        energy: EnergyEquation::Symmetric,
        ..SchemeConfig::default()
    };
    let mut sim = Sim::<2>::new(IdealGas::new(gamma).unwrap(), domain, b, scheme).unwrap();
    let dx = 1.0 / n as f64;
    for k in 0..n * n {
        let (x, y) = ((k % n) as f64 + 0.5, (k / n) as f64 + 0.5);
        let (x, y) = (x * dx - 0.5, y * dx - 0.5);
        let r = (x * x + y * y).sqrt();
        let (v, p) = if r < 0.2 {
            (5.0 * r, 5.0 + 12.5 * r * r)
        } else if r < 0.4 {
            (
                2.0 - 5.0 * r,
                9.0 + 12.5 * r * r - 20.0 * r + 4.0 * (5.0 * r).ln(),
            )
        } else {
            (0.0, 3.0 + 4.0 * 2.0f64.ln())
        };
        let (ex, ey) = if r > 0.0 { (-y / r, x / r) } else { (0.0, 0.0) };
        sim.add_gas(
            Vector::<2>::new(x + 0.5, y + 0.5),
            Vector::<2>::new(v * ex, v * ey),
            dx * dx,
            1.0,
            p / (gamma - 1.0),
        )
        .unwrap();
    }
    sim.advance_to(t).unwrap();
    let s = sim.snapshot();
    let alpha = &s.extra.iter().find(|(n, _)| n == "alpha").unwrap().1;
    let inside: Vec<f64> = (0..s.len())
        .filter(|&k| {
            let (x, y) = (s.x(k, 0) - 0.5, s.x(k, 1) - 0.5);
            x * x + y * y < 0.16
        })
        .map(|k| alpha[k])
        .collect();
    inside.iter().sum::<f64>() / inside.len() as f64
}

#[test]
fn balsara_keeps_alpha_low_in_the_gresho_vortex() {
    let mm = Viscosity {
        switch: ViscositySwitch::MorrisMonaghan,
        ..Viscosity::default()
    };
    let plain = gresho_mean_alpha(32, mm, 1.0);
    let balsara = gresho_mean_alpha(
        32,
        Viscosity {
            balsara: true,
            ..mm
        },
        1.0,
    );
    println!("Gresho mean alpha in r < 0.4: plain {plain:.4}, Balsara {balsara:.4}");
    // measured at t = 1 (α_min = 0.1, α starts at 1): plain 0.1278, Balsara
    // 0.1102; the limiter removes about 2/3 of what the lattice noise in ∇·v
    // adds above α_min.
    assert!(plain < 0.14, "{plain}");
    assert!(balsara - 0.1 < 0.5 * (plain - 0.1), "{balsara} vs {plain}");
}

#[test]
fn toro_3_runs_with_the_velocity_signal_and_is_sharper() {
    // measured: L1 rho 0.01585, peak 1.599 p* (pressure signal, α_u = 1:
    // 0.04313 and 1.0096, tests/hard_cases.rs): heat flows at the shock and in
    // the fan, not across the contact once it moves as one, so the contact
    // stays sharp and keeps part of its start-up blip.
    let (l1, peak, _) = toro_3_runs(&format!("conductivity = 0.5\n{VELOCITY}"));
    assert!(l1 < 0.0165, "{l1}");
    assert!(peak > 1.5 && peak < 1.65, "{peak}");
    // measured: L1 rho 0.01631, peak 1.429 p*
    let (l1, peak, _) = toro_3_runs(&format!("conductivity = 1.0\n{VELOCITY}"));
    assert!(l1 < 0.0170, "{l1}");
    assert!(peak < 1.47, "{peak}");
}

#[test]
fn the_velocity_signal_costs_little_on_the_seed_tube() {
    // measured: L1 rho 0.00829 (default 0.00744; pressure signal at α_u = 0.5: 0.0142)
    let (l1, _) = seed_tube(&format!("conductivity = 0.5\n{VELOCITY}"));
    assert!(l1 < 0.0086, "{l1}");
}

#[test]
fn the_switch_lowers_alpha_away_from_the_shock_of_the_seed_tube() {
    // measured: L1 rho 0.00758 (default 0.00744)
    let (l1, s) = seed_tube(MM);
    assert!(l1 < 0.0078, "{l1}");
    let alpha = &s.extra.iter().find(|(n, _)| n == "alpha").unwrap().1;
    let (mut at_shock, mut ahead) = (0.0f64, 0.0f64);
    for (k, &a) in alpha.iter().enumerate() {
        let x = s.x(k, 0);
        if x > 0.4 {
            ahead = ahead.max(a); // undisturbed gas, at rest since t = 0
        } else if x > 0.0 {
            at_shock = at_shock.max(a);
        }
    }
    println!("seed tube alpha: max {at_shock:.4} behind x = 0.4, {ahead:.4} ahead");
    assert!(at_shock > 0.5, "{at_shock}");
    assert!(ahead < 0.11, "{ahead}");
}

#[test]
fn toro_3_runs_with_the_switch_and_the_velocity_signal() {
    // measured: L1 rho 0.01655, peak 1.4035 p*, the same to four digits
    // with h solved to 10⁻⁹, so these are the scheme's. (With h solved to
    // 10⁻³, which let h lag the density and jump, it was 0.01840 and
    // 1.274 p*: the lag smoothed the contact's blip and blurred the rest.)
    let (l1, peak, _) = toro_3_runs(&format!("conductivity = 1.0\n{VELOCITY}\n{MM}"));
    assert!(l1 < 0.0170, "{l1}");
    assert!(peak < 1.45, "{peak}");
}

#[test]
fn the_energy_limiter_cannot_save_the_seed_energy_equation_on_toro_3() {
    // At t = 0 the gas is at rest, so dE/dt = 0 and the limiter sees
    // nothing; the cold particle at the contact goes negative within the
    // first step's second stage. With the equation as an ODE it does so at
    // t ≈ 9e-7 for any Δt (measured with courant = 0.003), so no limit on Δt
    // can keep it positive.
    match toro_3("energy_limiter = 0.5").1 {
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
fn cullen_dehnen_runs_the_tubes_and_keeps_alpha_low_in_the_gresho_vortex() {
    let cd = Viscosity {
        switch: ViscositySwitch::CullenDehnen,
        ..Viscosity::default()
    };
    let vortex = gresho_mean_alpha(32, cd, 1.0);
    println!("Gresho mean alpha in r < 0.4, Cullen-Dehnen: {vortex:.4}");
    // measured: 0.1005, with α_min = 0.1 (Morris–Monaghan: 0.1278)
    assert!(vortex < 0.105, "{vortex}");
    // measured: L1 rho 0.00773 (default 0.00744)
    let (l1, s) = seed_tube(CD);
    assert!(l1 < 0.0080, "{l1}");
    let alpha = &s.extra.iter().find(|(n, _)| n == "alpha").unwrap().1;
    let max = alpha.iter().copied().fold(0.0, f64::max);
    println!("seed tube, Cullen-Dehnen: max alpha {max:.4}");
    // measured: 0.509 at t = 0.3 (α_loc scales with the shock's strength)
    assert!(max > 0.45 && max < 0.6, "{max}");
    assert!(
        s.extra.iter().all(|(n, _)| n != "div_v"),
        "div_v is not written out"
    );
    // measured: L1 rho 0.01594, peak 1.579 p*, the same with h solved to
    // 10⁻⁹ (h solved to 10⁻³, lagging: 0.01853, 1.424 p*)
    let (l1, peak, _) = toro_3_runs(&format!("conductivity = 0.5\n{VELOCITY}\n{CD}"));
    assert!(l1 < 0.0165, "{l1}");
    assert!(peak < 1.62, "{peak}");
}

#[test]
fn the_options_are_bit_identical_for_one_and_two_threads() {
    let scheme = format!(
        "conductivity = 0.5\n{VELOCITY}\nconductivity_switch = \"laplacian\"\nenergy_limiter = 0.5\n{CD}"
    );
    bit_identical_for_one_and_two_threads(&scheme, ",alpha,alpha_u");
    bit_identical_for_one_and_two_threads("formulation = \"pressure_energy\"", ",h");
}

/// The seed tube at 8 000 particles (large enough for the parallel path)
/// with the `scheme` lines, to t = 0.02: the CSV output with 1 and 2
/// threads, byte for byte; its header ends with `last_columns`.
fn bit_identical_for_one_and_two_threads(scheme: &str, last_columns: &str) {
    let text = std::fs::read_to_string("examples/scenes/sod_seed_1d.toml").unwrap();
    let csv = |threads: usize| {
        let mut s = Scene::from_toml(&format!("{text}\n[scheme]\n{scheme}\n")).unwrap();
        s.set_particle_count(8000).unwrap();
        s.set_t_end(0.02).unwrap();
        let mut sim = s.build().unwrap();
        sim.set_threads(threads).unwrap();
        sim.advance_to(s.t_end).unwrap();
        let mut out = Vec::new();
        sphgas::io::write_csv(&mut out, &sim.snapshot(), &Default::default()).unwrap();
        out
    };
    let one = csv(1);
    assert!(std::str::from_utf8(&one)
        .unwrap()
        .lines()
        .find(|l| !l.starts_with('#'))
        .unwrap()
        .ends_with(last_columns));
    assert!(
        one == csv(2),
        "{scheme}: CSV output differs between 1 and 2 threads"
    );
}

/// Price's (2008) conductivity switch on the seed tube with the default
/// scheme (not the seed's energy equation): α_u rises at the start-up
/// discontinuity and stays only where u jumps (the contact, the shock);
/// in the rarefaction and the undisturbed gas it has decayed to nothing by
/// t = 0.3. The tube still pays for the start-up's conduction: L1ρ
/// 0.00604 against the default's 0.00477 (conductivity 0.05 everywhere:
/// 0.00615).
#[test]
fn the_conductivity_switch_conducts_only_at_the_contact_and_the_shock() {
    let text = std::fs::read_to_string("examples/scenes/sod_seed_1d.toml").unwrap();
    let lines = "conductivity = 0.1\nconductivity_switch = \"laplacian\"";
    let scene = Scene::from_toml(&format!("{text}\n[scheme]\n{lines}\n")).unwrap();
    let mut sim = scene.build().unwrap();
    sim.advance_to(scene.t_end).unwrap();
    let s = sim.snapshot();
    let (_, alpha_u) = s
        .extra
        .iter()
        .find(|(name, _)| name == "alpha_u")
        .expect("an alpha_u column");
    let (mut smooth, mut jumps) = (0.0f64, 0.0f64);
    assert_eq!(alpha_u.len(), s.len());
    for (k, &a) in alpha_u.iter().enumerate() {
        let x = s.x(k, 0);
        // measured: the contact at x ≈ 0.17, the shock at ≈ 0.25; the
        // rarefaction spans [−0.39, −0.01]
        if (-0.45..0.1).contains(&x) || x > 0.32 {
            smooth = smooth.max(a);
        } else {
            jumps = jumps.max(a);
        }
    }
    // measured: 1.3e-4 and 0.048
    println!("alpha_u: smooth flow {smooth:.3e}, contact and shock {jumps:.3e}");
    assert!(smooth < 5e-4, "{smooth}");
    assert!(jumps > 0.03, "{jumps}");
    assert!(alpha_u.iter().all(|&a| (0.0..=0.1).contains(&a)));
    let l1 = scene.riemann().unwrap().unwrap().l1(&s).density;
    // measured: 0.00604
    assert!(l1 < 0.0062, "{l1}");
}
