//! Morris walls (seed section 2.2): fixed virtual particles outside the box,
//! mirrored from the gas, that take part in the gas sums with zero velocity.
//! Their pressure and energy are taken from the adjacent gas after every
//! density pass.

use super::{push_copy, Boundaries, BoundaryKind};
use crate::domain::Domain;
use crate::eos::IdealGas;
use crate::kernel::Kernel;
use crate::particles::{Kind, Particles};
use crate::search::{Geometry, PairList};
use crate::Result;

/// How deep the wall layers reach behind the wall, for gas whose largest h
/// is `h_max`: gas sees wall particles within the kernel support (`support`
/// h); with summation density those need a full support of wall particles
/// behind them, and with adaptive h room for h to grow next to the wall.
pub fn depth(support: f64, h_max: f64, sums_density: bool, adapts_smoothing: bool) -> f64 {
    let mut depth = if sums_density { 2.0 } else { 1.0 } * support * h_max;
    if adapts_smoothing {
        depth *= 1.25;
    }
    depth
}

/// Create the Morris wall particles: the gas within `depth` of each wall side
/// is mirrored across the wall. For gas on a lattice (the scenes') this
/// continues the lattice outside the box, layer by layer; axes are treated in
/// turn, so corners between two walls are filled too. Wall particles take the
/// mirrored gas particle's mass, density, energy and h, with zero velocity.
/// Returns the number of particles created ([`crate::Error::OutOfMemory`]
/// if the columns cannot grow).
pub fn create<const D: usize>(
    particles: &mut Particles<D>,
    boundaries: &Boundaries<D>,
    domain: &Domain<D>,
    depth: f64,
    next_id: &mut u64,
) -> Result<usize> {
    let before = particles.len();
    for (a, side) in boundaries.sides(BoundaryKind::MorrisWall) {
        let wall = domain.plane(a, side);
        let n = particles.len();
        for i in 0..n {
            let x = particles.position[i];
            let d = domain.inside(&x, a, side);
            if !matches!(particles.kind[i], Kind::Gas | Kind::MorrisWall) || d < 0.0 || d >= depth {
                continue;
            }
            let mut y = x;
            y[a] = 2.0 * wall - x[a];
            push_copy(particles, i, Kind::MorrisWall, y, next_id)?;
        }
    }
    Ok(particles.len() - before)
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
pub fn take_gas_state<K: Kernel, const D: usize>(
    p: &mut Particles<D>,
    gas: usize,
    pairs: &PairList,
    geometry: &Geometry<D>,
    gas_law: &IdealGas,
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
            let density = gas_law.density(pressure, energy);
            let volume = p.mass[w] / p.density[w];
            p.density[w] = density;
            p.internal_energy[w] = energy;
            p.mass[w] = density * volume;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Side;
    use crate::kernel::CubicSpline;
    use crate::math::Vector;
    use crate::particles::NewParticle;
    use crate::search::CellList;

    /// Gas on a lattice of spacing 0.1 in [0, 1], pressure rising with x.
    fn column(gas: &IdealGas) -> Particles<1> {
        let mut p = Particles::<1>::default();
        for k in 0..10 {
            let (density, pressure) = (1.0, 1.0 + 0.1 * k as f64);
            p.push(
                k,
                NewParticle {
                    kind: Kind::Gas,
                    position: Vector::<1>::new(0.05 + 0.1 * k as f64),
                    velocity: Vector::<1>::new(0.0),
                    mass: 0.1,
                    density,
                    internal_energy: gas.internal_energy(density, pressure),
                    smoothing_length: 0.2,
                },
            );
            let e = p.internal_energy[k as usize];
            p.pressure[k as usize] = gas.pressure(density, e);
        }
        p
    }

    #[test]
    fn the_depth_grows_with_summation_density_and_adaptive_h() {
        assert_eq!(depth(2.0, 0.1, false, false), 0.2);
        assert_eq!(depth(2.0, 0.1, true, false), 0.4);
        assert_eq!(depth(2.0, 0.1, true, true), 0.5);
    }

    #[test]
    fn walls_mirror_the_lattice_and_take_the_state_of_the_gas_next_to_them() {
        let gas_law = IdealGas::new(1.4).unwrap();
        let domain = Domain::<1>::new(Vector::<1>::new(0.0), Vector::<1>::new(1.0)).unwrap();
        let mut b = Boundaries::<1>::default();
        b.set(0, Side::Low, BoundaryKind::MorrisWall);
        let mut p = column(&gas_law);
        let mut next_id = 10;
        // Three layers: 0.3 deep.
        assert_eq!(create(&mut p, &b, &domain, 0.3, &mut next_id).unwrap(), 3);
        let mirrored: Vec<f64> = p.position[10..].iter().map(|x| x[0]).collect();
        for (got, want) in mirrored.iter().zip([-0.05, -0.15, -0.25]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert!(p.velocity[10..].iter().all(|v| v[0] == 0.0));
        let mut cells = CellList::new();
        cells
            .rebuild(
                &p.position,
                &Vector::<1>::new(-0.3),
                &domain.hi,
                [false],
                0.4,
            )
            .unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let mut pairs = PairList::default();
        pairs
            .build(
                crate::parallel::Exec::new(&pool, p.len()),
                &cells,
                &p.position,
                &p.smoothing_length,
                2.0,
            )
            .unwrap();
        let geometry = Geometry::new(&domain.lo, &domain.hi, [false]);
        let volume = p.mass[10] / p.density[10];
        take_gas_state::<CubicSpline, 1>(&mut p, 10, &pairs, &geometry, &gas_law);
        // The wall's pressure is the Shepard mean of the gas pressures it sees:
        // between the lowest and the highest, weighted to the nearest.
        let pw = gas_law.pressure(p.density[10], p.internal_energy[10]);
        assert!(pw > 1.0 && pw < 1.2, "p_w = {pw}");
        assert!(
            (p.mass[10] / p.density[10] - volume).abs() < 1e-15,
            "the volume is kept"
        );
        assert!(p.internal_energy[10] > 0.0 && p.density[10] > 0.0);
    }
}
