//! Problems: a problem is initial conditions, a reference and the measures a
//! run of it is judged by — the same for the tests, `run` and `watch`.
//! [`scene`] reads a TOML scene into initial conditions and a reference;
//! [`riemann`] is the shock tube against its exact solution (L1 errors);
//! [`disk`] the seed's galactic gas disk (eq. 28) with its angular momentum
//! and the mass it keeps; [`blast`] the set-ups of Sedov's blast and Noh's
//! implosion on a lattice and their radial measures; [`vortex`] the
//! Gresho–Chan vortex and its L1 of v_φ; [`kelvin_helmholtz`] the shear
//! layers of McNally et al. and the growth of their seeded mode; [`square`]
//! the dense square in pressure equilibrium, its pressure scatter and its
//! corners; [`suite`] the hard cases with their measures and criteria.

pub mod blast;
pub mod disk;
pub mod kelvin_helmholtz;
pub mod riemann;
pub mod scene;
pub mod square;
pub mod suite;
pub mod vortex;

pub use blast::RadialReference;
pub use disk::{DiskReference, DiskTotals};
pub use kelvin_helmholtz::KelvinHelmholtz;
pub use riemann::{L1Errors, RiemannReference};
pub use scene::{MemoryEstimate, Scene};
pub use square::Square;
pub use vortex::{GreshoReference, RadialBin};
