//! The seed's SPH scheme as gather passes: density (summation, or the
//! continuity rate of eq. 7), and the pair sums of eqs. 7–9 with the Monaghan
//! viscosity of eqs. 11–12. Each pass writes only its own particle, so results
//! do not depend on the number of threads.

use crate::config::EnergyEquation;
use crate::kernel::Kernel;
use crate::math::Vector;
use crate::pairs::{Geometry, PairList};
use crate::parallel::Exec;
use crate::particles::{Kind, Particles};

/// Monaghan artificial viscosity parameters (eqs. 11–12).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Viscosity {
    pub alpha: f64,
    pub beta: f64,
    pub epsilon: f64,
}

impl Default for Viscosity {
    fn default() -> Self {
        Viscosity {
            alpha: 1.0,
            beta: 2.0,
            epsilon: 0.1,
        }
    }
}

/// Time derivatives of one particle plus what the time step needs.
#[derive(Clone, Copy, Debug)]
pub struct Rates<const D: usize> {
    /// dv/dt (eq. 9).
    pub acceleration: Vector<D>,
    /// dρ/dt (eq. 7); used only with continuity density.
    pub density_rate: f64,
    /// dE/dt (eq. 8).
    pub energy_rate: f64,
    /// max_j |μ_ij| (eq. 12), for the Courant term of eq. 24.
    pub max_mu: f64,
}

impl<const D: usize> Default for Rates<D> {
    fn default() -> Self {
        Rates {
            acceleration: Vector::<D>::zeros(),
            density_rate: 0.0,
            energy_rate: 0.0,
            max_mu: 0.0,
        }
    }
}

/// Outcome of the density pass.
#[derive(Clone, Copy, Debug, Default)]
pub struct DensityPass {
    /// Some particle's smoothing length wanted to exceed half the cell size:
    /// the caller must rebuild the cell list with larger cells and repeat.
    pub needs_wider_lists: bool,
}

/// What the pair loop of the rates needs of a neighbour, packed in one row
/// (one bounds check and one or two cache lines per neighbour), with the
/// divisions done once per particle instead of once per pair.
#[derive(Clone, Copy, Debug)]
pub struct PairFactor<const D: usize> {
    pub position: Vector<D>,
    pub velocity: Vector<D>,
    pub mass: f64,
    pub density: f64,
    pub smoothing_length: f64,
    pub sound_speed: f64,
    /// 1/h.
    pub inv_h: f64,
    /// σ_D / h^(D+1): |∇W| = grad_norm · |f'(q)|.
    pub grad_norm: f64,
    /// p/ρ², the pressure term of eqs. 8–9.
    pub pressure_term: f64,
}

impl<const D: usize> Default for PairFactor<D> {
    fn default() -> Self {
        PairFactor {
            position: Vector::<D>::zeros(),
            velocity: Vector::<D>::zeros(),
            mass: 0.0,
            density: 0.0,
            smoothing_length: 0.0,
            sound_speed: 0.0,
            inv_h: 0.0,
            grad_norm: 0.0,
            pressure_term: 0.0,
        }
    }
}

/// How a row takes part in the pair sums of a gas particle when the box has
/// boundary particles.
#[derive(Clone, Copy, Debug)]
pub struct NeighbourRole<const D: usize> {
    /// Components of the relative velocity that count: all ones for gas and
    /// flow buffers, the wall normal for a wall particle (both normals in a
    /// corner).
    pub slip: Vector<D>,
    /// Share of the pair's work p·v·∇W that goes to the gas particle's
    /// energy (eq. 8): ½ against gas, 1 against a particle of prescribed state.
    pub work_share: f64,
}

/// Fill `out` with the [`PairFactor`]s of the current state.
pub fn pair_factors<K: Kernel, const D: usize>(
    exec: Exec,
    p: &Particles<D>,
    out: &mut Vec<PairFactor<D>>,
) {
    out.resize(p.len(), PairFactor::default());
    let sigma = K::sigma(D);
    exec.for_each(out, |i, f| {
        let h = p.smoothing_length[i];
        let inv_h = 1.0 / h;
        let rho = p.density[i];
        *f = PairFactor {
            position: p.position[i],
            velocity: p.velocity[i],
            mass: p.mass[i],
            density: rho,
            smoothing_length: h,
            sound_speed: p.sound_speed[i],
            inv_h,
            grad_norm: sigma * inv_h.powi(D as i32 + 1),
            pressure_term: p.pressure[i] / (rho * rho),
        };
    });
}

/// Summation density ρ_i = Σ_j m_j W(r_ij, h_i) with fixed h (particles of
/// constant state keep theirs).
pub fn summation_density<K: Kernel, const D: usize>(
    exec: Exec,
    p: &mut Particles<D>,
    pairs: &PairList,
    geometry: &Geometry<D>,
) {
    let (position, mass, hs, kind) = (&p.position, &p.mass, &p.smoothing_length, &p.kind);
    let sigma = K::sigma(D);
    exec.for_each(&mut p.density, |i, rho| {
        if !kind[i].evolves() {
            return; // constant state
        }
        let inv_h = 1.0 / hs[i];
        let xi = position[i];
        let mut sum = 0.0;
        for &j in pairs.of(i) {
            let j = j as usize;
            let r2 = geometry.separation(&xi, &position[j]).norm_squared();
            sum += mass[j] * K::f(r2.sqrt() * inv_h, D);
        }
        *rho = sum * sigma * inv_h.powi(D as i32);
    });
}

/// Summation density with the smoothing length solved consistently,
/// h_i = η (m_i/ρ_i)^(1/D), by Newton–Raphson on
/// ρ_sum(h) − m(η/h)^D = 0, each particle on its own (gather).
/// h may grow to `growth` times its starting value (the pair lists hold the
/// pairs within that reach); a particle that wants more flags the pass.
pub fn adaptive_density<K: Kernel, const D: usize>(
    exec: Exec,
    p: &mut Particles<D>,
    pairs: &PairList,
    geometry: &Geometry<D>,
    eta: f64,
    growth: f64,
) -> DensityPass {
    const TOLERANCE: f64 = 1e-3;
    const MAX_ITERATIONS: u32 = 30;
    let eta_d = eta.powi(D as i32);
    let sigma = K::sigma(D);
    let dim = D as f64;
    let (position, mass, kind) = (&p.position, &p.mass, &p.kind);
    let capped_flag = std::sync::atomic::AtomicBool::new(false);
    exec.for_each2(&mut p.density, &mut p.smoothing_length, |i, rho, h_out| {
        if !kind[i].evolves() {
            return; // constant state
        }
        let x = position[i];
        let m = mass[i];
        let neighbours = pairs.of(i);
        let mut h = *h_out;
        let h_cap = growth * h;
        let mut capped = false;
        let mut iterations = 0;
        loop {
            iterations += 1;
            let inv_h = 1.0 / h;
            // Σ m_j f(q) and Σ m_j (D f + q f'), so that
            // ρ = σ/h^D Σ m f and ∂ρ/∂h = −σ/h^(D+1) Σ m (D f + q f').
            let (mut sum, mut dsum) = (0.0, 0.0);
            for &j in neighbours {
                let j = j as usize;
                let r2 = geometry.separation(&x, &position[j]).norm_squared();
                let q = r2.sqrt() * inv_h;
                let f = K::f(q, D);
                sum += mass[j] * f;
                dsum += mass[j] * (dim * f + q * K::df(q, D));
            }
            let norm = sigma * inv_h.powi(D as i32);
            let density = norm * sum;
            let drho_dh = -norm * inv_h * dsum;
            let target = m * eta_d * inv_h.powi(D as i32);
            let f = density - target;
            let fp = drho_dh + dim * target * inv_h;
            let mut h_new = if fp != 0.0 { h - f / fp } else { h * 1.2 };
            h_new = h_new.clamp(0.7 * h, 1.3 * h);
            let converged = (h_new - h).abs() < TOLERANCE * h;
            if converged || iterations >= MAX_ITERATIONS {
                *rho = density;
                *h_out = h;
                break;
            }
            if h_new > h_cap {
                if h >= h_cap {
                    capped = true;
                    *rho = density;
                    *h_out = h;
                    break;
                }
                h_new = h_cap;
            }
            h = h_new;
        }
        if capped {
            capped_flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    });
    DensityPass {
        needs_wider_lists: capped_flag.into_inner(),
    }
}

/// Pair sums of the continuity (7), energy (8) and momentum (9) equations with
/// the Monaghan viscosity (11–12); `energy` chooses eq. 8 as written or its
/// own-pressure form (see [`EnergyEquation`]). With `UNIFORM_H` every particle has the
/// same h; otherwise the kernel gradient is the mean of ∇W(h_i) and ∇W(h_j)
/// and h in μ_ij is the pair mean, which keeps the sums antisymmetric
/// (momentum and energy conserved).
///
/// With `BOUNDARY` (the box has boundary particles), `roles[j]` says how row
/// j takes part as a neighbour (see [`NeighbourRole`]): a gas–wall pair sees
/// only the velocity normal to the wall, so the viscosity of eqs. 11–12 does
/// not act as friction on gas sliding along a wall (free slip, as for an
/// inviscid gas); and a gas particle takes the whole work of a pair with a
/// particle of prescribed state, so that the gas energy is conserved against
/// walls at rest. Particles that do not evolve get zero rates.
#[allow(clippy::too_many_arguments)]
pub fn rates<K: Kernel, const D: usize, const UNIFORM_H: bool, const BOUNDARY: bool>(
    exec: Exec,
    factors: &[PairFactor<D>],
    kind: &[Kind],
    roles: &[NeighbourRole<D>],
    pairs: &PairList,
    geometry: &Geometry<D>,
    viscosity: &Viscosity,
    energy: EnergyEquation,
    out: &mut [Rates<D>],
) {
    let own_pressure = energy == EnergyEquation::Asymmetric;
    let Viscosity {
        alpha,
        beta,
        epsilon,
    } = *viscosity;
    let eps2 = epsilon * epsilon;
    exec.for_each(out, |i, rate| {
        if !kind[i].evolves() {
            *rate = Rates::default();
            return;
        }
        let me = &factors[i];
        let (xi, vi, hi, inv_hi, gni) = (
            me.position,
            me.velocity,
            me.smoothing_length,
            me.inv_h,
            me.grad_norm,
        );
        let (rhoi, ci, pti) = (me.density, me.sound_speed, me.pressure_term);
        let mut acc = Vector::<D>::zeros();
        let (mut drho, mut de, mut max_mu) = (0.0f64, 0.0f64, 0.0f64);
        for &j in pairs.of(i) {
            let fj = &factors[j as usize];
            let dx = geometry.separation(&xi, &fj.position);
            let r2 = dx.norm_squared();
            if r2 == 0.0 {
                continue;
            }
            let r = r2.sqrt();
            // |∇W|·r (f' ≤ 0), so that ∇_i W = dx · g / r².
            let g = if UNIFORM_H {
                gni * K::df(r * inv_hi, D)
            } else {
                0.5 * (gni * K::df(r * inv_hi, D) + fj.grad_norm * K::df(r * fj.inv_h, D))
            };
            if g == 0.0 {
                continue;
            }
            let (vij, share) = if BOUNDARY {
                let role = &roles[j as usize];
                (
                    (vi - fj.velocity).component_mul(&role.slip),
                    role.work_share,
                )
            } else {
                (vi - fj.velocity, 0.5)
            };
            let vr = vij.dot(&dx);
            // Monaghan viscosity (eqs. 11–12), only for approaching pairs
            // (v_ij·r_ij < 0); written without a branch: μ = 0 otherwise.
            let h_pair = if UNIFORM_H {
                hi
            } else {
                0.5 * (hi + fj.smoothing_length)
            };
            // One division for the three reciprocals 1/r, 1/(r² + ε²h²) and
            // 1/(ρ_i + ρ_j): divisions dominate the cost of a pair.
            let mu_den = r2 + eps2 * h_pair * h_pair;
            let rho_sum = rhoi + fj.density;
            let inv = 1.0 / (r * mu_den * rho_sum);
            let inv_r = inv * mu_den * rho_sum;
            let mu = h_pair * vr.min(0.0) * (inv * r * rho_sum);
            max_mu = max_mu.max(-mu);
            let c_mean = 0.5 * (ci + fj.sound_speed);
            let visc = (beta * mu - alpha * c_mean) * mu * 2.0 * (inv * r * mu_den);
            let g = g * inv_r;
            let mj = fj.mass;
            let mpg = mj * (pti + fj.pressure_term + visc) * g;
            acc -= dx * mpg;
            de += if own_pressure {
                // Σ m_j (p_i/ρ_i² + ½Π_ij) v_ij·∇_i W (EnergyEquation::Asymmetric).
                mj * (pti + 0.5 * visc) * g * vr
            } else {
                share * mpg * vr
            };
            drho += mj * g * vr;
        }
        *rate = Rates {
            acceleration: acc,
            density_rate: drho,
            energy_rate: de,
            max_mu,
        };
    });
}
