//! Flow-through boundaries: the seed's in = out flow (`recycle`), `inflow`
//! (an upstream buffer of the analytic inflow state) and `outflow` (a
//! downstream buffer of the gas that left); and the sweep after each step
//! that applies them and the free sides' removal of escaped gas.

use super::{free, Boundaries, BoundaryEvents, BoundaryKind, InflowState};
use crate::domain::{Domain, Side};
use crate::eos::IdealGas;
use crate::math::AXIS_NAMES;
use crate::particles::{Kind, NewParticle, Particles};
use crate::{Error, Result};

/// What the flow boundaries need to create particles.
#[derive(Clone, Copy, Debug)]
pub struct FlowSetup<const D: usize> {
    /// The gas law of the particles the boundaries create or restate.
    pub gas: IdealGas,
    /// η of h = η (m/ρ)^(1/D) for particles created with the inflow state.
    pub eta: f64,
    /// Kernel support in units of h (2 for the cubic spline).
    pub support: f64,
    /// Fixed smoothing: particles keep their h (a re-entering particle too).
    pub fixed_smoothing: bool,
    /// Depth of the inflow buffer per axis (a whole number of lattice
    /// spacings, so that a re-created buffer particle continues the lattice).
    pub inflow_depth: [f64; D],
}

/// The ids a flow boundary gives: a particle it creates continues the id of
/// the one it replaces (a recycled particle, an inflow buffer particle that
/// joined the gas) plus one generation, `ID_GENERATION` = 2⁴⁰. The id so
/// depends on nothing but the particle's own history, not on the order of
/// the rows, so ranks that hold the rows in other orders give the same ids
/// as one process ([`crate::partition`]). Ids stay unique while the ids
/// given at set-up are below 2⁴⁰ ([`crate::Sim::add_gas`] refuses
/// more): each particle has at most one successor, and a successor's id
/// keeps its origin (`id % ID_GENERATION`) and counts its generation
/// (`id / ID_GENERATION`, at most 2²⁴ − 1).
pub const ID_GENERATION: u64 = 1 << 40;

/// The id of the particle created in place of particle `id`.
fn successor(id: u64) -> Result<u64> {
    id.checked_add(ID_GENERATION).ok_or_else(|| {
        Error::NotReady(format!(
            "particle {id} (origin {}) has been replaced {} times, the most ids allow",
            id % ID_GENERATION,
            id / ID_GENERATION
        ))
    })
}

/// Row `i` left through side `side` of recycling axis `a` by `beyond`: it
/// re-enters the same distance inside the opposite side as a new particle
/// (its id's [`successor`]) with the inflow state.
#[allow(clippy::too_many_arguments)]
fn recycle<const D: usize>(
    p: &mut Particles<D>,
    i: usize,
    a: usize,
    side: Side,
    beyond: f64,
    state: &InflowState<D>,
    domain: &Domain<D>,
    setup: &FlowSetup<D>,
) -> Result<()> {
    p.id[i] = successor(p.id[i])?;
    p.position[i][a] = match side {
        Side::Low => domain.hi[a] - beyond,
        Side::High => domain.lo[a] + beyond,
    };
    p.velocity[i] = state.velocity;
    p.density[i] = state.density;
    p.internal_energy[i] = setup.gas.internal_energy(state.density, state.pressure);
    if !setup.fixed_smoothing {
        p.smoothing_length[i] = setup.eta * (p.mass[i] / state.density).powf(1.0 / D as f64);
    }
    Ok(())
}

/// After a step, before positions are wrapped, with rows `0..*gas` gas:
/// - gas that crossed an `outflow` side becomes an outflow buffer particle
///   (it stops taking part, counted as removed); outflow buffer particles one
///   kernel support beyond the side are deleted;
/// - gas that escaped through a `free` side is removed ([`free::escaped`]);
/// - gas that left through a `recycle` side re-enters at the opposite side,
///   the same distance inside, as a new particle with the inflow state;
/// - an inflow buffer particle that entered the box becomes gas (counted as
///   created), and a new buffer particle takes its place one buffer depth
///   upstream.
///
/// New particles' ids are their predecessors' [`successor`]s. Rows stay
/// compact and gas first. Only rows that are this process's own count in
/// the events (`owned`, by row, when the gas is split across ranks:
/// [`crate::partition::OWNED`]). Returns what was created and removed.
pub fn apply_flow_boundaries<const D: usize>(
    p: &mut Particles<D>,
    gas: &mut usize,
    boundaries: &Boundaries<D>,
    domain: &Domain<D>,
    setup: &FlowSetup<D>,
) -> Result<BoundaryEvents> {
    let mut events = BoundaryEvents::default();
    let owned = p
        .extra
        .iter()
        .position(|c| c.spec.name == crate::partition::OWNED);
    let counts = |p: &Particles<D>, i: usize| owned.is_none_or(|k| p.extra[k].values[i] != 0.0);
    let mut i = 0;
    while i < *gas {
        let mut remove = false;
        let mut demote = false;
        for a in 0..D {
            let x = p.position[i][a];
            let (lo, hi) = (domain.lo[a], domain.hi[a]);
            let (side, beyond) = if x < lo {
                (Side::Low, lo - x)
            } else if x >= hi {
                (Side::High, x - hi)
            } else {
                continue;
            };
            match boundaries.get(a, side) {
                BoundaryKind::Outflow => demote = true,
                BoundaryKind::Free if free::escaped(beyond, domain.length(a)) => remove = true,
                BoundaryKind::Recycle => {
                    let state =
                        boundaries.inflow[a].expect("validated: recycle has an inflow state");
                    recycle(p, i, a, side, beyond, &state, domain, setup)?;
                    if counts(p, i) {
                        events.created += 1;
                        events.removed += 1;
                    }
                }
                _ => {}
            }
        }
        if remove {
            events.removed += counts(p, i) as usize;
            p.remove_gas(i, *gas);
            *gas -= 1;
        } else if demote {
            events.removed += counts(p, i) as usize;
            // The row moves to the start of the boundary rows.
            p.swap(i, *gas - 1);
            *gas -= 1;
            p.kind[*gas] = Kind::OutflowBuffer;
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
                    .any(|(a, side)| domain.inside(&x, a, side) < -reach);
                if gone {
                    p.swap_remove(i); // the last row is a boundary row too
                    continue;
                }
            }
            Kind::InflowBuffer => {
                let x = p.position[i];
                let entered = boundaries
                    .sides(BoundaryKind::Inflow)
                    .find(|&(a, side)| domain.inside(&x, a, side) >= 0.0);
                if let Some((a, side)) = entered {
                    let state = boundaries.inflow[a].expect("validated: inflow has a state");
                    let mut upstream = x;
                    upstream[a] -= side.inward() * setup.inflow_depth[a];
                    let (mass, h) = (p.mass[i], p.smoothing_length[i]);
                    let id = successor(p.id[i])?;
                    events.created += counts(p, i) as usize;
                    // The new buffer particle is its predecessor's part's
                    // (when the gas is split): a copy's successor a copy.
                    let part = owned.map(|k| p.extra[k].values[i]);
                    // Promote: the row joins the gas rows.
                    p.kind[i] = Kind::Gas;
                    p.swap(i, *gas);
                    *gas += 1;
                    p.try_push(
                        id,
                        NewParticle {
                            kind: Kind::InflowBuffer,
                            position: upstream,
                            velocity: state.velocity,
                            mass,
                            density: state.density,
                            internal_energy: setup
                                .gas
                                .internal_energy(state.density, state.pressure),
                            smoothing_length: h,
                        },
                    )?;
                    if let (Some(k), Some(v)) = (owned, part) {
                        if let Some(last) = p.extra[k].values.last_mut() {
                            *last = v;
                        }
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    Ok(events)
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
    domain: &Domain<D>,
    reach: f64,
    setup: &FlowSetup<D>,
    next_id: &mut u64,
) -> Result<[f64; D]> {
    let eta = setup.eta;
    let mut depth = [0.0; D];
    for (a, side) in boundaries.sides(BoundaryKind::Inflow) {
        let key = format!("boundary.{}.{}", AXIS_NAMES[a], side.name());
        let state = boundaries.inflow[a].expect("validated: inflow has a state");
        let n = particles.len();
        let Some((spacing, d)) = lattice_depth(particles, a, side, domain, reach) else {
            return Err(Error::arg(
                key,
                "inflow needs gas next to the side (a lattice starting half a spacing inside)",
            ));
        };
        depth[a] = d;
        let e = setup.gas.internal_energy(state.density, state.pressure);
        for i in 0..n {
            let x = particles.position[i];
            let inside_by = domain.inside(&x, a, side);
            if !particles.kind[i].is_gas() || inside_by < 0.0 || inside_by >= d - 0.25 * spacing {
                continue;
            }
            let mut y = x;
            y[a] -= side.inward() * d;
            let mass = particles.mass[i];
            particles.try_push(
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
            )?;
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
    domain: &Domain<D>,
    reach: f64,
) -> Option<(f64, f64)> {
    let nearest = (0..particles.len())
        .filter(|&i| particles.kind[i].is_gas())
        .map(|i| domain.inside(&particles.position[i], a, side))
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
    domain: &Domain<D>,
    reach: f64,
    setup: &FlowSetup<D>,
    next_id: &mut u64,
) -> Result<usize> {
    let before = particles.len();
    for (a, side) in boundaries.sides(BoundaryKind::Outflow) {
        let Some((spacing, d)) = lattice_depth(particles, a, side, domain, reach) else {
            continue;
        };
        if 0.5 * spacing > reach {
            continue; // the gas does not reach the side
        }
        let n = particles.len();
        for i in 0..n {
            let x = particles.position[i];
            let inside_by = domain.inside(&x, a, side);
            if !particles.kind[i].is_gas() || inside_by < 0.0 || inside_by >= d - 0.25 * spacing {
                continue;
            }
            let h = particles.smoothing_length[i];
            if d - inside_by > setup.support * h {
                continue;
            }
            let mut y = x;
            y[a] -= side.inward() * d;
            particles.try_push(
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
            )?;
            *next_id += 1;
        }
    }
    Ok(particles.len() - before)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;

    fn setup() -> FlowSetup<1> {
        FlowSetup {
            gas: IdealGas::new(1.4).unwrap(),
            eta: 2.0,
            support: 2.0,
            fixed_smoothing: true,
            inflow_depth: [0.1],
        }
    }

    fn unit_box() -> Domain<1> {
        Domain::new(Vector::<1>::new(0.0), Vector::<1>::new(1.0)).unwrap()
    }

    fn push(p: &mut Particles<1>, id: u64, kind: Kind, x: f64, v: f64) {
        p.push(
            id,
            NewParticle {
                kind,
                position: Vector::<1>::new(x),
                velocity: Vector::<1>::new(v),
                mass: 0.01,
                density: 1.0,
                internal_energy: 2.5,
                smoothing_length: 0.1,
            },
        );
    }

    #[test]
    fn recycled_gas_re_enters_the_same_distance_inside_as_a_new_particle() {
        let mut b = Boundaries::<1>::default();
        b.low[0] = BoundaryKind::Recycle;
        b.high[0] = BoundaryKind::Recycle;
        let state = InflowState {
            density: 2.0,
            pressure: 1.0,
            velocity: Vector::<1>::new(0.5),
        };
        b.inflow[0] = Some(state);
        let mut p = Particles::<1>::default();
        push(&mut p, 0, Kind::Gas, 0.5, 0.5);
        push(&mut p, 1, Kind::Gas, 1.05, 0.7);
        let mut gas = 2;
        let events = apply_flow_boundaries(&mut p, &mut gas, &b, &unit_box(), &setup()).unwrap();
        assert_eq!(
            events,
            BoundaryEvents {
                created: 1,
                removed: 1
            }
        );
        assert_eq!((gas, p.len()), (2, 2));
        assert_eq!(
            p.id[1],
            1 + ID_GENERATION,
            "a new id, its predecessor's successor"
        );
        assert!((p.position[1][0] - 0.05).abs() < 1e-15);
        assert_eq!(p.velocity[1][0], 0.5);
        assert_eq!(p.density[1], 2.0);
        assert_eq!(p.internal_energy[1], setup().gas.internal_energy(2.0, 1.0));
        assert_eq!(p.smoothing_length[1], 0.1, "fixed h is kept");
        assert_eq!(
            (p.id[0], p.position[0][0]),
            (0, 0.5),
            "gas inside is untouched"
        );
    }

    #[test]
    fn free_sides_drop_only_gas_beyond_one_box_length() {
        let b = Boundaries::<1>::default();
        let mut p = Particles::<1>::default();
        push(&mut p, 0, Kind::Gas, 2.5, 1.0);
        push(&mut p, 1, Kind::Gas, 1.5, 1.0);
        push(&mut p, 2, Kind::Gas, -0.5, -1.0);
        push(&mut p, 3, Kind::MorrisWall, -0.05, 0.0);
        let mut gas = 3;
        let events = apply_flow_boundaries(&mut p, &mut gas, &b, &unit_box(), &setup()).unwrap();
        assert_eq!(
            events,
            BoundaryEvents {
                created: 0,
                removed: 1
            }
        );
        assert_eq!((gas, p.len()), (2, 3));
        let mut kept: Vec<u64> = p.id[..gas].to_vec();
        kept.sort();
        assert_eq!(kept, vec![1, 2]);
        assert_eq!(
            p.kind[2],
            Kind::MorrisWall,
            "boundary rows stay after the gas"
        );
    }

    #[test]
    fn outflow_takes_leaving_gas_into_its_buffer_and_inflow_promotes_its_own() {
        let mut b = Boundaries::<1>::default();
        b.low[0] = BoundaryKind::Inflow;
        b.high[0] = BoundaryKind::Outflow;
        b.inflow[0] = Some(InflowState {
            density: 1.0,
            pressure: 1.0,
            velocity: Vector::<1>::new(1.0),
        });
        let mut p = Particles::<1>::default();
        push(&mut p, 0, Kind::Gas, 0.5, 1.0);
        push(&mut p, 1, Kind::Gas, 1.01, 1.0); // crossed the outflow side
        push(&mut p, 2, Kind::InflowBuffer, 0.02, 1.0); // entered the box
        push(&mut p, 3, Kind::OutflowBuffer, 1.5, 1.0); // beyond its support: deleted
        let mut gas = 2;
        let events = apply_flow_boundaries(&mut p, &mut gas, &b, &unit_box(), &setup()).unwrap();
        assert_eq!(
            events,
            BoundaryEvents {
                created: 1,
                removed: 1
            }
        );
        assert_eq!((gas, p.len()), (2, 4));
        assert_eq!(p.id[..2], [0, 2], "the inflow particle joined the gas");
        assert!(p.kind[..2].iter().all(|k| k.is_gas()));
        assert_eq!((p.id[2], p.kind[2]), (1, Kind::OutflowBuffer));
        assert_eq!(
            (p.id[3], p.kind[3]),
            (2 + ID_GENERATION, Kind::InflowBuffer),
            "the new buffer particle continues the promoted one's id"
        );
        assert!(
            (p.position[3][0] - (0.02 - 0.1)).abs() < 1e-15,
            "one depth upstream"
        );
    }

    #[test]
    fn created_ids_do_not_depend_on_row_order_and_run_out_with_an_error() {
        let mut b = Boundaries::<1>::default();
        b.low[0] = BoundaryKind::Recycle;
        b.high[0] = BoundaryKind::Recycle;
        b.inflow[0] = Some(InflowState {
            density: 1.0,
            pressure: 1.0,
            velocity: Vector::<1>::new(1.0),
        });
        let ids = |order: [usize; 3]| {
            let mut p = Particles::<1>::default();
            let x = [1.01, 0.5, 1.02];
            for k in order {
                push(&mut p, k as u64, Kind::Gas, x[k], 1.0);
            }
            let mut gas = 3;
            apply_flow_boundaries(&mut p, &mut gas, &b, &unit_box(), &setup()).unwrap();
            let mut ids: Vec<u64> = p.id.clone();
            ids.sort();
            ids
        };
        let expected = vec![1, ID_GENERATION, 2 + ID_GENERATION];
        assert_eq!(ids([0, 1, 2]), expected);
        assert_eq!(ids([2, 1, 0]), expected);
        let mut p = Particles::<1>::default();
        push(&mut p, u64::MAX - 3, Kind::Gas, 1.01, 1.0);
        let err = apply_flow_boundaries(&mut p, &mut 1, &b, &unit_box(), &setup()).unwrap_err();
        assert!(err.to_string().contains("replaced 16777215 times"), "{err}");
    }
}
