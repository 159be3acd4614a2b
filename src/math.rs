//! Vectors of the simulation space.
use nalgebra::SVector;

/// A point or vector in D-dimensional space.
pub type Vector<const D: usize> = SVector<f64, D>;

/// Names of the axes, for messages and scene keys.
pub const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];
