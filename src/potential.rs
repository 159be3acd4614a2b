//! External accelerations: a body force on the gas evaluated with the
//! hydrodynamic rates (gravity of a fixed potential, a host's callback).

use crate::math::Vector;

/// A body force per unit mass acting on the gas particles, added to the
/// hydrodynamic acceleration of eq. 9 at every rate evaluation (both RK2
/// stages). Wall particles do not move and are not passed.
pub trait ExternalAcceleration<const D: usize>: Send {
    /// Write into `out[i]` the acceleration of the gas particle at
    /// `position[i]` at time `time` (the time of the stage: the start of the
    /// step, then its end). `out` has the length of `position` and is zeroed
    /// before the call. Rows are in the engine's current order, which changes
    /// between steps: an implementation must not keep per-row state.
    fn accelerations(&mut self, time: f64, position: &[Vector<D>], out: &mut [Vector<D>]);
}

/// The same acceleration everywhere (uniform gravity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniform<const D: usize>(pub Vector<D>);

impl<const D: usize> ExternalAcceleration<D> for Uniform<D> {
    fn accelerations(&mut self, _time: f64, _position: &[Vector<D>], out: &mut [Vector<D>]) {
        out.fill(self.0);
    }
}
