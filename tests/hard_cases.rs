//! The hard-case suite (`sphgas suite`, src/problem/suite.rs) at its quick
//! tier. The library's default scheme is still the seed's energy equation
//! with a constant viscosity, which stops at the first step of the strong
//! shocks (the first test says which). The cases run with [`CANDIDATE`],
//! the best-measured scheme that survives them all (docs/validation.md has
//! the candidates): every case runs to t_end; the measures that meet the
//! suite's criterion must keep meeting it; those that do not yet are held
//! to the measured value with a small margin, so that they cannot get worse
//! unnoticed. Then the remedies one at a time on Toro's test 3.

use sphgas::problem::suite::{self, Outcome, Tier};
use sphgas::Error;

/// The own-pressure energy equation with the Morris–Monaghan viscosity
/// switch and Balsara's limiter: every case runs to its end with it.
const CANDIDATE: &str = "energy = \"asymmetric\"
viscosity.switch = \"morris_monaghan\"
viscosity.balsara = true";

/// A quick case with `scheme` overrides (default [`CANDIDATE`]), on one
/// thread (the result does not depend on it; the tests run side by side).
fn outcome(name: &str, scheme: Option<&str>) -> Outcome {
    let scheme = scheme.or(Some(CANDIDATE));
    let o = suite::case(name)
        .unwrap()
        .run(Tier::Quick, scheme, Some(1))
        .unwrap();
    for m in &o.measures {
        println!("{name}: {} = {:.5e} ({})", m.name, m.value, m.criterion);
    }
    o
}

fn value(o: &Outcome, name: &str) -> f64 {
    o.measures
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("{}: no measure {name:?}", o.case))
        .value
}

/// The case ran to t_end and these measures meet the suite's criteria.
#[track_caller]
fn assert_passes(o: &Outcome, names: &[&str]) {
    assert!(o.error.is_none(), "{}: {:?}", o.case, o.error);
    assert_eq!(o.time, o.t_end, "{}", o.case);
    for name in names {
        let m = o.measures.iter().find(|m| m.name == *name).unwrap();
        assert!(
            m.passed(),
            "{}: {name} = {} ({})",
            o.case,
            m.value,
            m.criterion
        );
    }
}

/// A measure that does not meet the suite's criterion yet stays in [lo, hi].
#[track_caller]
fn assert_between(o: &Outcome, name: &str, lo: f64, hi: f64) {
    let v = value(o, name);
    assert!(
        (lo..=hi).contains(&v),
        "{}: {name} = {v}, want [{lo}, {hi}]",
        o.case
    );
}

#[test]
fn the_default_scheme_stops_at_the_strong_shocks_and_says_where() {
    // measured: Toro 3 and Woodward–Colella at t = 0 (the cold particle at
    // the jump), Sedov at t = 0, LeBlanc at t = 0.1106, the free tube at 1.430.
    for (name, t_max) in [
        ("toro_3", 0.0),
        ("woodward_colella", 0.0),
        ("sedov_2d", 0.0),
        ("leblanc", 0.12),
        ("seed_tube_free", 1.44),
    ] {
        let scene = suite::case(name).unwrap().scene(Tier::Quick, None).unwrap();
        let mut sim = scene.build().unwrap();
        match sim.advance_to(scene.t_end) {
            Err(Error::Unstable { time, quantity, .. }) => {
                assert!(time <= t_max, "{name}: {time}");
                assert_eq!(quantity, "internal_energy", "{name}");
            }
            other => panic!("{name}: expected the named unstable step, got {other:?}"),
        }
    }
}

#[test]
fn toro_1() {
    // measured: L1(ρ) 0.001899
    let o = outcome("toro_1", None);
    assert_passes(&o, &["L1(ρ)"]);
    assert!(value(&o, "L1(ρ)") < 0.00195);
}

#[test]
fn toro_2() {
    // measured: L1(ρ) 0.001225, centre ρ 0.02251 (ρ* 0.02185), min e 0.2058
    let o = outcome("toro_2", None);
    assert_passes(&o, &["L1(ρ)", "centre ρ", "min e"]);
    assert!(value(&o, "L1(ρ)") < 0.00128);
}

#[test]
fn toro_3() {
    // measured: L1(ρ) 0.01969, contact peak 1.804 p*
    let o = outcome("toro_3", None);
    assert_passes(&o, &[]);
    assert_between(&o, "L1(ρ)", 0.0, 0.0203);
    assert_between(&o, "max p / p* at the contact", 1.0, 1.85);
}

#[test]
fn leblanc() {
    // measured: shock x 8.150 (7.975), e overshoot 1.150 e*
    let o = outcome("leblanc", None);
    assert_passes(&o, &["max e / e* (right)"]);
    assert_between(&o, "shock x", 7.975, 8.17);
}

#[test]
fn woodward_colella() {
    // measured: ρ_max 7.22 at x 0.7653 (published ≈ 6 at ≈ 0.78)
    let o = outcome("woodward_colella", None);
    assert_passes(&o, &["x of ρ_max"]);
    assert_between(&o, "ρ_max", 6.0, 7.4);
}

#[test]
fn noh_1d() {
    // measured: plateau 4.000, shock r 0.2013, wall-heating dip 0.5645
    let o = outcome("noh_1d", None);
    assert_passes(&o, &["plateau ρ", "shock r"]);
    assert_between(&o, "min ρ / exact inside r_s/2", 0.54, 1.0);
}

#[test]
fn noh_2d() {
    // measured: plateau 14.63 (16), shock r 0.2116, dip 0.3463
    let o = outcome("noh_2d", None);
    assert_passes(&o, &["shock r"]);
    assert_between(&o, "plateau ρ", 14.5, 16.8);
}

#[test]
fn noh_3d() {
    // measured at 30³: plateau 24.3 (64) — far from resolved; no shock
    // found at the level of the exact jump.
    let o = outcome("noh_3d", None);
    assert_passes(&o, &[]);
    assert_between(&o, "plateau ρ", 23.5, 67.2);
}

#[test]
fn sedov_2d() {
    // measured: shock r 0.3709 (0.3649), |ΔE|/E 2.215e-4, Δt ratio 0.5448
    let o = outcome("sedov_2d", None);
    assert_passes(&o, &["shock r", "late min Δt / max Δt"]);
    assert_between(&o, "|ΔE| / E", 0.0, 2.4e-4);
}

#[test]
fn sedov_3d() {
    // measured at 20³: shock r 0.3813 (0.3475), |ΔE|/E 2.769e-4
    let o = outcome("sedov_3d", None);
    assert_passes(&o, &["late min Δt / max Δt"]);
    assert_between(&o, "shock r", 0.3475, 0.385);
    assert_between(&o, "|ΔE| / E", 0.0, 2.9e-4);
}

#[test]
fn kelvin_helmholtz() {
    // measured: the mode grows 2.183× (default), 1.178× (the seed's
    // scheme) by t = 1.5 at 7 556 particles
    let o = outcome("kelvin_helmholtz", None);
    assert_passes(&o, &[]);
    assert_between(&o, "max mode amplitude / seed", 2.0, f64::INFINITY);
    let seed = outcome("kelvin_helmholtz_seed", None);
    assert_passes(&seed, &[]);
    assert!(value(&o, "max mode amplitude / seed") > value(&seed, "max mode amplitude / seed"));
}

#[test]
fn gresho() {
    // measured: L1(v_φ) 0.2229, 0.1966, 0.1710 at 32², 45², 64²
    let o = outcome("gresho", None);
    assert_passes(&o, &["order N = 1024 → 2025", "order N = 2025 → 4096"]);
    assert_between(&o, "L1(v_φ) at N = 4096", 0.0, 0.176);
}

#[test]
fn square() {
    // measured: pressure scatter 0.1118, 0.8984 of the square inside
    let o = outcome("square", None);
    assert_passes(&o, &[]);
    assert_between(&o, "pressure scatter σ_p / p", 0.0, 0.115);
    assert_between(&o, "square's particles still inside it", 0.88, 1.0);
}

#[test]
fn seed_tube_free() {
    // measured: 0.988, 0.894, 0.707, 0.454 of the mass in the box
    let o = outcome("seed_tube_free", None);
    assert_passes(&o, &[]);
    for (t, m) in [("0.5", 0.988), ("1", 0.894), ("1.6", 0.707), ("2.2", 0.454)] {
        let v = value(&o, &format!("mass in box at t = {t}"));
        assert!((v - m).abs() < 0.003, "t = {t}: {v}");
    }
}

/// The seed's energy equation and constant viscosity (the scheme before
/// issue 12).
const SEED_ENERGY: &str = "energy = \"symmetric\"\nviscosity.switch = \"none\"";

#[test]
fn toro_3_breaks_the_seed_energy_equation_at_the_first_step() {
    let scene = suite::case("toro_3")
        .unwrap()
        .scene(Tier::Quick, Some(SEED_ENERGY))
        .unwrap();
    let mut sim = scene.build().unwrap();
    match sim.advance_to(scene.t_end) {
        Err(Error::Unstable { time, quantity, .. }) => {
            assert_eq!(time, 0.0);
            assert_eq!(quantity, "internal_energy");
        }
        other => panic!("expected the named unstable step, got {other:?}"),
    }
}

#[test]
fn conductivity_removes_the_pressure_blip_at_toro_3s_contact() {
    for (scheme, l1_max, peak_max) in [
        // measured: peak 1.0096 p*, L1 ρ 0.04313
        (
            "energy = \"symmetric\"\nviscosity.switch = \"none\"\nconductivity = 1.0",
            0.045,
            1.02,
        ),
        // measured: peak 1.0145 p*, L1 ρ 0.03554
        ("energy = \"asymmetric\"\nconductivity = 0.5", 0.037, 1.025),
    ] {
        let o = outcome("toro_3", Some(scheme));
        assert_passes(&o, &["max p / p* at the contact"]);
        assert!(
            value(&o, "max p / p* at the contact") < peak_max,
            "{scheme}"
        );
        assert!(value(&o, "L1(ρ)") < l1_max, "{scheme}");
    }
}
