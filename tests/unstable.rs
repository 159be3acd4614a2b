//! An unstable step stops with the particle, the quantity and the time, and
//! keeps the last good state.

use sphgas::{Boundaries, Domain, Error, IdealGas, SchemeConfig, Sim, Vector};

/// A cold gas in fast homologous expansion (v = 10 x, c ≈ 1e-3): the time step
/// of eqs. 22–24 follows the sound speed, not the flow, so the first step
/// drives the internal energy negative.
fn expanding_cold_gas() -> Sim<1> {
    let mut sim = Sim::<1>::new(
        IdealGas::new(5.0 / 3.0).unwrap(),
        Domain::new(Vector::<1>::new(-1.0), Vector::<1>::new(1.0)).unwrap(),
        Boundaries::default(),
        SchemeConfig::default(),
    )
    .unwrap();
    let n = 100;
    let dx = 2.0 / n as f64;
    for i in 0..n {
        let x = -1.0 + (i as f64 + 0.5) * dx;
        sim.add_gas(
            Vector::<1>::new(x),
            Vector::<1>::new(10.0 * x),
            dx,
            1.0,
            1e-6,
        )
        .unwrap();
    }
    sim
}

#[test]
fn negative_energy_is_refused_and_the_state_kept() {
    let mut sim = expanding_cold_gas();
    sim.prepare().unwrap();
    let before = sim.snapshot();
    let err = sim.step().unwrap_err();
    match &err {
        Error::Unstable {
            time,
            particle,
            quantity,
            value,
        } => {
            assert_eq!(*time, 0.0);
            assert_eq!(*quantity, "internal_energy");
            assert!(*value <= 0.0 || !value.is_finite());
            assert!(particle.is_some_and(|p| p < 100), "{particle:?}");
        }
        other => panic!("expected Unstable, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("internal_energy") && msg.contains("t = 0"),
        "{msg}"
    );
    // The last good state is still there, unchanged.
    assert_eq!(sim.time(), 0.0);
    assert_eq!(sim.steps(), 0);
    assert_eq!(sim.snapshot(), before);
}

#[test]
fn stepping_an_empty_simulation_is_refused() {
    let mut sim = Sim::<2>::new(
        IdealGas::new(1.4).unwrap(),
        Domain::new(Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1.0, 1.0)).unwrap(),
        Boundaries::default(),
        SchemeConfig::default(),
    )
    .unwrap();
    assert!(matches!(sim.step(), Err(Error::NotReady(_))));
}

#[test]
fn bad_particles_are_refused_and_change_nothing() {
    let mut sim = expanding_cold_gas();
    let n = sim.gas_count();
    let x = Vector::<1>::new(0.0);
    let v = Vector::<1>::zeros();
    assert!(sim.add_gas(x, v, -1.0, 1.0, 1.0).is_err());
    assert!(sim.add_gas(x, v, 1.0, 0.0, 1.0).is_err());
    assert!(sim.add_gas(x, v, 1.0, 1.0, f64::NAN).is_err());
    assert!(sim
        .add_gas(Vector::<1>::new(f64::INFINITY), v, 1.0, 1.0, 1.0)
        .is_err());
    assert_eq!(sim.gas_count(), n);
}
