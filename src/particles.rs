//! Particle storage: one column (Vec) per field, structure of arrays. Every
//! row operation (push, swap, remove, reorder) goes through one list of the
//! columns, [`each_column!`], which also covers the extra columns a scheme
//! adds ([`ColumnSpec`]): a new column needs no loop edited.

use crate::math::Vector;
use crate::memory::Reservation;
use crate::Result;

/// What a particle is. Every kind but gas is a boundary particle: it takes
/// part in the gas sums as a neighbour, but is not moved by the forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    Gas = 0,
    /// Morris virtual particle: fixed, zero velocity; its pressure and energy
    /// follow the adjacent gas (see `boundary::morris`).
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
    /// A copy of a gas particle that another part of a distributed run owns
    /// (see [`crate::partition`]), at the edge of this part's halo: a
    /// neighbour with the state its owner sent; this part neither moves it
    /// nor derives its state.
    Halo = 5,
}

impl Kind {
    /// Every kind, in the order of their codes (`Kind as u8`).
    pub const ALL: [Kind; 6] = [
        Kind::Gas,
        Kind::MorrisWall,
        Kind::MonaghanWall,
        Kind::InflowBuffer,
        Kind::OutflowBuffer,
        Kind::Halo,
    ];
    /// The kind of code `code` (`Kind as u8`), if there is one.
    pub fn from_code(code: u8) -> Option<Kind> {
        Kind::ALL.get(code as usize).copied()
    }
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

/// A per-particle column a scheme owns, beyond the engine's own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnSpec {
    /// Its name in snapshots (CSV header) and in [`Particles::column`].
    pub name: &'static str,
    /// The value of a new particle.
    pub initial: f64,
    /// Whether snapshots carry it.
    pub output: bool,
}

/// An extra column: its spec and one value per row.
#[derive(Debug, PartialEq)]
pub struct Column {
    pub spec: ColumnSpec,
    pub values: Vec<f64>,
}

/// `clone_from` reuses the values' buffer: saving the state at the start of
/// every step allocates nothing once warm.
impl Clone for Column {
    fn clone(&self) -> Self {
        Column {
            spec: self.spec,
            values: self.values.clone(),
        }
    }
    fn clone_from(&mut self, source: &Self) {
        self.spec = source.spec;
        self.values.clone_from(&source.values);
    }
}

/// Column-wise particle data. All columns have the same length; particle `i`
/// is row `i` of every column. Rows may be reordered (by the engine, for cache
/// locality); `id` is the stable identity. The engine keeps gas rows first:
/// rows `0..gas` are gas, the rest boundary particles.
#[derive(Debug, Default)]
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
    /// The columns schemes add ([`Particles::add_column`]).
    pub extra: Vec<Column>,
}

/// `clone_from` copies into the columns' buffers (the derived one would
/// allocate every column afresh): saving the state at the start of every
/// step allocates nothing once warm, and cannot fail for memory when the
/// buffers were grown ahead ([`Particles::buffers`]).
impl<const D: usize> Clone for Particles<D> {
    fn clone(&self) -> Self {
        let mut p = Particles::default();
        p.clone_from(self);
        p
    }
    fn clone_from(&mut self, source: &Self) {
        let Particles {
            id,
            kind,
            position,
            velocity,
            mass,
            density,
            internal_energy,
            pressure,
            sound_speed,
            smoothing_length,
            extra,
        } = source;
        self.id.clone_from(id);
        self.kind.clone_from(kind);
        self.position.clone_from(position);
        self.velocity.clone_from(velocity);
        self.mass.clone_from(mass);
        self.density.clone_from(density);
        self.internal_energy.clone_from(internal_energy);
        self.pressure.clone_from(pressure);
        self.sound_speed.clone_from(sound_speed);
        self.smoothing_length.clone_from(smoothing_length);
        self.extra.clone_from(extra);
    }
}

/// Run `$body` with `$col` bound to every column of `$p` in turn (the
/// engine's, then the extra ones): the one list of columns that every row
/// operation uses.
macro_rules! each_column {
    ($p:expr, $col:ident => $body:expr) => {{
        {
            let $col = &mut $p.id;
            $body;
        }
        {
            let $col = &mut $p.kind;
            $body;
        }
        {
            let $col = &mut $p.position;
            $body;
        }
        {
            let $col = &mut $p.velocity;
            $body;
        }
        {
            let $col = &mut $p.mass;
            $body;
        }
        {
            let $col = &mut $p.density;
            $body;
        }
        {
            let $col = &mut $p.internal_energy;
            $body;
        }
        {
            let $col = &mut $p.pressure;
            $body;
        }
        {
            let $col = &mut $p.sound_speed;
            $body;
        }
        {
            let $col = &mut $p.smoothing_length;
            $body;
        }
        for extra in $p.extra.iter_mut() {
            let $col = &mut extra.values;
            $body;
        }
    }};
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

    /// Add an extra column (every existing row gets its initial value);
    /// returns its index in `extra`. A column of the same name is reused.
    pub fn add_column(&mut self, spec: ColumnSpec) -> usize {
        if let Some(k) = self.extra.iter().position(|c| c.spec.name == spec.name) {
            return k;
        }
        self.extra.push(Column {
            spec,
            values: vec![spec.initial; self.len()],
        });
        self.extra.len() - 1
    }

    /// [`Particles::add_column`], with room for as many rows as the other
    /// columns have room for; [`crate::Error::OutOfMemory`] (and no column)
    /// if that memory is not there.
    pub fn try_add_column(&mut self, spec: ColumnSpec) -> Result<usize> {
        if let Some(k) = self.extra.iter().position(|c| c.spec.name == spec.name) {
            return Ok(k);
        }
        let mut values = Vec::new();
        let mut r = Reservation::new();
        r.add(&mut values, self.id.capacity().max(self.len()));
        r.commit(&format!("the particle column `{}`", spec.name), self.len())?;
        values.resize(self.len(), spec.initial);
        self.extra.push(Column { spec, values });
        Ok(self.extra.len() - 1)
    }

    /// Every column, each to grow to room for `rows` rows, into `r`.
    pub fn buffers<'a>(&'a mut self, rows: usize, r: &mut Reservation<'a>) {
        each_column!(self, col => r.add(col, rows));
    }

    /// Room for `additional` more rows in every column (extra columns
    /// included), or [`crate::Error::OutOfMemory`] and nothing changed.
    pub fn try_reserve(&mut self, additional: usize) -> Result<()> {
        let rows = self.len().saturating_add(additional);
        let mut room = true;
        each_column!(self, col => room &= col.capacity() >= rows);
        if room {
            return Ok(());
        }
        let mut r = Reservation::new();
        self.buffers(rows, &mut r);
        r.commit("the particle columns", rows)
    }

    /// [`Particles::push`], growing the columns fallibly:
    /// [`crate::Error::OutOfMemory`] (and no row added) if they cannot grow.
    pub fn try_push(&mut self, id: u64, p: NewParticle<D>) -> Result<()> {
        self.try_reserve(1)?;
        self.push(id, p);
        Ok(())
    }

    /// The extra column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.extra
            .iter()
            .find(|c| c.spec.name == name)
            .map(|c| c.values.as_slice())
    }

    /// Append a particle with identity `id`; pressure and sound speed are
    /// filled in by the engine, extra columns start at their initial value.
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
        for c in &mut self.extra {
            c.values.push(c.spec.initial);
        }
    }

    /// f64s a row takes in [`Particles::pack_row`]: id and kind, position
    /// and velocity, the six scalars, the extra columns.
    pub fn packed_len(&self) -> usize {
        2 + 2 * D + 6 + self.extra.len()
    }

    /// Append row `i` to `out` as [`Particles::packed_len`] f64s (the id's
    /// bits, the kind's code, then every column in the order of
    /// [`Particles::push_packed`]), for a row that crosses to another part
    /// of a distributed run.
    pub fn pack_row(&self, i: usize, out: &mut Vec<f64>) {
        out.push(f64::from_bits(self.id[i]));
        out.push(self.kind[i] as u8 as f64);
        out.extend(self.position[i].iter().copied());
        out.extend(self.velocity[i].iter().copied());
        out.extend([
            self.mass[i],
            self.density[i],
            self.internal_energy[i],
            self.pressure[i],
            self.sound_speed[i],
            self.smoothing_length[i],
        ]);
        out.extend(self.extra.iter().map(|c| c.values[i]));
    }

    /// Append a row packed by [`Particles::pack_row`] of particles with the
    /// same extra columns. The caller has made room
    /// ([`Particles::try_reserve`]). An error names what is wrong with it.
    pub fn push_packed(&mut self, row: &[f64]) -> Result<()> {
        if row.len() != self.packed_len() {
            return Err(crate::Error::arg(
                "row",
                format!("{} values, a row here has {}", row.len(), self.packed_len()),
            ));
        }
        let code = row[1];
        let kind = (code >= 0.0 && code.fract() == 0.0)
            .then(|| Kind::from_code(code as u8))
            .flatten()
            .ok_or_else(|| crate::Error::arg("row", format!("particle kind {code}")))?;
        let vector = |at: usize| Vector::<D>::from_fn(|a, _| row[at + a]);
        let s = 2 + 2 * D;
        self.id.push(row[0].to_bits());
        self.kind.push(kind);
        self.position.push(vector(2));
        self.velocity.push(vector(2 + D));
        self.mass.push(row[s]);
        self.density.push(row[s + 1]);
        self.internal_energy.push(row[s + 2]);
        self.pressure.push(row[s + 3]);
        self.sound_speed.push(row[s + 4]);
        self.smoothing_length.push(row[s + 5]);
        for (c, &v) in self.extra.iter_mut().zip(&row[s + 6..]) {
            c.values.push(v);
        }
        Ok(())
    }

    /// Keep the first `len` rows of every column.
    pub fn truncate(&mut self, len: usize) {
        each_column!(self, col => col.truncate(len));
    }

    /// Exchange rows `i` and `j` of every column.
    pub fn swap(&mut self, i: usize, j: usize) {
        each_column!(self, col => col.swap(i, j));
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
        each_column!(self, col => { col.swap_remove(i); });
    }

    /// Reorder every column so that new row k is old row `order[k]`.
    /// `scratch` is reused between calls so that this does not allocate once warm.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch<D>) {
        debug_assert_eq!(order.len(), self.len());
        each_column!(self, col => apply(col, order, scratch));
    }
}

/// Reorder one column by `order` through its type's scratch buffer.
fn apply<T: Scratched<D>, const D: usize>(
    col: &mut Vec<T>,
    order: &[u32],
    scratch: &mut PermuteScratch<D>,
) {
    let tmp = T::buffer(scratch);
    tmp.clear();
    tmp.extend(order.iter().map(|&o| col[o as usize]));
    std::mem::swap(col, tmp);
}

/// Reusable buffers for [`Particles::permute`], one per column type.
#[derive(Clone, Debug, Default)]
pub struct PermuteScratch<const D: usize> {
    u64s: Vec<u64>,
    kinds: Vec<Kind>,
    vectors: Vec<Vector<D>>,
    scalars: Vec<f64>,
}

impl<const D: usize> PermuteScratch<D> {
    /// Its buffers, each to grow to room for `rows` rows, into `r`.
    pub fn buffers<'a>(&'a mut self, rows: usize, r: &mut Reservation<'a>) {
        r.add(&mut self.u64s, rows);
        r.add(&mut self.kinds, rows);
        r.add(&mut self.vectors, rows);
        r.add(&mut self.scalars, rows);
    }
}

/// A column type with a buffer in [`PermuteScratch`].
trait Scratched<const D: usize>: Copy {
    fn buffer(s: &mut PermuteScratch<D>) -> &mut Vec<Self>;
}
impl<const D: usize> Scratched<D> for u64 {
    fn buffer(s: &mut PermuteScratch<D>) -> &mut Vec<Self> {
        &mut s.u64s
    }
}
impl<const D: usize> Scratched<D> for Kind {
    fn buffer(s: &mut PermuteScratch<D>) -> &mut Vec<Self> {
        &mut s.kinds
    }
}
impl<const D: usize> Scratched<D> for Vector<D> {
    fn buffer(s: &mut PermuteScratch<D>) -> &mut Vec<Self> {
        &mut s.vectors
    }
}
impl<const D: usize> Scratched<D> for f64 {
    fn buffer(s: &mut PermuteScratch<D>) -> &mut Vec<Self> {
        &mut s.scalars
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn particles() -> Particles<1> {
        let mut p = Particles::<1>::default();
        for k in 0..4 {
            p.push(
                10 + k,
                NewParticle {
                    kind: if k < 3 { Kind::Gas } else { Kind::MorrisWall },
                    position: Vector::<1>::new(k as f64),
                    velocity: Vector::<1>::new(-(k as f64)),
                    mass: 1.0 + k as f64,
                    density: 2.0,
                    internal_energy: 3.0,
                    smoothing_length: 0.1,
                },
            );
        }
        p
    }

    /// Each row's values, keyed by id, extra column included.
    fn rows(p: &Particles<1>) -> Vec<(u64, f64, f64, f64)> {
        let extra = p.column("alpha").unwrap();
        let mut v: Vec<_> = (0..p.len())
            .map(|i| (p.id[i], p.position[i][0], p.mass[i], extra[i]))
            .collect();
        v.sort_by_key(|r| r.0);
        v
    }

    /// A packed row comes back as it went, extra columns and kind included;
    /// a row of another width or kind code is refused by name.
    #[test]
    fn a_packed_row_is_the_row_it_was_made_from() {
        let mut p = particles();
        let alpha = p.add_column(ColumnSpec {
            name: "alpha",
            initial: 0.5,
            output: true,
        });
        p.extra[alpha].values[3] = 0.25;
        p.pressure[3] = 7.0;
        p.kind[2] = Kind::Halo;
        let mut q = Particles::<1>::default();
        q.add_column(p.extra[alpha].spec);
        let mut row = Vec::new();
        for i in [3, 0, 2] {
            row.clear();
            p.pack_row(i, &mut row);
            assert_eq!(row.len(), p.packed_len());
            q.push_packed(&row).unwrap();
        }
        assert_eq!(q.id, vec![13, 10, 12]);
        assert_eq!(q.kind, vec![Kind::MorrisWall, Kind::Gas, Kind::Halo]);
        assert_eq!(q.pressure[0], 7.0);
        assert_eq!(q.column("alpha").unwrap(), &[0.25, 0.5, 0.5]);
        assert_eq!(q.velocity[1], p.velocity[0]);
        let short = &row[..row.len() - 1];
        assert!(q.push_packed(short).is_err());
        let mut bad = row.clone();
        bad[1] = 9.0;
        assert!(matches!(
            q.push_packed(&bad),
            Err(crate::Error::InvalidArgument { .. })
        ));
        assert_eq!(q.len(), 3, "nothing pushed by a refused row");
        for (code, kind) in Kind::ALL.iter().enumerate() {
            assert_eq!(*kind as u8 as usize, code);
        }
    }

    #[test]
    fn an_extra_column_rides_along_through_every_row_operation() {
        let mut p = particles();
        let spec = ColumnSpec {
            name: "alpha",
            initial: 0.5,
            output: true,
        };
        let k = p.add_column(spec);
        assert_eq!(p.add_column(spec), k, "the same column twice is one column");
        for i in 0..p.len() {
            p.extra[k].values[i] = 100.0 + p.id[i] as f64;
        }
        let expect = |id: u64| {
            (
                id,
                (id - 10) as f64,
                1.0 + (id - 10) as f64,
                100.0 + id as f64,
            )
        };
        let mut scratch = PermuteScratch::default();
        p.permute(&[3, 1, 0, 2], &mut scratch);
        assert_eq!(p.id, vec![13, 11, 10, 12]);
        assert_eq!(rows(&p), (10..14).map(expect).collect::<Vec<_>>());
        p.swap(0, 2);
        assert_eq!(rows(&p), (10..14).map(expect).collect::<Vec<_>>());
        p.swap_remove(1); // id 11
        assert_eq!(rows(&p), [10, 12, 13].map(expect).to_vec());
        p.push(
            20,
            NewParticle {
                kind: Kind::Gas,
                position: Vector::<1>::new(10.0),
                velocity: Vector::<1>::zeros(),
                mass: 11.0,
                density: 1.0,
                internal_energy: 1.0,
                smoothing_length: 0.1,
            },
        );
        assert_eq!(*p.column("alpha").unwrap().last().unwrap(), 0.5);
        assert!(p.extra.iter().all(|c| c.values.len() == p.len()));
    }

    #[test]
    fn removing_a_gas_row_keeps_gas_first() {
        let mut p = particles();
        p.add_column(ColumnSpec {
            name: "alpha",
            initial: 0.0,
            output: false,
        });
        p.remove_gas(0, 3);
        assert_eq!(p.len(), 3);
        assert!(p.kind[..2].iter().all(|k| k.is_gas()));
        assert_eq!(p.kind[2], Kind::MorrisWall);
        let mut ids = p.id.clone();
        ids.sort();
        assert_eq!(ids, vec![11, 12, 13]);
    }
}
