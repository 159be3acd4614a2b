//! Hooks for host codes: a body force on the gas (`ExternalAcceleration`)
//! and a smoothing length given directly (`SchemeConfig::smoothing_length`).

use sphgas::{
    Boundaries, BoundaryKind, Domain, Error, ExternalAcceleration, IdealGas, SchemeConfig, Sim,
    SmoothingRule, Uniform, Vector,
};

fn gas() -> IdealGas {
    IdealGas::new(1.4).unwrap()
}

fn unit_box() -> Domain<1> {
    Domain::new(Vector::<1>::new(0.0), Vector::<1>::new(1.0)).unwrap()
}

/// A uniform gas at rest on a periodic 1D lattice: no pressure gradient.
fn uniform_periodic(n: usize, scheme: SchemeConfig) -> Sim<1> {
    let mut b = Boundaries::<1>::default();
    b.low[0] = BoundaryKind::Periodic;
    b.high[0] = BoundaryKind::Periodic;
    let mut sim = Sim::<1>::new(gas(), unit_box(), b, scheme).unwrap();
    let dx = 1.0 / n as f64;
    for i in 0..n {
        let x = (i as f64 + 0.5) * dx;
        sim.add_gas(Vector::<1>::new(x), Vector::<1>::zeros(), dx, 1.0, 2.5)
            .unwrap();
    }
    sim
}

#[test]
fn constant_acceleration_gives_v_equal_g_t() {
    let g = -9.81;
    let mut sim = uniform_periodic(200, SchemeConfig::default());
    sim.set_external_acceleration(Some(Box::new(Uniform(Vector::<1>::new(g)))));
    sim.advance_to(0.05).unwrap();
    assert!(sim.steps() > 3);
    let t = sim.time();
    assert_eq!(t, 0.05);
    let p = sim.particles();
    for i in 0..sim.gas_count() {
        let v = p.velocity[i][0];
        assert!(
            (v - g * t).abs() <= 1e-9 * (g * t).abs(),
            "particle {i}: v = {v}, g t = {}",
            g * t
        );
        assert!((p.density[i] - 1.0).abs() < 1e-9);
    }
}

/// A force that records the times it is evaluated at.
struct Recorder(std::sync::Arc<std::sync::Mutex<Vec<f64>>>);
impl ExternalAcceleration<1> for Recorder {
    fn accelerations(&mut self, time: f64, position: &[Vector<1>], out: &mut [Vector<1>]) {
        assert_eq!(position.len(), out.len());
        assert!(out.iter().all(|a| a[0] == 0.0), "zeroed before the call");
        self.0.lock().unwrap().push(time);
    }
}

#[test]
fn evaluated_at_both_stage_times_and_removable() {
    let times = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let mut sim = uniform_periodic(50, SchemeConfig::default());
    sim.set_external_acceleration(Some(Box::new(Recorder(times.clone()))));
    let info = sim.step().unwrap();
    assert_eq!(*times.lock().unwrap(), vec![0.0, info.dt]);
    sim.set_external_acceleration(None);
    sim.step().unwrap();
    assert_eq!(times.lock().unwrap().len(), 2);
}

struct NanAt(f64);
impl ExternalAcceleration<1> for NanAt {
    fn accelerations(&mut self, _time: f64, position: &[Vector<1>], out: &mut [Vector<1>]) {
        for (x, a) in position.iter().zip(out) {
            if x[0] > self.0 {
                a[0] = f64::NAN;
            }
        }
    }
}

#[test]
fn non_finite_acceleration_is_unstable_and_keeps_the_state() {
    let mut sim = uniform_periodic(50, SchemeConfig::default());
    sim.prepare().unwrap();
    let before = sim.snapshot();
    let last = (0..sim.gas_count())
        .max_by(|&a, &b| sim.particles().position[a][0].total_cmp(&sim.particles().position[b][0]))
        .unwrap();
    let last_id = sim.particles().id[last];
    sim.set_external_acceleration(Some(Box::new(NanAt(0.985))));
    match sim.step().unwrap_err() {
        Error::Unstable {
            particle, quantity, ..
        } => {
            assert_eq!(quantity, "external_acceleration");
            assert_eq!(particle, Some(last_id));
        }
        e => panic!("unexpected {e}"),
    }
    assert_eq!(sim.snapshot(), before);
    assert_eq!(sim.steps(), 0);
}

#[test]
fn a_given_smoothing_length_is_used_for_every_particle() {
    let scheme = SchemeConfig {
        smoothing: SmoothingRule::Fixed,
        smoothing_length: Some(0.0123),
        ..SchemeConfig::default()
    };
    let mut sim = uniform_periodic(40, scheme);
    sim.step().unwrap();
    assert!(sim
        .particles()
        .smoothing_length
        .iter()
        .all(|&h| h == 0.0123));
    // A given h with adaptive smoothing is a contradiction.
    let adaptive = SchemeConfig {
        smoothing_length: Some(0.0123),
        ..SchemeConfig::default()
    };
    let err = Sim::<1>::new(gas(), unit_box(), Boundaries::default(), adaptive)
        .err()
        .unwrap();
    assert!(err.to_string().contains("scheme.smoothing_length"), "{err}");
}
