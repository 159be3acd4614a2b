//! The measures of a Riemann problem (a scene with `reference = "riemann"`):
//! the library's reference — the exact solution, drawn over the profile, and
//! the L1 errors of a snapshot over the reference's window.

use crate::failure::Failure;
use sphgas::{L1Errors, RiemannReference, Scene, Snapshot};

/// The reference of a `reference = "riemann"` scene.
pub fn exact_solution(scene: &Scene) -> Result<Option<RiemannReference>, Failure> {
    Ok(scene.riemann()?)
}

/// The L1 errors of ρ, p and v of `snapshot` against `reference`.
pub fn l1(snapshot: &Snapshot, reference: &RiemannReference) -> L1Errors {
    reference.l1(snapshot)
}
