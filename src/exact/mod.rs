//! Exact solutions to measure errors against: the Riemann problem
//! ([`riemann`], Toro's exact solver).

pub mod riemann;

pub use riemann::{specific_internal_energy, Region, RiemannProblem, RiemannSolution, State};
