//! Particle storage: one column (Vec) per field, structure of arrays.

use crate::math::Vector;

/// What a particle is. Every kind but gas is a boundary particle: it takes
/// part in the gas sums as a neighbour, but is not moved by the forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    Gas = 0,
    /// Morris virtual particle: fixed, zero velocity; its pressure and energy
    /// follow the adjacent gas (see `boundary::update_morris_walls`).
    MorrisWall = 1,
    /// Monaghan virtual particle: fixed on the boundary, constant state.
    MonaghanWall = 2,
    /// Inflow buffer particle upstream of the box: moves with the inflow
    /// velocity, constant inflow state; becomes gas when it enters the box.
    InflowBuffer = 3,
    /// Gas that left through an outflow side: no longer evolves (constant
    /// state, drifts with its last velocity), still a neighbour of the gas
    /// near the side, deleted one kernel support beyond it.
    OutflowBuffer = 4,
}

impl Kind {
    #[inline(always)]
    pub fn is_gas(self) -> bool {
        self == Kind::Gas
    }
    /// Whether density and energy evolve by the scheme's equations (gas
    /// only; boundary particles have a prescribed state).
    #[inline(always)]
    pub fn evolves(self) -> bool {
        self == Kind::Gas
    }
    /// Wall particles (fixed, zero velocity).
    #[inline(always)]
    pub fn is_wall(self) -> bool {
        matches!(self, Kind::MorrisWall | Kind::MonaghanWall)
    }
    /// Boundary particles that drift with a constant velocity.
    #[inline(always)]
    pub fn drifts(self) -> bool {
        matches!(self, Kind::InflowBuffer | Kind::OutflowBuffer)
    }
}

/// Column-wise particle data. All columns have the same length; particle `i`
/// is row `i` of every column. Rows may be reordered (by the engine, for cache
/// locality); `id` is the stable identity. The engine keeps gas rows first:
/// rows `0..gas_count` are gas, the rest boundary particles.
#[derive(Clone, Debug, Default)]
pub struct Particles<const D: usize> {
    pub id: Vec<u64>,
    pub kind: Vec<Kind>,
    pub position: Vec<Vector<D>>,
    pub velocity: Vec<Vector<D>>,
    pub mass: Vec<f64>,
    pub density: Vec<f64>,
    /// Specific internal energy E.
    pub internal_energy: Vec<f64>,
    pub pressure: Vec<f64>,
    pub sound_speed: Vec<f64>,
    pub smoothing_length: Vec<f64>,
}

/// One particle's initial data, for [`Particles::push`].
#[derive(Clone, Copy, Debug)]
pub struct NewParticle<const D: usize> {
    pub kind: Kind,
    pub position: Vector<D>,
    pub velocity: Vector<D>,
    pub mass: f64,
    pub density: f64,
    pub internal_energy: f64,
    pub smoothing_length: f64,
}

impl<const D: usize> Particles<D> {
    pub fn len(&self) -> usize {
        self.id.len()
    }
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    pub fn gas_count(&self) -> usize {
        self.kind.iter().filter(|k| k.is_gas()).count()
    }

    /// Append a particle with identity `id`; pressure and sound speed are
    /// filled in by the engine.
    pub fn push(&mut self, id: u64, p: NewParticle<D>) {
        self.id.push(id);
        self.kind.push(p.kind);
        self.position.push(p.position);
        self.velocity.push(p.velocity);
        self.mass.push(p.mass);
        self.density.push(p.density);
        self.internal_energy.push(p.internal_energy);
        self.pressure.push(0.0);
        self.sound_speed.push(0.0);
        self.smoothing_length.push(p.smoothing_length);
    }

    /// Exchange rows `i` and `j` of every column.
    pub fn swap(&mut self, i: usize, j: usize) {
        self.id.swap(i, j);
        self.kind.swap(i, j);
        self.position.swap(i, j);
        self.velocity.swap(i, j);
        self.mass.swap(i, j);
        self.density.swap(i, j);
        self.internal_energy.swap(i, j);
        self.pressure.swap(i, j);
        self.sound_speed.swap(i, j);
        self.smoothing_length.swap(i, j);
    }

    /// Remove gas row `i` when rows `0..gas` are gas and the rest boundary
    /// particles, keeping that split: the last gas row moves into `i` and the
    /// last boundary row into the slot the gas region gives up.
    pub fn remove_gas(&mut self, i: usize, gas: usize) {
        debug_assert!(i < gas && gas <= self.len());
        self.swap(i, gas - 1);
        let last = self.len() - 1;
        self.swap(gas - 1, last);
        self.swap_remove(last);
    }

    /// Remove row `i` by moving the last row into it (every column together).
    pub fn swap_remove(&mut self, i: usize) {
        self.id.swap_remove(i);
        self.kind.swap_remove(i);
        self.position.swap_remove(i);
        self.velocity.swap_remove(i);
        self.mass.swap_remove(i);
        self.density.swap_remove(i);
        self.internal_energy.swap_remove(i);
        self.pressure.swap_remove(i);
        self.sound_speed.swap_remove(i);
        self.smoothing_length.swap_remove(i);
    }

    /// Reorder every column so that new row k is old row `order[k]`.
    /// `scratch` is reused between calls so that this does not allocate once warm.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch<D>) {
        debug_assert_eq!(order.len(), self.len());
        fn apply<T: Copy>(col: &mut Vec<T>, order: &[u32], tmp: &mut Vec<T>) {
            tmp.clear();
            tmp.extend(order.iter().map(|&o| col[o as usize]));
            std::mem::swap(col, tmp);
        }
        apply(&mut self.id, order, &mut scratch.u64s);
        apply(&mut self.kind, order, &mut scratch.kinds);
        apply(&mut self.position, order, &mut scratch.vectors);
        apply(&mut self.velocity, order, &mut scratch.vectors);
        for col in [
            &mut self.mass,
            &mut self.density,
            &mut self.internal_energy,
            &mut self.pressure,
            &mut self.sound_speed,
            &mut self.smoothing_length,
        ] {
            apply(col, order, &mut scratch.scalars);
        }
    }
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Clone, Debug, Default)]
pub struct PermuteScratch<const D: usize> {
    u64s: Vec<u64>,
    kinds: Vec<Kind>,
    vectors: Vec<Vector<D>>,
    scalars: Vec<f64>,
}
