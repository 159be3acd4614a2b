//! Exact solutions to measure errors against: the Riemann problem
//! ([`riemann`], Toro's exact solver), the Sedov–Taylor blast wave
//! ([`sedov`], the similarity solution in 1, 2 and 3 dimensions) and Noh's
//! implosion ([`noh`]).

pub mod noh;
pub mod riemann;
pub mod sedov;

pub use noh::Noh;
pub use riemann::{specific_internal_energy, Region, RiemannProblem, RiemannSolution, State};
pub use sedov::SedovTaylor;
