//! Helpers shared by the integration tests.
#![allow(dead_code)]

use sphgas::{L1Errors, Scene, Simulation, Totals};

pub const SOD_1D: &str = include_str!("../../examples/scenes/sod_seed_1d.toml");
pub const SOD_1D_PAPER: &str = include_str!("../../examples/scenes/sod_seed_1d_paper.toml");
pub const SOD_2D: &str = include_str!("../../examples/scenes/sod_seed_2d.toml");

/// What a finished run is judged by.
pub struct Outcome {
    pub l1: Option<L1Errors>,
    pub start: Totals,
    pub end: Totals,
    pub steps: u64,
    pub sim: Box<dyn Simulation>,
}

pub fn scene(text: &str, particles: Option<usize>) -> Scene {
    let mut s = Scene::from_toml(text).expect("scene parses");
    if let Some(n) = particles {
        s.set_particle_count(n).unwrap();
    }
    s
}

/// Run a scene to its t_end.
pub fn run(scene: &Scene) -> Outcome {
    let mut sim = scene.build().expect("scene builds");
    sim.prepare().unwrap();
    let start = sim.totals();
    sim.advance_to(scene.t_end).expect("run is stable");
    let l1 = scene.riemann().unwrap().map(|r| r.l1(&sim.snapshot()));
    Outcome {
        l1,
        start,
        end: sim.totals(),
        steps: sim.steps(),
        sim,
    }
}

pub fn relative_energy_drift(o: &Outcome) -> f64 {
    (o.end.energy() - o.start.energy()).abs() / o.start.energy()
}

/// The CSV bytes of `text` run with about `particles` particles to
/// `t_end` on `threads` threads (for the determinism checks).
pub fn csv_after(text: &str, particles: usize, t_end: f64, threads: usize) -> Vec<u8> {
    let mut s = scene(text, Some(particles));
    s.set_t_end(t_end).unwrap();
    let mut sim = s.build().unwrap();
    sim.set_threads(threads).unwrap();
    sim.advance_to(s.t_end).unwrap();
    let mut out = Vec::new();
    sphgas::io::write_csv(&mut out, &sim.snapshot(), &Default::default()).unwrap();
    out
}

/// The path of test `name` of the module `module` (its `module_path!()`)
/// in the test binary, as `--exact` wants it: without the crate's name.
pub fn test_path(module: &str, name: &str) -> String {
    let module = module.split_once("::").map_or("", |(_, m)| m);
    format!("{module}::{name}")
}
