//! The force pass of the seed scheme: the pair sums of the continuity (7),
//! energy (8) and momentum (9) equations with the Monaghan viscosity of
//! eqs. 11–12. Each particle writes only its own row.

use crate::hydro::{ConductivitySignal, EnergyEquation, NeighbourRole, Rates, Viscosity};
use crate::kernel::Kernel;
use crate::math::Vector;
use crate::parallel::Exec;
use crate::particles::{Kind, Particles};
use crate::search::{Geometry, PairList};

/// What the force pass reads besides the pair factors: the scheme's
/// parameters and, for the conductivity, pressure and internal energy by row.
pub struct ForceParams<'a> {
    pub viscosity: Viscosity,
    pub energy: EnergyEquation,
    /// α_u of the artificial conductivity (0: off).
    pub conductivity: f64,
    pub conductivity_signal: ConductivitySignal,
    pub pressure: &'a [f64],
    pub internal_energy: &'a [f64],
    /// α per row, with a viscosity switch (else empty).
    pub alpha: &'a [f64],
    /// α_u per row, with a conductivity switch (else empty: α_u =
    /// `conductivity` for every pair).
    pub alpha_u: &'a [f64],
    /// γ − 1 (for pressure–energy SPH's weights (γ − 1) u_j).
    pub gamma_minus_one: f64,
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
    /// p/ρ², the pressure term of eqs. 8–9 (p/(Ω ρ²) with the grad-h terms).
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

/// Fill `out` with the [`PairFactor`]s of the current state; `omega`, the
/// grad-h Ω per row, divides the pressure term when given. With
/// `pressure_energy` = Some(γ − 1) the pressure term is pressure–energy
/// SPH's (γ − 1) u_i/P̄_i instead (p holds P̄ for the gas; for a boundary
/// row, whose p = (γ − 1) ρ u, it is 1/ρ), which the pair term multiplies
/// by (γ − 1) u_j.
pub fn pair_factors<K: Kernel, const D: usize>(
    exec: Exec,
    p: &Particles<D>,
    omega: Option<&[f64]>,
    pressure_energy: Option<f64>,
    out: &mut Vec<PairFactor<D>>,
) {
    out.resize(p.len(), PairFactor::default());
    let sigma = K::sigma(D);
    exec.for_each(out, |i, f| {
        let h = p.smoothing_length[i];
        let inv_h = 1.0 / h;
        let rho = p.density[i];
        let omega = omega.map_or(1.0, |w| w[i]);
        *f = PairFactor {
            position: p.position[i],
            velocity: p.velocity[i],
            mass: p.mass[i],
            density: rho,
            smoothing_length: h,
            sound_speed: p.sound_speed[i],
            inv_h,
            grad_norm: sigma * inv_h.powi(D as i32 + 1),
            pressure_term: match pressure_energy {
                Some(gm1) => gm1 * p.internal_energy[i] / p.pressure[i],
                None => p.pressure[i] / (omega * rho * rho),
            },
        };
    });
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
/// only the velocity normal to the wall and pushes only along the normal, so
/// neither the viscosity of eqs. 11–12 nor the wall particles' pressure acts
/// along a wall on gas sliding by (free slip, as for an inviscid gas); and a gas particle takes the whole work of a pair with a
/// particle of prescribed state, so that the gas energy is conserved against
/// walls at rest. Particles that do not evolve get zero rates. `max_mu_out[i]`
/// is max_j |μ_ij|, for the Courant term of eq. 24.
///
/// With `CONDUCTION`, Price's (2008) artificial conductivity adds
/// −Σ_j m_j α_u v_u (u_i − u_j) |∇W_ij| / ρ̄_ij to du_i/dt, with the signal
/// speed v_u = (|p_i − p_j| / ρ̄_ij)^½: heat flows down the jumps of u where
/// the pressure jumps too (the blip at a contact), not across a contact in
/// pressure equilibrium. Only gas conducts (walls are adiabatic); the pair
/// sums stay antisymmetric, so the energy is conserved. With
/// [`ConductivitySignal::Velocity`], v_u = |v_ij · r̂_ij| instead.
///
/// With `SWITCH` (a viscosity switch), α is per particle (`params.alpha`):
/// a pair uses α_ij = ½(α_i + α_j) and β_ij = β α_ij/α, α being the
/// configured α_max.
///
/// With `GRAD_H` (the grad-h terms; the pressure terms of `factors` carry
/// 1/Ω), each particle's pressure term takes the kernel gradient at its own
/// h: p_i/(Ω_i ρ_i²) ∇W(h_i) + p_j/(Ω_j ρ_j²) ∇W(h_j) in eq. 9 and
/// p_i/(Ω_i ρ_i²) ∇W(h_i) in the own-pressure energy equation; the
/// viscosity, the conductivity and the continuity sum keep the mean kernel.
#[allow(clippy::too_many_arguments)]
pub fn rates<
    K: Kernel,
    const D: usize,
    const UNIFORM_H: bool,
    const BOUNDARY: bool,
    const CONDUCTION: bool,
    const SWITCH: bool,
    const GRAD_H: bool,
    const PRESSURE_ENERGY: bool,
>(
    exec: Exec,
    factors: &[PairFactor<D>],
    kind: &[Kind],
    roles: &[NeighbourRole<D>],
    pairs: &PairList,
    geometry: &Geometry<D>,
    params: &ForceParams,
    out: &mut [Rates<D>],
    max_mu_out: &mut [f64],
    kappa: Option<&mut [f64]>,
) {
    let own_pressure = params.energy == EnergyEquation::Asymmetric;
    let velocity_signal = params.conductivity_signal == ConductivitySignal::Velocity;
    let (alpha_u, pressure, internal_energy) =
        (params.conductivity, params.pressure, params.internal_energy);
    let Viscosity {
        alpha,
        beta,
        epsilon,
        ..
    } = params.viscosity;
    let eps2 = epsilon * epsilon;
    let alphas = params.alpha;
    let alpha_us = params.alpha_u;
    let gm1 = params.gamma_minus_one;
    let beta_per_alpha = if SWITCH { beta / alpha } else { 0.0 };
    // κ_ij is written to the slot of j in i's list when `kap` is not empty
    // (a branch the same for every pair of the pass).
    let particle = |i: usize, rate: &mut Rates<D>, max_mu_i: &mut f64, kap: &mut [f64]| {
        if !kind[i].evolves() {
            *rate = Rates::default();
            *max_mu_i = 0.0;
            return;
        }
        let store = !kap.is_empty();
        if store {
            kap.fill(0.0);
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
        let alpha_i = if SWITCH { alphas[i] } else { alpha };
        let weight_i = if PRESSURE_ENERGY {
            gm1 * internal_energy[i]
        } else {
            0.0
        };
        let mut acc = Vector::<D>::zeros();
        let (mut drho, mut de, mut max_mu) = (0.0f64, 0.0f64, 0.0f64);
        let mut heat = 0.0f64;
        for (slot, &j) in pairs.of(i).iter().enumerate() {
            let fj = &factors[j as usize];
            let dx = geometry.separation(&xi, &fj.position);
            let r2 = dx.norm_squared();
            if r2 == 0.0 {
                continue;
            }
            let r = r2.sqrt();
            // |∇W|·r (f' ≤ 0), so that ∇_i W = dx · g / r²; with GRAD_H
            // also at h_i and at h_j alone (g_i, g_j).
            let (g, g_i, g_j) = if UNIFORM_H {
                let g = gni * K::df(r * inv_hi, D);
                (g, g, g)
            } else {
                let (g_i, g_j) = (
                    gni * K::df(r * inv_hi, D),
                    fj.grad_norm * K::df(r * fj.inv_h, D),
                );
                (0.5 * (g_i + g_j), g_i, g_j)
            };
            if g == 0.0 {
                continue;
            }
            let (vij, share, fdx) = if BOUNDARY {
                let role = &roles[j as usize];
                (
                    (vi - fj.velocity).component_mul(&role.slip),
                    role.work_share,
                    dx.component_mul(&role.slip),
                )
            } else {
                (vi - fj.velocity, 0.5, dx)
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
            let visc = if SWITCH {
                let a = 0.5 * (alpha_i + alphas[j as usize]);
                (beta_per_alpha * a * mu - a * c_mean) * mu * 2.0 * (inv * r * mu_den)
            } else {
                (beta * mu - alpha * c_mean) * mu * 2.0 * (inv * r * mu_den)
            };
            let grad = g;
            let g = g * inv_r;
            let mj = fj.mass;
            if CONDUCTION && (!BOUNDARY || share == 0.5) {
                let j = j as usize;
                // 1/ρ̄_ij = 2/(ρ_i + ρ_j), from the shared reciprocal.
                let inv_rho_mean = 2.0 * (inv * r * mu_den);
                let v_u = if velocity_signal {
                    vr.abs() * inv_r
                } else {
                    ((pressure[i] - pressure[j]).abs() * inv_rho_mean).sqrt()
                };
                // With a conductivity switch the pair's α_u is the mean
                // of the two (a branch the same for every pair).
                let alpha_u = if alpha_us.is_empty() {
                    alpha_u
                } else {
                    0.5 * (alpha_us[i] + alpha_us[j])
                };
                let flow = mj
                    * alpha_u
                    * v_u
                    * (internal_energy[i] - internal_energy[j])
                    * grad
                    * inv_rho_mean;
                de += flow;
                heat += flow;
            }
            // The pressure terms of i and j and the viscosity, over r: with
            // GRAD_H each pressure term with its own kernel gradient, else
            // all with the mean one (the seed's arithmetic, bit for bit).
            let (own_term, other_term) = if GRAD_H {
                (pti * g_i * inv_r, fj.pressure_term * g_j * inv_r)
            } else if PRESSURE_ENERGY {
                // (γ − 1)² u_i u_j/P̄_i and /P̄_j, with the mean kernel.
                let j = j as usize;
                (pti * gm1 * internal_energy[j], fj.pressure_term * weight_i)
            } else {
                (pti, fj.pressure_term)
            };
            let gv = if GRAD_H { visc * g } else { visc };
            let scale = if GRAD_H { 1.0 } else { g };
            let mpg = mj * (own_term + other_term + gv) * scale;
            acc -= fdx * mpg;
            // The pair's work term of dE_i/dt, κ_ij v_ij·r_ij (the products
            // in the seed's order: the same bits as before κ was kept).
            let (work, kappa_ij) = if own_pressure {
                // Σ m_j (p_i/ρ_i² + ½Π_ij) v_ij·∇_i W (EnergyEquation::Asymmetric).
                let own = mj * (own_term + 0.5 * gv) * scale;
                if BOUNDARY && share != 0.5 {
                    // Against a particle of prescribed state the gas takes
                    // the whole work, its partner's half too (share 1).
                    let other = (2.0 * share - 1.0) * mj * (other_term + 0.5 * gv) * scale;
                    (own * vr + other * vr, own + other)
                } else {
                    (own * vr, own)
                }
            } else {
                let k = share * mpg;
                (k * vr, k)
            };
            de += work;
            if store {
                kap[slot] = kappa_ij;
            }
            drho += mj * g * vr;
        }
        *rate = Rates {
            acceleration: acc,
            density_rate: drho,
            energy_rate: de,
            heat_rate: heat,
        };
        *max_mu_i = max_mu;
    };
    match kappa {
        Some(kappa) => exec.for_each_chunk(kappa, pairs.stride(), out, max_mu_out, |i, k, r, m| {
            particle(i, r, m, k)
        }),
        None => exec.for_each2(out, max_mu_out, |i, r, m| particle(i, r, m, &mut [])),
    }
}

/// The work rates of the pair forces of the last [`rates`] pass for the
/// two velocity fields `w` = [u, a] in place of its own: out[i] =
/// [Σ_j κ_ij (u_i − u_j)·r_ij, Σ_j κ_ij (a_i − a_j)·r_ij] over i's list,
/// κ as that pass kept it (one slot per list entry, zero where the pair had
/// no force) and the separations of its positions (`factors`). With
/// `BOUNDARY` a wall neighbour's relative velocity counts only along its
/// normal, as in the pass. Rows that do not evolve get zeros.
///
/// For pairs of gas, m_i κ_ij + m_j κ_ji is the coefficient of the pair
/// force along r_ij: Σ_i m_i out[i][0] is minus the power of the pair
/// forces at the velocities u, whatever the split of the energy equation.
#[allow(clippy::too_many_arguments)]
pub fn work_rates<const D: usize, const BOUNDARY: bool>(
    exec: Exec,
    factors: &[PairFactor<D>],
    kind: &[Kind],
    roles: &[NeighbourRole<D>],
    pairs: &PairList,
    geometry: &Geometry<D>,
    kappa: &[f64],
    w: [&[Vector<D>]; 2],
    out: &mut [[f64; 2]],
) {
    let stride = pairs.stride();
    let [u, a] = w;
    exec.for_each(out, |i, work| {
        *work = [0.0; 2];
        if !kind[i].evolves() {
            return;
        }
        let (xi, ui, ai) = (&factors[i].position, u[i], a[i]);
        let kap = &kappa[i * stride..];
        let (mut su, mut sa) = (0.0f64, 0.0f64);
        for (&k, &j) in kap.iter().zip(pairs.of(i)) {
            let j = j as usize;
            let dx = geometry.separation(xi, &factors[j].position);
            // κ (slip ∘ w_ij)·r_ij = κ w_ij·(slip ∘ r_ij).
            let kdx = if BOUNDARY {
                dx.component_mul(&roles[j].slip) * k
            } else {
                dx * k
            };
            su += (ui - u[j]).dot(&kdx);
            sa += (ai - a[j]).dot(&kdx);
        }
        *work = [su, sa];
    });
}
