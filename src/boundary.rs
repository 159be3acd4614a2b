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
                BoundaryKind::Free | BoundaryKind::Recycle | BoundaryKind::Outflow
            )
        })
    }
    pub fn has_walls(&self) -> bool {
        self.low
            .iter()
            .chain(&self.high)
            .any(|k| *k == BoundaryKind::MorrisWall)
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
            if lo == BoundaryKind::Recycle {
                match &self.inflow[a] {
                    None => {
                        return Err(Error::scene(
                            format!("{key}.inflow"),
                            "recycle needs the inflow state (density, pressure, velocity)",
                        ))
                    }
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

/// After a step, before positions are wrapped: gas that left through an
/// `outflow` side, or went farther than one box length beyond a `free`
/// side, is removed; gas that left through a `recycle` side re-enters at the
/// opposite side, the same distance inside, as a new particle (new id) with
/// the inflow state. Removal moves the last gas row in (and the last boundary
/// row into the gap), so the arrays stay compact and gas rows first. Returns
/// what was created and removed.
#[allow(clippy::too_many_arguments)]
pub fn apply_flow_boundaries<const D: usize>(
    p: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    gamma: f64,
    eta: f64,
    next_id: &mut u64,
) -> BoundaryEvents {
    let mut events = BoundaryEvents::default();
    // Rows 0..gas are gas, the rest boundary particles (kept so on removal).
    let mut gas = p.len() - p.kind.iter().rev().take_while(|k| !k.is_gas()).count();
    let mut i = 0;
    while i < gas {
        let mut remove = false;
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
                BoundaryKind::Outflow => remove = true,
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
                    p.internal_energy[i] = state.pressure / ((gamma - 1.0) * state.density);
                    p.smoothing_length[i] = eta * (p.mass[i] / state.density).powf(1.0 / D as f64);
                    events.created += 1;
                    events.removed += 1;
                }
                _ => {}
            }
        }
        if remove {
            p.remove_gas(i, gas);
            gas -= 1;
            events.removed += 1;
        } else {
            i += 1;
        }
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
    for a in 0..D {
        for side in [Side::Low, Side::High] {
            if boundaries.get(a, side) != BoundaryKind::MorrisWall {
                continue;
            }
            let wall = match side {
                Side::Low => lo[a],
                Side::High => hi[a],
            };
            let n = particles.len();
            for i in 0..n {
                let x = particles.position[i];
                let inside = match side {
                    Side::Low => x[a] - wall,
                    Side::High => wall - x[a],
                };
                if inside < 0.0 || inside >= depth {
                    continue;
                }
                let mut y = x;
                y[a] = 2.0 * wall - x[a];
                particles.push(
                    *next_id,
                    NewParticle {
                        kind: Kind::MorrisWall,
                        position: y,
                        velocity: Vector::<D>::zeros(),
                        mass: particles.mass[i],
                        density: particles.density[i],
                        internal_energy: particles.internal_energy[i],
                        smoothing_length: particles.smoothing_length[i],
                    },
                );
                *next_id += 1;
            }
        }
    }
    particles.len() - before
}
