//! Problems: a problem is initial conditions, a reference and the measures a
//! run of it is judged by — the same for the tests, `run` and `watch`.
//! [`scene`] reads a TOML scene into initial conditions and a reference;
//! [`riemann`] is the shock tube against its exact solution (L1 errors);
//! [`disk`] the seed's galactic gas disk (eq. 28) with its angular momentum
//! and the mass it keeps; [`blast`] the set-ups of Sedov's blast and Noh's
//! implosion on a lattice and their radial measures; [`suite`] the hard
//! cases with their measures and criteria.

pub mod blast;
pub mod disk;
pub mod riemann;
pub mod scene;
pub mod suite;

pub use blast::RadialReference;
pub use disk::{DiskReference, DiskTotals};
pub use riemann::{L1Errors, RiemannReference};
pub use scene::Scene;
