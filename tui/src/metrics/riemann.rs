//! The measures of a Riemann problem (a scene with `reference = "riemann"`):
//! its exact solution, drawn over the profile, and the L1 errors of a
//! snapshot against it.

use crate::failure::Failure;
use sphgas::exact::RiemannSolution;
use sphgas::{L1Errors, Scene, Snapshot};

/// The exact solution of a `reference = "riemann"` scene.
pub fn exact_solution(scene: &Scene) -> Result<Option<RiemannSolution>, Failure> {
    match scene.riemann_problem()? {
        Some(p) => Ok(Some(p.solve().map_err(|e| Failure {
            message: format!("exact solution: {e}"),
            bad_input: true,
        })?)),
        None => Ok(None),
    }
}

/// The L1 errors of ρ, p and v of `snapshot` against `exact` (the library's
/// [`sphgas::riemann_l1`]: the mean over the gas with x in [−0.4, 0.4]).
pub fn l1(snapshot: &Snapshot, exact: &RiemannSolution) -> L1Errors {
    sphgas::riemann_l1(snapshot, exact)
}
