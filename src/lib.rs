//! # sphgas
//!
//! Compressible-gas smoothed particle hydrodynamics after the seed paper on
//! boundary conditions for SPH gas dynamics. A step, in the paper's order
//! ([`sim`]): the cell list and pair lists ([`search`], with the seed's
//! search across periodic boundaries, eq. 26) → density and h, pressure and
//! sound speed ([`hydro`]'s density pass, [`eos`], eq. 10) → the rates of
//! eqs. 7–12 ([`hydro`]'s force pass, [`kernel`] eq. 6) → Δt of eqs. 22–24 →
//! the predicted state → rates again → the RK2 average of eqs. 13–21 → the
//! boundaries act ([`boundary`]: free, periodic, Morris and Monaghan walls,
//! recycle, inflow, outflow). A problem ([`problem`]: scenes, the Riemann
//! tube with its exact solution, the galactic disk) gives the initial
//! conditions and the measures; [`potential`] the external forces; [`io`]
//! the files; [`ffi`] the C ABI.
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
pub mod decomposition;
pub mod diagnostics;
pub mod domain;
pub mod eos;
pub mod error;
pub mod exact;
#[allow(unsafe_code)]
pub mod ffi;
pub mod hydro;
pub mod io;
pub mod kernel;
pub mod math;
pub mod memory;
pub mod parallel;
pub mod particles;
pub mod partition;
pub mod potential;
pub mod problem;
pub mod search;
pub mod sim;

pub use boundary::flow::ID_GENERATION;
pub use boundary::{Boundaries, BoundaryKind, InflowState, Repulsion};
pub use diagnostics::{Snapshot, Totals};
pub use domain::{Domain, Side};
pub use eos::IdealGas;
pub use error::{Error, ErrorKind, Result};
pub use hydro::{
    ConductivitySignal, ConductivitySwitch, DensityMethod, EnergyEquation, Formulation, Integrator,
    SchemeConfig, SmoothingRule, Viscosity, ViscositySwitch,
};
pub use kernel::{CubicSpline, Kernel, KernelKind, QuinticSpline, WendlandC2, WendlandC4};
pub use math::Vector;
pub use potential::{
    plummer, CentralPull, ExternalAcceleration, PointMass, Potential, PotentialComponent,
    QuasiIsothermalHalo, SphericalMass, Uniform,
};
pub use problem::{DiskReference, L1Errors, MemoryEstimate, RiemannReference, Scene};
pub use sim::{Relaxation, Sim, Simulation, StepInfo, TimestepLimiter, Timings};
