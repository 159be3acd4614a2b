//! The seed's SPH scheme as gather passes: density (summation, or the
//! continuity rate of eq. 7), and the pair sums of eqs. 7–9 with the Monaghan
//! viscosity of eqs. 11–12. Each pass writes only its own particle, so results
//! do not depend on the number of threads.

use crate::kernel::Kernel;
use crate::math::Vector;
use crate::neighbours::CellList;
use crate::particles::Particles;
use rayon::prelude::*;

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
    pub needs_larger_cells: bool,
    /// Largest number of Newton iterations any particle needed.
    pub max_iterations: u32,
}

/// Summation density ρ_i = Σ_j m_j W(r_ij, h_i) with fixed h.
pub fn summation_density<K: Kernel, const D: usize>(p: &mut Particles<D>, cells: &CellList<D>) {
    let (position, mass) = (&p.position, &p.mass);
    p.density
        .par_iter_mut()
        .zip(p.smoothing_length.par_iter())
        .enumerate()
        .for_each(|(i, (rho, &h))| {
            let mut sum = 0.0;
            cells.for_each_neighbour(&position[i], K::SUPPORT * h, |j, _dx, r2| {
                sum += mass[j] * K::w::<D>(r2.sqrt(), h);
            });
            *rho = sum;
        });
}

/// Summation density with the smoothing length solved consistently,
/// h_i = η (m_i/ρ_i)^(1/D), by Newton–Raphson on
/// ρ_sum(h) − m(η/h)^D = 0, each particle on its own (gather).
/// `h_cap` is half the cell size: h may not exceed it.
pub fn adaptive_density<K: Kernel, const D: usize>(
    p: &mut Particles<D>,
    cells: &CellList<D>,
    eta: f64,
    h_cap: f64,
) -> DensityPass {
    const TOLERANCE: f64 = 1e-6;
    const MAX_ITERATIONS: u32 = 30;
    let eta_d = eta.powi(D as i32);
    let (position, mass) = (&p.position, &p.mass);
    let (capped, iterations) = p
        .density
        .par_iter_mut()
        .zip(p.smoothing_length.par_iter_mut())
        .enumerate()
        .map(|(i, (rho, h_out))| {
            let x = &position[i];
            let m = mass[i];
            let mut h = h_out.min(h_cap);
            let mut capped = false;
            let mut iterations = 0;
            loop {
                iterations += 1;
                let (mut sum, mut dsum) = (0.0, 0.0);
                cells.for_each_neighbour(x, K::SUPPORT * h, |j, _dx, r2| {
                    let r = r2.sqrt();
                    sum += mass[j] * K::w::<D>(r, h);
                    dsum += mass[j] * K::dw_dh::<D>(r, h);
                });
                let target = m * eta_d / h.powi(D as i32);
                let f = sum - target;
                let fp = dsum + D as f64 * target / h;
                let mut h_new = if fp != 0.0 { h - f / fp } else { h * 1.2 };
                h_new = h_new.clamp(0.7 * h, 1.3 * h);
                let converged = (h_new - h).abs() < TOLERANCE * h;
                if converged || iterations >= MAX_ITERATIONS {
                    *rho = sum;
                    *h_out = h;
                    break;
                }
                if h_new > h_cap {
                    if h >= h_cap {
                        capped = true;
                        *rho = sum;
                        *h_out = h;
                        break;
                    }
                    h_new = h_cap;
                }
                h = h_new;
            }
            (capped, iterations)
        })
        .reduce(|| (false, 0), |a, b| (a.0 || b.0, a.1.max(b.1)));
    DensityPass {
        needs_larger_cells: capped,
        max_iterations: iterations,
    }
}

/// Pair sums of the continuity (7), energy (8) and momentum (9) equations with
/// the Monaghan viscosity (11–12). With `UNIFORM_H` every particle has the
/// same h; otherwise the kernel gradient is the mean of ∇W(h_i) and ∇W(h_j),
/// which keeps the sums antisymmetric (momentum and energy conserved).
pub fn rates<K: Kernel, const D: usize, const UNIFORM_H: bool>(
    p: &Particles<D>,
    cells: &CellList<D>,
    viscosity: &Viscosity,
    out: &mut [Rates<D>],
) {
    let h_max = p.smoothing_length.iter().fold(0.0f64, |a, &h| a.max(h));
    let radius = K::SUPPORT * h_max;
    let Viscosity {
        alpha,
        beta,
        epsilon,
    } = *viscosity;
    let eps2 = epsilon * epsilon;
    out.par_iter_mut().enumerate().for_each(|(i, rate)| {
        let xi = p.position[i];
        let vi = p.velocity[i];
        let hi = p.smoothing_length[i];
        let rhoi = p.density[i];
        let ci = p.sound_speed[i];
        let pi_term = p.pressure[i] / (rhoi * rhoi);
        let mut acc = Vector::<D>::zeros();
        let (mut drho, mut de, mut max_mu) = (0.0f64, 0.0f64, 0.0f64);
        let search = if UNIFORM_H { K::SUPPORT * hi } else { radius };
        cells.for_each_neighbour(&xi, search, |j, dx, r2| {
            if r2 == 0.0 {
                return;
            }
            let hj = p.smoothing_length[j];
            let r = r2.sqrt();
            let (grad, h_pair) = if UNIFORM_H {
                (K::grad_w::<D>(&dx, r, hi), hi)
            } else {
                if r >= K::SUPPORT * hi.max(hj) {
                    return;
                }
                (
                    (K::grad_w::<D>(&dx, r, hi) + K::grad_w::<D>(&dx, r, hj)) * 0.5,
                    0.5 * (hi + hj),
                )
            };
            let mj = p.mass[j];
            let rhoj = p.density[j];
            let vij = vi - p.velocity[j];
            let vr = vij.dot(&dx);
            // Monaghan viscosity (eqs. 11–12): only for approaching pairs.
            let visc = if vr < 0.0 {
                let mu = h_pair * vr / (r2 + eps2 * h_pair * h_pair);
                max_mu = max_mu.max(-mu);
                let c_mean = 0.5 * (ci + p.sound_speed[j]);
                let rho_mean = 0.5 * (rhoi + rhoj);
                (-alpha * c_mean * mu + beta * mu * mu) / rho_mean
            } else {
                0.0
            };
            let pair = pi_term + p.pressure[j] / (rhoj * rhoj) + visc;
            let vgrad = vij.dot(&grad);
            acc -= grad * (mj * pair);
            de += 0.5 * mj * pair * vgrad;
            drho += mj * vgrad;
        });
        *rate = Rates {
            acceleration: acc,
            density_rate: drho,
            energy_rate: de,
            max_mu,
        };
    });
}
