//! Exact solutions to measure errors against: the Riemann problem
//! ([`riemann`], Toro's exact solver) and the Sedov–Taylor blast wave
//! ([`sedov`], the similarity solution in 1, 2 and 3 dimensions).

pub mod riemann;
pub mod sedov;

pub use riemann::{specific_internal_energy, Region, RiemannProblem, RiemannSolution, State};
pub use sedov::SedovTaylor;
