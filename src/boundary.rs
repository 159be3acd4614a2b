//! Boundary conditions, one kind per axis and side.
//!
//! Each kind acts at one of two moments: at set-up (Morris walls create their
//! virtual particles) and after every position update (periodic axes wrap).
//! A kind a scene does not use costs nothing in the pair loops: walls are
//! ordinary rows of the particle arrays and periodicity lives in the cell list.

use crate::math::{Vector, AXIS_NAMES};
use crate::particles::{Kind, NewParticle, Particles};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// What happens at one side of one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryKind {
    /// Gas–vacuum: nothing special, particles may leave.
    #[default]
    Free,
    /// Particles leaving re-enter at the opposite side; pairs interact through
    /// the boundary (the seed's modified search, eq. 26, in the cell list).
    Periodic,
    /// Morris wall: fixed virtual particles outside the box that take part in
    /// the sums, zero velocity, density and energy evolving as for gas.
    MorrisWall,
    /// Monaghan wall: one layer of fixed virtual particles on the boundary
    /// with a constant state; they enter the gas sums as neighbours and push
    /// gas away with the seed's Lennard-Jones-type repulsion ([`Repulsion`]).
    MonaghanWall,
    /// The seed's in = out flow: a particle leaving through one side
    /// re-enters at the opposite side, the same distance inside, as a new
    /// particle with the axis's inflow state; pairs interact through the
    /// boundary (the modified search, eq. 26).
    Recycle,
    /// An upstream buffer zone outside the box whose particles follow the
    /// analytic inflow state; each buffer particle that crosses into the box
    /// becomes gas and a new buffer particle is created upstream.
    Inflow,
    /// Particles that cross stop taking part: removed and counted.
    Outflow,
}

/// The seed's wall force f(r) = (D/r)[(r0/r)^p1 − (r0/r)^p2] for r < r0, per
/// unit mass, along the separation from the wall particle. Unset strength D
/// and range r0 are derived from the gas when the simulation is prepared
/// (see [`Repulsion::resolve`]).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Repulsion {
    /// D, of the order of the square of the largest expected speed.
    #[serde(default)]
    pub strength: Option<f64>,
    /// r0, the cut-off, about the particle spacing.
    #[serde(default)]
    pub range: Option<f64>,
    #[serde(default = "default_p1")]
    pub p1: u32,
    #[serde(default = "default_p2")]
    pub p2: u32,
}

fn default_p1() -> u32 {
    12
}
fn default_p2() -> u32 {
    6
}

impl Default for Repulsion {
    fn default() -> Self {
        Repulsion {
            strength: None,
            range: None,
            p1: default_p1(),
            p2: default_p2(),
        }
    }
}

/// The analytic state a flow-through boundary feeds in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InflowState<const D: usize> {
    pub density: f64,
    pub pressure: f64,
    pub velocity: Vector<D>,
}

/// What the boundaries did after a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BoundaryEvents {
    pub created: usize,
    pub removed: usize,
}

/// Which side of an axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Low,
    High,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Low => "low",
            Side::High => "high",
        }
    }
    /// +1 on the low side, −1 on the high side: the direction into the box.
    pub fn inward(self) -> f64 {
        match self {
            Side::Low => 1.0,
            Side::High => -1.0,
        }
    }
    fn index(self) -> usize {
        self as usize
    }
}

/// Where `x` lies against side `side` of axis `a` of the box: the distance
/// inside (negative outside).
#[inline]
fn inside<const D: usize>(
    x: &Vector<D>,
    a: usize,
    side: Side,
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> f64 {
    match side {
        Side::Low => x[a] - lo[a],
        Side::High => hi[a] - x[a],
    }
}

/// The plane of side `side` of axis `a`.
#[inline]
fn plane<const D: usize>(a: usize, side: Side, lo: &Vector<D>, hi: &Vector<D>) -> f64 {
    match side {
        Side::Low => lo[a],
        Side::High => hi[a],
    }
}

/// The boundary kinds of a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundaries<const D: usize> {
    pub low: [BoundaryKind; D],
    pub high: [BoundaryKind; D],
    /// Inflow state per axis (needed by `recycle` and `inflow`).
    pub inflow: [Option<InflowState<D>>; D],
    /// Wall repulsion per axis (used by `monaghan_wall`).
    pub repulsion: [Repulsion; D],
}

impl<const D: usize> Default for Boundaries<D> {
    fn default() -> Self {
        Boundaries {
            low: [BoundaryKind::Free; D],
            high: [BoundaryKind::Free; D],
            inflow: [None; D],
            repulsion: [Repulsion::default(); D],
        }
    }
}

impl<const D: usize> Boundaries<D> {
    pub fn get(&self, axis: usize, side: Side) -> BoundaryKind {
        match side {
            Side::Low => self.low[axis],
            Side::High => self.high[axis],
        }
    }
    pub fn set(&mut self, axis: usize, side: Side, kind: BoundaryKind) {
        match side {
            Side::Low => self.low[axis] = kind,
            Side::High => self.high[axis] = kind,
        }
    }
    /// Axes on which pairs interact through the boundary.
    pub fn wrapping(&self) -> [bool; D] {
        std::array::from_fn(|a| {
            matches!(self.low[a], BoundaryKind::Periodic | BoundaryKind::Recycle)
        })
    }
    /// Whether any side removes or re-creates particles after a step.
    pub fn has_events(&self) -> bool {
        self.low.iter().chain(&self.high).any(|k| {
            matches!(
                k,
                BoundaryKind::Free
                    | BoundaryKind::Recycle
                    | BoundaryKind::Outflow
                    | BoundaryKind::Inflow
            )
        })
    }
    /// Whether any side is a wall (Morris or Monaghan).
    pub fn has_walls(&self) -> bool {
        self.any(BoundaryKind::MorrisWall) || self.any(BoundaryKind::MonaghanWall)
    }
    /// Whether any side is of `kind`.
    pub fn any(&self, kind: BoundaryKind) -> bool {
        self.low.iter().chain(&self.high).any(|k| *k == kind)
    }
    /// The (axis, side) pairs of `kind`.
    pub fn sides(&self, kind: BoundaryKind) -> impl Iterator<Item = (usize, Side)> + '_ {
        (0..D)
            .flat_map(|a| [(a, Side::Low), (a, Side::High)])
            .filter(move |&(a, side)| self.get(a, side) == kind)
    }

    /// Refuse contradictory settings, naming the scene key `boundary.<axis>`.
    pub fn validate(&self) -> Result<()> {
        for a in 0..D {
            let (lo, hi) = (self.low[a], self.high[a]);
            let key = format!("boundary.{}", AXIS_NAMES[a]);
            for paired in [BoundaryKind::Periodic, BoundaryKind::Recycle] {
                if (lo == paired) != (hi == paired) {
                    return Err(Error::scene(
                        key,
                        format!("{} must be set on both sides of an axis", kind_name(paired)),
                    ));
                }
            }
            let uses_inflow = lo == BoundaryKind::Recycle
                || lo == BoundaryKind::Inflow
                || hi == BoundaryKind::Inflow;
            if !uses_inflow && self.inflow[a].is_some() {
                return Err(Error::scene(
                    format!("{key}.inflow"),
                    "an inflow state is only used by recycle and inflow sides",
                ));
            }
            for (side, kind) in [(Side::Low, lo), (Side::High, hi)] {
                if kind != BoundaryKind::Inflow {
                    continue;
                }
                // The flow must enter the box through an inflow side.
                let inward = side.inward();
                if let Some(s) = &self.inflow[a] {
                    if s.velocity[a] * inward <= 0.0 || s.velocity[a].is_nan() {
                        return Err(Error::scene(
                            format!("{key}.inflow.velocity"),
                            format!(
                                "the {} component must point into the box through the {} side, got {}",
                                AXIS_NAMES[a],
                                side.name(),
                                s.velocity[a]
                            ),
                        ));
                    }
                }
            }
            let r = &self.repulsion[a];
            let positive = |v: Option<f64>| v.map_or(true, |v| v.is_finite() && v > 0.0);
            if !(positive(r.strength) && positive(r.range) && r.p1 > r.p2 && r.p2 >= 1) {
                return Err(Error::scene(
                    format!("{key}.repulsion"),
                    format!(
                        "need strength > 0, range > 0 and p1 > p2 >= 1, got {:?}, {:?}, {}, {}",
                        r.strength, r.range, r.p1, r.p2
                    ),
                ));
            }
            if uses_inflow {
                match &self.inflow[a] {
                    None => return Err(Error::scene(
                        format!("{key}.inflow"),
                        "recycle and inflow need the inflow state (density, pressure, velocity)",
                    )),
                    Some(s) => {
                        let ok = |v: f64| v.is_finite() && v > 0.0;
                        if !ok(s.density)
                            || !ok(s.pressure)
                            || !s.velocity.iter().all(|v| v.is_finite())
                        {
                            return Err(Error::scene(
                                format!("{key}.inflow"),
                                "density and pressure must be positive, velocity finite",
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Map positions on periodic axes back into [lo, hi).
    pub fn wrap(&self, position: &mut [Vector<D>], lo: &Vector<D>, hi: &Vector<D>) {
        let wrap = self.wrapping();
        if !wrap.iter().any(|&w| w) {
            return;
        }
        for x in position.iter_mut() {
            for a in 0..D {
                if wrap[a] && (x[a] < lo[a] || x[a] >= hi[a]) {
                    let len = hi[a] - lo[a];
                    let mut y = lo[a] + (x[a] - lo[a]).rem_euclid(len);
                    if y >= hi[a] {
                        y = lo[a];
                    }
                    x[a] = y;
                }
            }
        }
    }
}

/// The scene name of a kind.
pub fn kind_name(kind: BoundaryKind) -> &'static str {
    match kind {
        BoundaryKind::Free => "free",
        BoundaryKind::Periodic => "periodic",
        BoundaryKind::MorrisWall => "morris_wall",
        BoundaryKind::MonaghanWall => "monaghan_wall",
        BoundaryKind::Inflow => "inflow",
        BoundaryKind::Recycle => "recycle",
        BoundaryKind::Outflow => "outflow",
    }
}

/// The state of one flow-through set-up that the step needs.
#[derive(Clone, Copy, Debug)]
pub struct FlowSetup<const D: usize> {
    pub gamma: f64,
    pub eta: f64,
    /// Kernel support in units of h (2 for the cubic spline).
    pub support: f64,
    /// Fixed smoothing: particles keep their h (a re-entering particle too).
    pub fixed_smoothing: bool,
    /// Depth of the inflow buffer per axis (a whole number of lattice
    /// spacings, so that a re-created buffer particle continues the lattice).
    pub inflow_depth: [f64; D],
}

/// Specific internal energy of the inflow state (eq. 10 inverted).
fn inflow_energy<const D: usize>(state: &InflowState<D>, gamma: f64) -> f64 {
    state.pressure / ((gamma - 1.0) * state.density)
}

/// After a step, before positions are wrapped, with rows `0..*gas` gas:
/// - gas that crossed an `outflow` side becomes an outflow buffer particle
///   (it stops taking part, counted as removed); outflow buffer particles one
///   kernel support beyond the side are deleted;
/// - gas farther than one box length beyond a `free` side is removed;
/// - gas that left through a `recycle` side re-enters at the opposite side,
///   the same distance inside, as a new particle (new id) with the inflow state;
/// - an inflow buffer particle that entered the box becomes gas (counted as
///   created), and a new buffer particle (new id) takes its place one buffer
///   depth upstream.
///
/// Rows stay compact and gas first. Returns what was created and removed.
pub fn apply_flow_boundaries<const D: usize>(
    p: &mut Particles<D>,
    gas: &mut usize,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    setup: &FlowSetup<D>,
    next_id: &mut u64,
) -> BoundaryEvents {
    let mut events = BoundaryEvents::default();
    let mut i = 0;
    while i < *gas {
        let mut remove = false;
        let mut demote = false;
        for a in 0..D {
            let x = p.position[i][a];
            let len = hi[a] - lo[a];
            let (side, beyond) = if x < lo[a] {
                (Side::Low, lo[a] - x)
            } else if x >= hi[a] {
                (Side::High, x - hi[a])
            } else {
                continue;
            };
            match boundaries.get(a, side) {
                BoundaryKind::Outflow => demote = true,
                BoundaryKind::Free if beyond > len => remove = true,
                BoundaryKind::Recycle => {
                    let state =
                        boundaries.inflow[a].expect("validated: recycle has an inflow state");
                    // Re-enter the same distance inside the opposite side.
                    p.position[i][a] = match side {
                        Side::Low => hi[a] - beyond,
                        Side::High => lo[a] + beyond,
                    };
                    p.id[i] = *next_id;
                    *next_id += 1;
                    p.velocity[i] = state.velocity;
                    p.density[i] = state.density;
                    p.internal_energy[i] = inflow_energy(&state, setup.gamma);
                    if !setup.fixed_smoothing {
                        p.smoothing_length[i] =
                            setup.eta * (p.mass[i] / state.density).powf(1.0 / D as f64);
                    }
                    events.created += 1;
                    events.removed += 1;
                }
                _ => {}
            }
        }
        if remove {
            p.remove_gas(i, *gas);
            *gas -= 1;
            events.removed += 1;
        } else if demote {
            // The row moves to the start of the boundary rows.
            p.swap(i, *gas - 1);
            *gas -= 1;
            p.kind[*gas] = Kind::OutflowBuffer;
            events.removed += 1;
        } else {
            i += 1;
        }
    }
    let mut i = *gas;
    while i < p.len() {
        match p.kind[i] {
            Kind::OutflowBuffer => {
                let x = p.position[i];
                let reach = setup.support * p.smoothing_length[i];
                let gone = boundaries
                    .sides(BoundaryKind::Outflow)
                    .any(|(a, side)| inside(&x, a, side, lo, hi) < -reach);
                if gone {
                    p.swap_remove(i); // the last row is a boundary row too
                    continue;
                }
            }
            Kind::InflowBuffer => {
                let x = p.position[i];
                let entered = boundaries
                    .sides(BoundaryKind::Inflow)
                    .find(|&(a, side)| inside(&x, a, side, lo, hi) >= 0.0);
                if let Some((a, side)) = entered {
                    let state = boundaries.inflow[a].expect("validated: inflow has a state");
                    let mut upstream = x;
                    upstream[a] -= side.inward() * setup.inflow_depth[a];
                    let (mass, h) = (p.mass[i], p.smoothing_length[i]);
                    // Promote: the row joins the gas rows.
                    p.kind[i] = Kind::Gas;
                    p.swap(i, *gas);
                    *gas += 1;
                    events.created += 1;
                    p.push(
                        *next_id,
                        NewParticle {
                            kind: Kind::InflowBuffer,
                            position: upstream,
                            velocity: state.velocity,
                            mass,
                            density: state.density,
                            internal_energy: inflow_energy(&state, setup.gamma),
                            smoothing_length: h,
                        },
                    );
                    *next_id += 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    events
}

/// Create the Morris wall particles: the gas within `depth` of each wall side
/// is mirrored across the wall. For gas on a lattice (the scenes') this
/// continues the lattice outside the box, layer by layer; axes are treated in
/// turn, so corners between two walls are filled too. Wall particles take the
/// mirrored gas particle's mass, density, energy and h, with zero velocity.
/// Returns the number of particles created.
pub fn create_morris_walls<const D: usize>(
    particles: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    depth: f64,
    next_id: &mut u64,
) -> usize {
    let before = particles.len();
    for (a, side) in boundaries.sides(BoundaryKind::MorrisWall) {
        let wall = plane(a, side, lo, hi);
        let n = particles.len();
        for i in 0..n {
            let x = particles.position[i];
            let d = inside(&x, a, side, lo, hi);
            if !matches!(particles.kind[i], Kind::Gas | Kind::MorrisWall) || d < 0.0 || d >= depth {
                continue;
            }
            let mut y = x;
            y[a] = 2.0 * wall - x[a];
            push_copy(particles, i, Kind::MorrisWall, y, next_id);
        }
    }
    particles.len() - before
}

/// Append a boundary particle with row `i`'s mass, density, energy and h at
/// `position`, at rest.
fn push_copy<const D: usize>(
    particles: &mut Particles<D>,
    i: usize,
    kind: Kind,
    position: Vector<D>,
    next_id: &mut u64,
) {
    particles.push(
        *next_id,
        NewParticle {
            kind,
            position,
            velocity: Vector::<D>::zeros(),
            mass: particles.mass[i],
            density: particles.density[i],
            internal_energy: particles.internal_energy[i],
            smoothing_length: particles.smoothing_length[i],
        },
    );
    *next_id += 1;
}

/// The repulsion of one Monaghan wall side with its defaults filled in.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallForce {
    pub strength: f64,
    pub range: f64,
    pub p1: i32,
    pub p2: i32,
}

impl WallForce {
    /// f(r) = (D/r)[(r0/r)^p1 − (r0/r)^p2] for r < r0 (the seed's wall force,
    /// per unit mass), 0 beyond.
    #[inline]
    pub fn magnitude(&self, r: f64) -> f64 {
        if r >= self.range || r <= 0.0 {
            return 0.0;
        }
        let s = self.range / r;
        self.strength / r * (s.powi(self.p1) - s.powi(self.p2))
    }
    /// |df/dr| = (D/r²)[(p1 + 1)(r0/r)^p1 − (p2 + 1)(r0/r)^p2] for r ≤ r0.
    pub fn stiffness(&self, r: f64) -> f64 {
        let s = self.range / r;
        let (p1, p2) = (self.p1 as f64, self.p2 as f64);
        (self.strength / (r * r) * ((p1 + 1.0) * s.powi(self.p1) - (p2 + 1.0) * s.powi(self.p2)))
            .abs()
    }
    /// The potential φ(r) = ∫_r^r0 f, so that −dφ/dr = f: the energy the
    /// force stores while a gas particle is within r0 of a wall particle.
    pub fn potential(&self, r: f64) -> f64 {
        if r >= self.range {
            return 0.0;
        }
        let s = self.range / r;
        let (p1, p2) = (self.p1 as f64, self.p2 as f64);
        self.strength * ((s.powi(self.p1) - 1.0) / p1 - (s.powi(self.p2) - 1.0) / p2)
    }
}

/// Create the Monaghan wall particles: one layer on each wall side, the gas
/// within one local spacing (m/ρ)^(1/D) of the side projected onto it (for a
/// lattice, its first row), twice as fine along the wall in 2D and 3D. Axes are treated in turn and earlier Monaghan
/// particles are projected too, so a corner between two walls gets its
/// particle. Wall particles keep the projected particle's mass, density,
/// energy and h, at rest.
///
/// Returns, per axis and side, the repulsion with defaults resolved: range r0
/// = the mean distance of the projected gas from the wall (half a spacing for
/// the scenes' cell-centred lattices), so that the force starts where the gas
/// starts and stores no energy at t = 0; strength D = max over the gas of
/// (|v| + c)², the square of the largest signal speed of the initial state.
pub fn create_monaghan_walls<const D: usize>(
    particles: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    gamma: f64,
    next_id: &mut u64,
) -> [[WallForce; 2]; D] {
    let mut forces = [[WallForce::default(); 2]; D];
    let gas = |k: Kind| k.is_gas();
    let speed2 = (0..particles.len())
        .filter(|&i| gas(particles.kind[i]))
        .map(|i| {
            let c = (gamma * (gamma - 1.0) * particles.internal_energy[i]).sqrt();
            let s = particles.velocity[i].norm() + c;
            s * s
        })
        .fold(0.0f64, f64::max);
    for (a, side) in boundaries.sides(BoundaryKind::MonaghanWall) {
        let wall = plane(a, side, lo, hi);
        let n = particles.len();
        let (mut gap_sum, mut count) = (0.0, 0usize);
        for i in 0..n {
            let kind = particles.kind[i];
            if !(gas(kind) || kind == Kind::MonaghanWall) {
                continue;
            }
            let x = particles.position[i];
            let spacing = (particles.mass[i] / particles.density[i]).powf(1.0 / D as f64);
            let d = inside(&x, a, side, lo, hi);
            if d < 0.0 || d >= spacing || (kind == Kind::MonaghanWall && d == 0.0 && x[a] == wall) {
                continue;
            }
            if gas(kind) {
                gap_sum += d;
                count += 1;
            }
            let mut y = x;
            y[a] = wall;
            if kind == Kind::MonaghanWall {
                // A corner: the particle is already a fine-spaced wall particle.
                push_copy(particles, i, Kind::MonaghanWall, y, next_id);
                continue;
            }
            // Along the wall the layer is twice as fine as the gas (2^(D−1)
            // particles of mass m/2^(D−1) per projected particle), so that the
            // force zones of neighbouring wall particles overlap and gas
            // cannot slip between them (with the gas's spacing, gas squeezed
            // against a 2D wall by the reflected shock passes through).
            let copies = 1usize << (D - 1);
            let first = particles.len();
            for c in 0..copies {
                let mut z = y;
                for (bit, t) in (0..D).filter(|&t| t != a).enumerate() {
                    if c >> bit & 1 == 1 {
                        z[t] += 0.5 * spacing;
                    }
                }
                push_copy(particles, i, Kind::MonaghanWall, z, next_id);
            }
            for k in first..particles.len() {
                particles.mass[k] /= copies as f64;
            }
        }
        let r = boundaries.repulsion[a];
        forces[a][side.index()] = WallForce {
            strength: r.strength.unwrap_or(speed2),
            range: r.range.unwrap_or(if count > 0 {
                gap_sum / count as f64
            } else {
                0.0
            }),
            p1: r.p1 as i32,
            p2: r.p2 as i32,
        };
    }
    forces
}

/// Which Monaghan wall side a wall particle sits on (it lies on the plane).
#[inline]
fn wall_side<const D: usize>(
    x: &Vector<D>,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> Option<(usize, Side)> {
    boundaries
        .sides(BoundaryKind::MonaghanWall)
        .find(|&(a, side)| x[a] == plane(a, side, lo, hi))
}

/// Add the Monaghan wall repulsion to the accelerations of the gas rows
/// (`rates[i]` for row i < gas): for every wall particle j within r0,
/// f(r_ij) r_ij/r_ij. Only gas within the largest r0 of a wall side looks.
#[allow(clippy::too_many_arguments)]
pub fn add_wall_repulsion<const D: usize>(
    exec: crate::parallel::Exec,
    particles: &Particles<D>,
    cells: &crate::neighbours::CellList<D>,
    boundaries: &Boundaries<D>,
    forces: &[[WallForce; 2]; D],
    lo: &Vector<D>,
    hi: &Vector<D>,
    rates: &mut [crate::scheme::Rates<D>],
) {
    let reach = forces.iter().flatten().fold(0.0f64, |m, f| m.max(f.range));
    exec.for_each(rates, |i, rate| {
        let acc = &mut rate.acceleration;
        let x = particles.position[i];
        let walls = (particles, cells, boundaries, forces, lo, hi);
        for_each_wall_particle(walls, &x, reach, |force, dx, r2| {
            let r = r2.sqrt();
            let f = force.magnitude(r);
            if f != 0.0 {
                *acc += dx * (f / r);
            }
        });
    });
}

/// What [`for_each_wall_particle`] looks at: the particles, the cell list,
/// the boundaries and the resolved wall forces, the box.
type WallView<'a, const D: usize> = (
    &'a Particles<D>,
    &'a crate::neighbours::CellList<D>,
    &'a Boundaries<D>,
    &'a [[WallForce; 2]; D],
    &'a Vector<D>,
    &'a Vector<D>,
);

/// Call `f(force, dx, r2)` for every Monaghan wall particle within `reach` of
/// `x`, with the force of its wall side; nothing when `x` is farther than
/// `reach` from every Monaghan wall side (most gas, checked first).
#[inline]
fn for_each_wall_particle<const D: usize, F: FnMut(&WallForce, Vector<D>, f64)>(
    (p, cells, boundaries, forces, lo, hi): WallView<D>,
    x: &Vector<D>,
    reach: f64,
    mut f: F,
) {
    let near = boundaries
        .sides(BoundaryKind::MonaghanWall)
        .any(|(a, side)| inside(x, a, side, lo, hi) < reach);
    if !near {
        return;
    }
    cells.for_each_neighbour(x, reach, |j, dx, r2| {
        if p.kind[j] != Kind::MonaghanWall {
            return;
        }
        if let Some((a, side)) = wall_side(&p.position[j], boundaries, lo, hi) {
            f(&forces[a][side.index()], dx, r2);
        }
    });
}

/// The energy stored in the wall repulsion: Σ over gas i and wall particles j
/// within r0 of m_i φ(r_ij).
pub fn wall_potential_energy<const D: usize>(
    particles: &Particles<D>,
    gas: usize,
    boundaries: &Boundaries<D>,
    forces: &[[WallForce; 2]; D],
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> f64 {
    let p = particles;
    let walls: Vec<usize> = (gas..p.len())
        .filter(|&j| p.kind[j] == Kind::MonaghanWall)
        .collect();
    let mut total = 0.0;
    for i in 0..gas {
        for &j in &walls {
            if let Some((a, side)) = wall_side(&p.position[j], boundaries, lo, hi) {
                let r = (p.position[i] - p.position[j]).norm();
                total += p.mass[i] * forces[a][side.index()].potential(r);
            }
        }
    }
    total
}

/// Create the inflow buffers: for each inflow side, the gas within the buffer
/// depth of the side is copied one depth upstream with the inflow state, so
/// the buffer continues the lattice outside the box. The depth is a whole
/// number of lattice spacings Δx (Δx = twice the distance of the nearest gas
/// to the side, the scenes' lattices being cell-centred) covering `reach`.
/// Returns the depth per axis.
pub fn create_inflow_buffers<const D: usize>(
    particles: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    reach: f64,
    setup: &FlowSetup<D>,
    next_id: &mut u64,
) -> Result<[f64; D]> {
    let (gamma, eta) = (setup.gamma, setup.eta);
    let mut depth = [0.0; D];
    for (a, side) in boundaries.sides(BoundaryKind::Inflow) {
        let key = format!("boundary.{}.{}", AXIS_NAMES[a], side.name());
        let state = boundaries.inflow[a].expect("validated: inflow has a state");
        let n = particles.len();
        let Some((spacing, d)) = lattice_depth(particles, a, side, lo, hi, reach) else {
            return Err(Error::scene(
                key,
                "inflow needs gas next to the side (a lattice starting half a spacing inside)",
            ));
        };
        depth[a] = d;
        let e = inflow_energy(&state, gamma);
        for i in 0..n {
            let x = particles.position[i];
            let inside_by = inside(&x, a, side, lo, hi);
            if !particles.kind[i].is_gas() || inside_by < 0.0 || inside_by >= d - 0.25 * spacing {
                continue;
            }
            let mut y = x;
            y[a] -= side.inward() * d;
            let mass = particles.mass[i];
            particles.push(
                *next_id,
                NewParticle {
                    kind: Kind::InflowBuffer,
                    position: y,
                    velocity: state.velocity,
                    mass,
                    density: state.density,
                    internal_energy: e,
                    smoothing_length: if setup.fixed_smoothing {
                        particles.smoothing_length[i]
                    } else {
                        eta * (mass / state.density).powf(1.0 / D as f64)
                    },
                },
            );
            *next_id += 1;
        }
    }
    Ok(depth)
}

/// The lattice spacing Δx next to side `side` of axis `a` (twice the
/// distance of the nearest gas inside, the scenes' lattices being
/// cell-centred) and the smallest whole number of spacings covering `reach`;
/// `None` if no gas is inside.
fn lattice_depth<const D: usize>(
    particles: &Particles<D>,
    a: usize,
    side: Side,
    lo: &Vector<D>,
    hi: &Vector<D>,
    reach: f64,
) -> Option<(f64, f64)> {
    let nearest = (0..particles.len())
        .filter(|&i| particles.kind[i].is_gas())
        .map(|i| inside(&particles.position[i], a, side, lo, hi))
        .filter(|&d| d >= 0.0)
        .fold(f64::INFINITY, f64::min);
    if !(nearest.is_finite() && nearest > 0.0) {
        return None;
    }
    let spacing = 2.0 * nearest;
    Some((spacing, (reach / spacing).ceil().max(1.0) * spacing))
}

/// Create the initial outflow buffers: for each outflow side, the gas within
/// `reach` of the side is copied one depth downstream (a whole number of
/// lattice spacings, as for [`create_inflow_buffers`], so the copies continue
/// the lattice outside the box) as outflow buffer particles with the copied
/// particle's state and velocity. Copies that land more than one kernel
/// support (of their h) beyond the side are not made: the step would delete
/// them. Without this buffer the gas next to an outflow side starts with a
/// free edge (measured: the summation density of the last particle 40 % low
/// in 1D, 29 % in 2D, and the gas accelerating out of the box) until gas has
/// left to fill it. Sides with no gas within `reach` get no buffer.
/// Returns the number of particles created.
pub fn create_outflow_buffers<const D: usize>(
    particles: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    reach: f64,
    setup: &FlowSetup<D>,
    next_id: &mut u64,
) -> usize {
    let before = particles.len();
    for (a, side) in boundaries.sides(BoundaryKind::Outflow) {
        let Some((spacing, d)) = lattice_depth(particles, a, side, lo, hi, reach) else {
            continue;
        };
        if 0.5 * spacing > reach {
            continue; // the gas does not reach the side
        }
        let n = particles.len();
        for i in 0..n {
            let x = particles.position[i];
            let inside_by = inside(&x, a, side, lo, hi);
            if !particles.kind[i].is_gas() || inside_by < 0.0 || inside_by >= d - 0.25 * spacing {
                continue;
            }
            let h = particles.smoothing_length[i];
            if d - inside_by > setup.support * h {
                continue;
            }
            let mut y = x;
            y[a] -= side.inward() * d;
            particles.push(
                *next_id,
                NewParticle {
                    kind: Kind::OutflowBuffer,
                    position: y,
                    velocity: particles.velocity[i],
                    mass: particles.mass[i],
                    density: particles.density[i],
                    internal_energy: particles.internal_energy[i],
                    smoothing_length: h,
                },
            );
            *next_id += 1;
        }
    }
    particles.len() - before
}

/// Morris wall particles take the state of the gas next to them: pressure
/// and energy are the kernel-weighted (Shepard) means over the gas among
/// their neighbours, Σ_f q_f W(r, h_f) / Σ_f W(r, h_f), the density follows
/// from eq. 10, ρ_w = p_w/((γ−1)E_w), and the mass is ρ_w times the wall
/// particle's fixed volume (the mirrored lattice cell), so that the wall
/// continues the gas in the summation density too. A wall particle with no
/// gas within reach keeps its state. (The seed integrates the wall state
/// like the gas's; that cannot hold a strong shock: the gas of the seed tube
/// streams through such a wall after the shock reflects, in both schemes.
/// Taking the state from the gas is the generalised wall of Adami, Hu and
/// Adams 2012, which keeps the normal pressure gradient zero at the wall.)
pub fn update_morris_walls<K: crate::kernel::Kernel, const D: usize>(
    p: &mut Particles<D>,
    gas: usize,
    pairs: &crate::pairs::PairList,
    geometry: &crate::pairs::Geometry<D>,
    gamma: f64,
) {
    for w in gas..p.len() {
        if p.kind[w] != Kind::MorrisWall {
            continue;
        }
        let xw = p.position[w];
        let (mut sw, mut sp, mut se) = (0.0, 0.0, 0.0);
        for &f in pairs.of(w) {
            let f = f as usize;
            if f >= gas {
                continue; // gas rows come first
            }
            let r = geometry.separation(&xw, &p.position[f]).norm();
            let weight = K::w::<D>(r, p.smoothing_length[f]);
            sw += weight;
            sp += weight * p.pressure[f];
            se += weight * p.internal_energy[f];
        }
        if sw > 0.0 {
            let (pressure, energy) = (sp / sw, se / sw);
            let density = pressure / ((gamma - 1.0) * energy);
            let volume = p.mass[w] / p.density[w];
            p.density[w] = density;
            p.internal_energy[w] = energy;
            p.mass[w] = density * volume;
        }
    }
}

/// The time-step limit of the Monaghan wall force (before the Courant factor).
/// The force is far stiffer than the pressure forces: a gas particle held
/// by it oscillates with ω² = |df/dr|. So for every gas particle within 2 r0
/// of a wall particle, Δt3 = |df/dr|^(−½) at min(r, r0) (at r0,
/// r0/(D(p1 − p2))^½), the analogue of eq. 23 for a force that changes over
/// a length much shorter than h. Without it the RK2 steps across the steep
/// part of the force and gains energy (measured: gas at rest between
/// Monaghan walls heats by 0.9 % in t = 0.1 at K = 0.3).
#[allow(clippy::too_many_arguments)]
pub fn wall_timestep<const D: usize>(
    exec: crate::parallel::Exec,
    particles: &Particles<D>,
    gas: usize,
    cells: &crate::neighbours::CellList<D>,
    boundaries: &Boundaries<D>,
    forces: &[[WallForce; 2]; D],
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> f64 {
    let reach = 2.0 * forces.iter().flatten().fold(0.0f64, |m, f| m.max(f.range));
    exec.map_reduce(
        gas,
        f64::INFINITY,
        |i| {
            let mut stiffness = 0.0f64;
            let walls = (particles, cells, boundaries, forces, lo, hi);
            for_each_wall_particle(walls, &particles.position[i], reach, |f, _, r2| {
                if r2 < 4.0 * f.range * f.range {
                    stiffness = stiffness.max(f.stiffness(r2.sqrt().min(f.range)));
                }
            });
            if stiffness > 0.0 {
                stiffness.sqrt().recip()
            } else {
                f64::INFINITY
            }
        },
        f64::min,
    )
}

/// What wall reflection did in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reflections {
    /// Gas particles found beyond a wall plane and reflected.
    pub count: usize,
    /// The largest distance beyond a wall plane found.
    pub deepest: f64,
}

/// The last line of defence of a wall: a gas particle found beyond a wall
/// plane after a step (the pressure of the wall particles should stop it,
/// but a few can slip a fraction of a spacing past the plane when the gas
/// is compressed far below the wall lattice's spacing) is mirrored back
/// across the plane with its normal velocity reversed, which keeps its
/// speed and so its kinetic energy. The count and depth are reported so a
/// run can judge its walls (tests/walls.rs measures them).
pub fn reflect_at_walls<const D: usize>(
    p: &mut Particles<D>,
    gas: usize,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> Reflections {
    let mut out = Reflections::default();
    for i in 0..gas {
        for a in 0..D {
            for side in [Side::Low, Side::High] {
                if !matches!(
                    boundaries.get(a, side),
                    BoundaryKind::MorrisWall | BoundaryKind::MonaghanWall
                ) {
                    continue;
                }
                let depth = -inside(&p.position[i], a, side, lo, hi);
                if depth > 0.0 {
                    let wall = plane(a, side, lo, hi);
                    p.position[i][a] = 2.0 * wall - p.position[i][a];
                    p.velocity[i][a] = -p.velocity[i][a];
                    out.count += 1;
                    out.deepest = out.deepest.max(depth);
                }
            }
        }
    }
    out
}
