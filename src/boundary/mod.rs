//! Boundary conditions, one kind per axis and side, one file per kind:
//! [`periodic`], [`free`], [`morris`] and [`monaghan`] walls (sharing
//! [`walls`]), and the flow-through kinds in [`flow`] (recycle, inflow,
//! outflow).
//!
//! The step meets the boundaries through one set of hooks, [`BoundarySet`],
//! in this order: create their particles (once, before the first step),
//! after the density pass (Morris walls take the gas's state), how boundary
//! rows take part in the force pass (free slip, work share), forces
//! (Monaghan repulsion), the time step (the Monaghan force's stiffness),
//! after the step (reflection at walls, particles re-entering, created and
//! removed), wrap positions (periodic and recycling axes), and the energy
//! they store. A kind a scene does not use costs nothing: its hook is not
//! called, walls are ordinary rows of the particle arrays, and periodicity
//! lives in the cell list.

pub mod flow;
pub mod free;
pub mod monaghan;
pub mod morris;
pub mod periodic;
pub mod walls;

pub use flow::FlowSetup;
pub use monaghan::{MonaghanWalls, Repulsion, WallForce};
pub use walls::Reflections;

use crate::domain::{Domain, Side};
use crate::eos::IdealGas;
use crate::hydro::{NeighbourRole, Rates, Scheme};
use crate::kernel::{with_kernel, KernelKind};
use crate::math::{Vector, AXIS_NAMES};
use crate::parallel::Exec;
use crate::particles::{Kind, NewParticle, Particles};
use crate::search::{Geometry, PairList};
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
    /// Morris wall: fixed virtual particles outside the box, mirrored from the
    /// gas, that take part in the sums with zero velocity and the state of
    /// the gas next to them.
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

impl BoundaryKind {
    /// Whether a side of this kind makes boundary particles from the gas
    /// beside it when the simulation is prepared (walls, flow buffers).
    pub fn makes_particles(self) -> bool {
        matches!(
            self,
            BoundaryKind::MorrisWall
                | BoundaryKind::MonaghanWall
                | BoundaryKind::Inflow
                | BoundaryKind::Outflow
        )
    }
}

impl BoundaryKind {
    /// Every kind; a kind's position here is its code in checkpoints.
    pub const ALL: [BoundaryKind; 7] = [
        BoundaryKind::Free,
        BoundaryKind::Periodic,
        BoundaryKind::MorrisWall,
        BoundaryKind::MonaghanWall,
        BoundaryKind::Recycle,
        BoundaryKind::Inflow,
        BoundaryKind::Outflow,
    ];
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
            .flat_map(|a| Side::BOTH.map(|side| (a, side)))
            .filter(move |&(a, side)| self.get(a, side) == kind)
    }

    /// Refuse contradictory settings. Errors name the axis and field
    /// (`x`, `x.inflow.velocity`): a scene puts `boundary.` in front.
    pub fn validate(&self) -> Result<()> {
        for a in 0..D {
            let (lo, hi) = (self.low[a], self.high[a]);
            let key = AXIS_NAMES[a].to_string();
            for paired in [BoundaryKind::Periodic, BoundaryKind::Recycle] {
                if (lo == paired) != (hi == paired) {
                    return Err(Error::arg(
                        key,
                        format!("{} must be set on both sides of an axis", kind_name(paired)),
                    ));
                }
            }
            let uses_inflow = lo == BoundaryKind::Recycle
                || lo == BoundaryKind::Inflow
                || hi == BoundaryKind::Inflow;
            if !uses_inflow && self.inflow[a].is_some() {
                return Err(Error::arg(
                    format!("{key}.inflow"),
                    "an inflow state is only used by recycle and inflow sides",
                ));
            }
            for (side, kind) in Side::BOTH.into_iter().zip([lo, hi]) {
                if kind != BoundaryKind::Inflow {
                    continue;
                }
                // The flow must enter the box through an inflow side.
                let inward = side.inward();
                if let Some(s) = &self.inflow[a] {
                    if s.velocity[a] * inward <= 0.0 || s.velocity[a].is_nan() {
                        return Err(Error::arg(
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
            let positive = |v: Option<f64>| v.is_none_or(|v| v.is_finite() && v > 0.0);
            if !(positive(r.strength) && positive(r.range) && r.p1 > r.p2 && r.p2 >= 1) {
                return Err(Error::arg(
                    format!("{key}.repulsion"),
                    format!(
                        "need strength > 0, range > 0 and p1 > p2 >= 1, got {:?}, {:?}, {}, {}",
                        r.strength, r.range, r.p1, r.p2
                    ),
                ));
            }
            if uses_inflow {
                match &self.inflow[a] {
                    None => return Err(Error::arg(
                        format!("{key}.inflow"),
                        "recycle and inflow need the inflow state (density, pressure, velocity)",
                    )),
                    Some(s) => {
                        let ok = |v: f64| v.is_finite() && v > 0.0;
                        if !ok(s.density)
                            || !ok(s.pressure)
                            || !s.velocity.iter().all(|v| v.is_finite())
                        {
                            return Err(Error::arg(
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

/// Append a boundary particle with row `i`'s mass, density, energy and h at
/// `position`, at rest.
fn push_copy<const D: usize>(
    particles: &mut Particles<D>,
    i: usize,
    kind: Kind,
    position: Vector<D>,
    next_id: &mut u64,
) -> Result<()> {
    particles.try_push(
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
    )?;
    *next_id += 1;
    Ok(())
}

/// What the boundaries resolved when their particles were created.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolved<const D: usize> {
    /// The Monaghan walls' repulsion, per axis and side (low, high).
    pub monaghan: Option<[[WallForce; 2]; D]>,
    pub inflow_depth: [f64; D],
}

/// The boundaries of a running simulation: the sides' kinds, the box, and
/// what each kind resolved when its particles were created.
#[derive(Clone, Debug)]
pub struct BoundarySet<const D: usize> {
    pub kinds: Boundaries<D>,
    pub domain: Domain<D>,
    /// Resolved by [`BoundarySet::create`] when the box has Monaghan walls.
    monaghan: Option<MonaghanWalls<D>>,
    flow: FlowSetup<D>,
    wrapping: [bool; D],
    has_walls: bool,
    has_events: bool,
}

/// What boundary creation reads of the whole gas, for a part of a
/// distributed run that holds only the gas beside its boundary sides
/// besides its own ([`crate::Scene::build_part`]): the largest h (which
/// sizes the Morris layers and the flow buffers) and the largest
/// (|v| + c)² (the Monaghan walls' repulsion, [`monaghan::signal_speed2`]).
/// Each is a floor under what the rows present give.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WholeGas {
    pub smoothing_length: f64,
    pub signal_speed2: f64,
}

impl<const D: usize> BoundarySet<D> {
    /// The boundaries `kinds` (validated by the caller) of `domain` for gas
    /// of law `eos` under `scheme`.
    pub fn new(
        kinds: Boundaries<D>,
        domain: Domain<D>,
        eos: IdealGas,
        scheme: &dyn Scheme<D>,
    ) -> Self {
        BoundarySet {
            kinds,
            domain,
            monaghan: None,
            flow: FlowSetup {
                gas: eos,
                eta: scheme.eta(),
                support: scheme.support(),
                fixed_smoothing: !scheme.adapts_smoothing(),
                inflow_depth: [0.0; D],
            },
            wrapping: kinds.wrapping(),
            has_walls: kinds.has_walls(),
            has_events: kinds.has_events(),
        }
    }

    /// Axes on which pairs interact through the boundary.
    pub fn wrapping(&self) -> [bool; D] {
        self.wrapping
    }

    /// What [`BoundarySet::create`] resolved from the first particles (the
    /// Monaghan walls' forces, the inflow buffers' depth), for a checkpoint.
    pub fn resolved(&self) -> Resolved<D> {
        Resolved {
            monaghan: self.monaghan.as_ref().map(|m| m.forces),
            inflow_depth: self.flow.inflow_depth,
        }
    }

    /// Put back what [`BoundarySet::resolved`] gave (a resumed run creates
    /// no boundary particles: they are in its checkpoint).
    pub fn set_resolved(&mut self, r: Resolved<D>) {
        self.monaghan = r.monaghan.map(|forces| MonaghanWalls { forces });
        self.flow.inflow_depth = r.inflow_depth;
    }

    /// Create the boundary particles the sides need, in this order: Morris
    /// and Monaghan walls, inflow and outflow buffers, each sized from the
    /// largest h present (and of `whole`, for a part of a distributed run).
    pub fn create(
        &mut self,
        particles: &mut Particles<D>,
        scheme: &dyn Scheme<D>,
        next_id: &mut u64,
        whole: Option<&WholeGas>,
    ) -> Result<()> {
        let (kinds, domain) = (&self.kinds, &self.domain);
        let floor = whole.copied().unwrap_or_default();
        let h_max = |p: &Particles<D>| {
            let h = floor.smoothing_length;
            p.smoothing_length.iter().fold(h, |a, &h| a.max(h))
        };
        if kinds.any(BoundaryKind::MorrisWall) {
            let depth = morris::depth(
                scheme.support(),
                h_max(particles),
                scheme.sums_density(),
                scheme.adapts_smoothing(),
            );
            morris::create(particles, kinds, domain, depth, next_id)?;
        }
        if kinds.any(BoundaryKind::MonaghanWall) {
            self.monaghan = Some(monaghan::create(
                particles,
                kinds,
                domain,
                &self.flow.gas,
                floor.signal_speed2,
                next_id,
            )?);
        }
        if kinds.any(BoundaryKind::Inflow) {
            // Gas next to the side needs a full kernel support of buffer
            // upstream, with room for h to grow.
            let reach = 1.25 * self.flow.support * h_max(particles);
            self.flow.inflow_depth =
                flow::create_inflow_buffers(particles, kinds, domain, reach, &self.flow, next_id)?;
        }
        if kinds.any(BoundaryKind::Outflow) {
            // The gas next to the side needs its neighbours downstream from
            // the start, as later from the gas that has left.
            let reach = 1.25 * self.flow.support * h_max(particles);
            flow::create_outflow_buffers(particles, kinds, domain, reach, &self.flow, next_id)?;
        }
        Ok(())
    }

    /// After the density pass, with pressure and sound speed of the gas set:
    /// Morris wall rows take the state of the gas next to them. Returns
    /// whether boundary rows changed state (their pressure is then stale).
    pub fn after_density(
        &self,
        particles: &mut Particles<D>,
        gas: usize,
        pairs: &PairList,
        geometry: &Geometry<D>,
        kernel: KernelKind,
    ) -> bool {
        if !self.kinds.any(BoundaryKind::MorrisWall) {
            return false;
        }
        let g = &self.flow.gas;
        with_kernel!(kernel, K => morris::take_gas_state::<K, D>(particles, gas, pairs, geometry, g));
        true
    }

    /// How each row takes part as a neighbour in the force pass, or `None`
    /// when the box has no boundary particles (rows `gas..` are boundary rows).
    pub fn roles<'a>(
        &self,
        particles: &Particles<D>,
        gas: usize,
        out: &'a mut Vec<NeighbourRole<D>>,
    ) -> Option<&'a [NeighbourRole<D>]> {
        if gas == particles.len() {
            return None;
        }
        walls::neighbour_roles(particles, &self.kinds, &self.domain, out);
        Some(out)
    }

    /// Forces of the boundaries on the gas rows (`rates[..gas]`): the
    /// Monaghan wall repulsion.
    pub fn add_forces(&self, exec: Exec, particles: &Particles<D>, rates: &mut [Rates<D>]) {
        if let Some(walls) = &self.monaghan {
            walls.add_repulsion(exec, &particles.position, &self.kinds, &self.domain, rates);
        }
    }

    /// The boundaries' own limit on Δt (before the Courant factor), if any.
    pub fn timestep(&self, exec: Exec, particles: &Particles<D>, gas: usize) -> Option<f64> {
        self.monaghan.as_ref().map(|walls| {
            walls.timestep(exec, &particles.position[..gas], &self.kinds, &self.domain)
        })
    }

    /// After the step, before positions are wrapped: gas beyond a wall plane
    /// is reflected, then the flow and free sides create and remove
    /// particles (rows stay gas first; `gas` is updated). Fails only when
    /// the columns cannot grow for the particles an inflow creates
    /// ([`crate::Error::OutOfMemory`], the rows half updated: the caller
    /// puts back the state before the step).
    pub fn after_step(
        &self,
        particles: &mut Particles<D>,
        gas: &mut usize,
    ) -> Result<(Reflections, BoundaryEvents)> {
        let reflected = if self.has_walls {
            walls::reflect_at_walls(particles, *gas, &self.kinds, &self.domain)
        } else {
            Reflections::default()
        };
        let events = if self.has_events {
            flow::apply_flow_boundaries(particles, gas, &self.kinds, &self.domain, &self.flow)?
        } else {
            BoundaryEvents::default()
        };
        Ok((reflected, events))
    }

    /// Map positions on periodic and recycling axes back into the box.
    pub fn wrap(&self, position: &mut [Vector<D>]) {
        periodic::wrap(self.wrapping, position, &self.domain);
    }

    /// The energy the boundaries store (the Monaghan wall repulsion's), if
    /// any kind stores energy.
    pub fn energy(&self, particles: &Particles<D>, gas: usize) -> Option<f64> {
        self.monaghan
            .as_ref()
            .map(|walls| walls.energy(particles, gas, &self.kinds, &self.domain))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named(result: Result<()>) -> String {
        match result {
            Err(Error::InvalidArgument { name, .. }) => name,
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn contradictory_sides_are_refused_naming_the_axis_and_field() {
        let mut b = Boundaries::<2>::default();
        b.set(1, Side::Low, BoundaryKind::Periodic);
        assert_eq!(named(b.validate()), "y");
        b.set(1, Side::High, BoundaryKind::Periodic);
        assert!(b.validate().is_ok());
        b.inflow[0] = Some(InflowState {
            density: 1.0,
            pressure: 1.0,
            velocity: Vector::<2>::new(1.0, 0.0),
        });
        assert_eq!(named(b.validate()), "x.inflow");
        b.set(0, Side::High, BoundaryKind::Inflow);
        assert_eq!(
            named(b.validate()),
            "x.inflow.velocity",
            "the flow must enter through the side"
        );
        b.set(0, Side::High, BoundaryKind::Free);
        b.set(0, Side::Low, BoundaryKind::Inflow);
        assert!(b.validate().is_ok());
        b.repulsion[1].p2 = 12;
        assert_eq!(named(b.validate()), "y.repulsion");
    }

    #[test]
    fn kinds_report_what_the_step_must_do() {
        let mut b = Boundaries::<2>::default();
        assert!(b.has_events(), "free sides remove escaped gas");
        b.low = [BoundaryKind::Periodic, BoundaryKind::MorrisWall];
        b.high = [BoundaryKind::Periodic, BoundaryKind::MonaghanWall];
        assert!(!b.has_events());
        assert!(b.has_walls());
        assert_eq!(b.wrapping(), [true, false]);
        let sides: Vec<_> = b.sides(BoundaryKind::MonaghanWall).collect();
        assert_eq!(sides, vec![(1, Side::High)]);
    }
}
