//! Monaghan walls (seed section 2.1): one layer of fixed virtual particles
//! on the wall plane with a constant state. They enter the gas sums as
//! neighbours (their pressure and viscosity along the wall's normal only:
//! free slip) and the wall pushes gas away with the seed's
//! Lennard-Jones-type force f(r) = (D/r)[(r0/r)^p1 − (r0/r)^p2], which also
//! limits the time step and stores energy while gas is within r0.
//!
//! The force acts along the wall's normal with r the gas particle's distance
//! from the plane: the force of the wall particle at its foot on the plane,
//! the same in 1D, where the layer is one particle on the plane. In 2D and
//! 3D the sum of every wall particle's force along its own separation, as
//! the seed writes it, is corrugated along the wall: gas sliding along it
//! lost 2.7 % of its momentum in one box crossing (6.4 % with the quintic
//! spline, whose sums reach three layers of gas), the repulsion's energy was
//! not the potential of the force the gas felt (energy drift 2.2e-4 on the
//! 2D wall tube against 5.3e-6 now), and gas could slip between two wall
//! particles, which the layer's double density along the wall prevented.

use super::{push_copy, Boundaries, BoundaryKind};
use crate::domain::{Domain, Side};
use crate::eos::IdealGas;
use crate::hydro::Rates;
use crate::math::Vector;
use crate::parallel::Exec;
use crate::particles::{Kind, Particles};
use crate::Result;
use serde::{Deserialize, Serialize};

/// The seed's wall force f(r) = (D/r)[(r0/r)^p1 − (r0/r)^p2] for r < r0, per
/// unit mass, along the separation from the wall particle. Unset strength D
/// and range r0 are derived from the gas when the walls are created
/// (see [`create`]).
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

/// (|v| + c)² of a gas particle: the largest over the gas sets the walls'
/// repulsion ([`create`]).
pub fn signal_speed2<const D: usize>(
    gas_law: &IdealGas,
    velocity: &Vector<D>,
    internal_energy: f64,
) -> f64 {
    let s = velocity.norm() + gas_law.sound_speed_of_energy(internal_energy);
    s * s
}

/// Create the Monaghan wall particles: one layer on each wall side, the gas
/// within one local spacing (m/ρ)^(1/D) of the side projected onto it (for a
/// lattice, its first row), twice as fine along the wall in 2D and 3D. Axes are
/// treated in turn and earlier Monaghan particles are projected too, so a corner between two walls gets its
/// particle. Wall particles keep the projected particle's mass, density,
/// energy and h, at rest.
///
/// Returns the walls with, per axis and side, the repulsion with defaults resolved: range r0
/// = the mean distance of the projected gas from the wall (half a spacing for
/// the scenes' cell-centred lattices), so that the force starts where the gas
/// starts and stores no energy at t = 0; strength D = max over the gas of
/// (|v| + c)², the square of the largest signal speed of the initial state.
pub fn create<const D: usize>(
    particles: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    domain: &Domain<D>,
    gas_law: &IdealGas,
    speed2_floor: f64,
    next_id: &mut u64,
) -> Result<MonaghanWalls<D>> {
    let mut forces = [[WallForce::default(); 2]; D];
    let gas = |k: Kind| k.is_gas();
    let speed2 = (0..particles.len())
        .filter(|&i| gas(particles.kind[i]))
        .map(|i| {
            signal_speed2(
                gas_law,
                &particles.velocity[i],
                particles.internal_energy[i],
            )
        })
        .fold(speed2_floor, f64::max);
    for (a, side) in boundaries.sides(BoundaryKind::MonaghanWall) {
        let wall = domain.plane(a, side);
        let n = particles.len();
        let (mut gap_sum, mut count) = (0.0, 0usize);
        for i in 0..n {
            let kind = particles.kind[i];
            if !(gas(kind) || kind == Kind::MonaghanWall) {
                continue;
            }
            let x = particles.position[i];
            let spacing = (particles.mass[i] / particles.density[i]).powf(1.0 / D as f64);
            let d = domain.inside(&x, a, side);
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
                push_copy(particles, i, Kind::MonaghanWall, y, next_id)?;
                continue;
            }
            // Along the wall the layer is twice as fine as the gas (2^(D−1)
            // particles of mass m/2^(D−1) per projected particle). That kept
            // gas from slipping between wall particles when each pushed on
            // its own; the plane's force does not need it, but the gas's
            // sums next to the wall were measured with it.
            let copies = 1usize << (D - 1);
            let first = particles.len();
            for c in 0..copies {
                let mut z = y;
                for (bit, t) in (0..D).filter(|&t| t != a).enumerate() {
                    if c >> bit & 1 == 1 {
                        z[t] += 0.5 * spacing;
                    }
                }
                push_copy(particles, i, Kind::MonaghanWall, z, next_id)?;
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
    Ok(MonaghanWalls { forces })
}

/// The Monaghan walls of a box once created: the repulsion of each wall
/// side with its defaults resolved (zero on sides that are not Monaghan walls).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonaghanWalls<const D: usize> {
    pub forces: [[WallForce; 2]; D],
}

impl<const D: usize> MonaghanWalls<D> {
    /// Add the wall repulsion to the accelerations of the gas rows
    /// (`rates[i]` for row i < gas): for every Monaghan wall side, f(d) along
    /// its inward normal, d the particle's distance from the wall plane.
    pub fn add_repulsion(
        &self,
        exec: Exec,
        position: &[Vector<D>],
        boundaries: &Boundaries<D>,
        domain: &Domain<D>,
        rates: &mut [Rates<D>],
    ) {
        exec.for_each(rates, |i, rate| {
            self.for_each_side(boundaries, domain, &position[i], |a, inward, force, d| {
                rate.acceleration[a] += inward * force.magnitude(d);
            });
        });
    }

    /// The time-step limit of the wall force (before the Courant factor).
    /// The force is far stiffer than the pressure forces: a gas particle held
    /// by it oscillates with ω² = |df/dd|. So for every gas particle within 2 r0
    /// of a wall plane, Δt3 = |df/dd|^(−½) at min(d, r0) (at r0,
    /// r0/(D(p1 − p2))^½), the analogue of eq. 23 for a force that changes over
    /// a length much shorter than h. Without it the RK2 steps across the steep
    /// part of the force and gains energy (measured: gas at rest between
    /// Monaghan walls heats by 0.9 % in t = 0.1 at K = 0.3).
    pub fn timestep(
        &self,
        exec: Exec,
        position: &[Vector<D>],
        boundaries: &Boundaries<D>,
        domain: &Domain<D>,
    ) -> f64 {
        exec.map_reduce(
            position.len(),
            f64::INFINITY,
            |i| {
                let mut stiffness = 0.0f64;
                self.for_each_side(boundaries, domain, &position[i], |_, _, f, d| {
                    if d < 2.0 * f.range {
                        stiffness = stiffness.max(f.stiffness(d.min(f.range)));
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

    /// The energy stored in the wall repulsion: Σ over gas i and Monaghan
    /// wall sides of m_i φ(d), d the distance from the plane.
    pub fn energy(
        &self,
        p: &Particles<D>,
        gas: usize,
        boundaries: &Boundaries<D>,
        domain: &Domain<D>,
    ) -> f64 {
        let mut total = 0.0;
        for i in 0..gas {
            self.for_each_side(boundaries, domain, &p.position[i], |_, _, f, d| {
                total += p.mass[i] * f.potential(d);
            });
        }
        total
    }

    /// Call `f(axis, inward, force, d)` for every Monaghan wall side whose
    /// plane lies within 2 r0 of `x` on the inside (d > 0 its distance,
    /// `inward` +1 on a low side and −1 on a high side).
    #[inline]
    fn for_each_side<F: FnMut(usize, f64, &WallForce, f64)>(
        &self,
        boundaries: &Boundaries<D>,
        domain: &Domain<D>,
        x: &Vector<D>,
        mut f: F,
    ) {
        for (a, side) in boundaries.sides(BoundaryKind::MonaghanWall) {
            let force = &self.forces[a][side.index()];
            let d = domain.inside(x, a, side);
            if d > 0.0 && d < 2.0 * force.range {
                let inward = match side {
                    Side::Low => 1.0,
                    Side::High => -1.0,
                };
                f(a, inward, force, d);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::NewParticle;

    fn force() -> WallForce {
        WallForce {
            strength: 2.0,
            range: 0.1,
            p1: 12,
            p2: 6,
        }
    }

    #[test]
    fn the_force_vanishes_at_r0_and_is_minus_the_slope_of_its_potential() {
        let f = force();
        assert_eq!(f.magnitude(0.1), 0.0);
        assert_eq!(f.magnitude(0.2), 0.0);
        assert_eq!(f.potential(0.1), 0.0);
        for r in [0.05, 0.08, 0.095] {
            let dr = 1e-7;
            let slope = (f.potential(r + dr) - f.potential(r - dr)) / (2.0 * dr);
            assert!(
                (slope + f.magnitude(r)).abs() < 1e-5 * f.magnitude(r).abs(),
                "r = {r}"
            );
            let ds = (f.magnitude(r + dr) - f.magnitude(r - dr)) / (2.0 * dr);
            assert!(
                (ds.abs() - f.stiffness(r)).abs() < 1e-5 * f.stiffness(r),
                "r = {r}"
            );
        }
        assert!(f.magnitude(0.05) > 0.0, "repulsive inside r0");
    }

    /// A 1D column of gas on a lattice of spacing 0.1 in [0, 1].
    fn column() -> Particles<1> {
        let mut p = Particles::<1>::default();
        for k in 0..10 {
            p.push(
                k,
                NewParticle {
                    kind: Kind::Gas,
                    position: Vector::<1>::new(0.05 + 0.1 * k as f64),
                    velocity: Vector::<1>::new(0.0),
                    mass: 0.1,
                    density: 1.0,
                    internal_energy: 2.5,
                    smoothing_length: 0.2,
                },
            );
        }
        p
    }

    #[test]
    fn one_layer_on_each_wall_plane_with_the_range_and_strength_of_the_gas() {
        let domain = Domain::<1>::new(Vector::<1>::new(0.0), Vector::<1>::new(1.0)).unwrap();
        let mut b = Boundaries::<1>::default();
        b.set(0, Side::Low, BoundaryKind::MonaghanWall);
        b.set(0, Side::High, BoundaryKind::MonaghanWall);
        let mut p = column();
        let mut next_id = 10;
        let gas = IdealGas::new(1.4).unwrap();
        let walls = create(&mut p, &b, &domain, &gas, 0.0, &mut next_id).unwrap();
        assert_eq!(p.len(), 12);
        assert_eq!(next_id, 12);
        assert_eq!(p.position[10][0], 0.0);
        assert_eq!(p.position[11][0], 1.0);
        assert!(p.kind[10..].iter().all(|&k| k == Kind::MonaghanWall));
        let c = gas.sound_speed_of_energy(2.5);
        for side in walls.forces[0] {
            assert!((side.range - 0.05).abs() < 1e-12, "r0 = half a spacing");
            assert!((side.strength - c * c).abs() < 1e-12, "D = (|v| + c)²");
        }
        // Gas right at r0 stores no energy; gas pushed closer does.
        assert!(walls.energy(&p, 10, &b, &domain).abs() < 1e-12);
        p.position[0][0] = 0.03;
        assert!(walls.energy(&p, 10, &b, &domain) > 0.0);
    }

    #[test]
    fn the_repulsion_pushes_gas_inside_r0_away_from_the_wall_and_limits_the_step() {
        let domain = Domain::<1>::new(Vector::<1>::new(0.0), Vector::<1>::new(1.0)).unwrap();
        let mut b = Boundaries::<1>::default();
        b.set(0, Side::Low, BoundaryKind::MonaghanWall);
        let mut p = column();
        let mut next_id = 10;
        let walls = create(
            &mut p,
            &b,
            &domain,
            &IdealGas::new(1.4).unwrap(),
            0.0,
            &mut next_id,
        )
        .unwrap();
        p.position[0][0] = 0.03;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let exec = Exec::new(&pool, p.len());
        let mut rates = vec![Rates::<1>::default(); 10];
        walls.add_repulsion(exec, &p.position, &b, &domain, &mut rates);
        let f = walls.forces[0][0];
        assert!((rates[0].acceleration[0] - f.magnitude(0.03)).abs() < 1e-9 * f.magnitude(0.03));
        assert!(rates[1..].iter().all(|r| r.acceleration[0] == 0.0));
        let dt = walls.timestep(exec, &p.position[..10], &b, &domain);
        assert!((dt - f.stiffness(0.03).sqrt().recip()).abs() < 1e-12 * dt);
    }
}
