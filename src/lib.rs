//! # sphgas
//!
//! Compressible-gas smoothed particle hydrodynamics after the seed paper on
//! boundary conditions for SPH gas dynamics: cubic-spline kernel (eq. 6),
//! continuity or summation density (eq. 7), energy and momentum with Monaghan
//! artificial viscosity (eqs. 8–12), the two-stage Runge–Kutta of eqs. 13–21
//! and the time step of eqs. 22–24; Morris walls, periodic and free boundaries;
//! and an exact Riemann solver to measure errors against.
//!
//! ```no_run
//! let scene = sphgas::Scene::from_file("examples/scenes/sod_seed_1d.toml".as_ref()).unwrap();
//! let mut sim = scene.build().unwrap();
//! sim.advance_to(scene.t_end).unwrap();
//! println!("{} gas particles at t = {}", sim.gas_count(), sim.time());
//! ```

// Index loops over axes read like the equations they implement.
#![allow(clippy::needless_range_loop)]
// The engine is safe Rust; `unsafe` lives only in the C boundary (`ffi`).
#![deny(unsafe_code)]

pub mod boundary;
pub mod config;
pub mod diagnostics;
pub mod disk;
pub mod eos;
pub mod error;
pub mod exact;
#[allow(unsafe_code)]
pub mod ffi;
pub mod io;
pub mod kernel;
pub mod math;
pub mod neighbours;
pub mod pairs;
pub mod parallel;
pub mod particles;
pub mod potential;
pub mod scene;
pub mod scheme;
pub mod sim;

pub use boundary::{Boundaries, BoundaryKind, InflowState, Repulsion, Side};
pub use config::{DensityMethod, EnergyEquation, Integrator, SchemeConfig, SmoothingRule};
pub use diagnostics::{riemann_l1, L1Errors, Snapshot, Totals};
pub use error::{Error, Result};
pub use kernel::{CubicSpline, Kernel, KernelKind, WendlandC2};
pub use math::Vector;
pub use potential::{
    plummer, CentralPull, ExternalAcceleration, PointMass, Potential, PotentialComponent,
    QuasiIsothermalHalo, SphericalMass, Uniform,
};
pub use scene::Scene;
pub use sim::{Sim, Simulation, StepInfo, TimestepLimiter};
