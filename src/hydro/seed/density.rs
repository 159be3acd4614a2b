//! The density pass of the seed scheme: summation density with fixed h, or
//! with h solved consistently with ρ (h = η (m/ρ)^(1/D)). Each particle
//! writes only its own row (gather), so results do not depend on the
//! number of threads.

use crate::hydro::DensityPass;
use crate::kernel::Kernel;
use crate::parallel::Exec;
use crate::particles::{ColumnSpec, Particles};
use crate::search::{CellList, Geometry, PairList};
use std::sync::atomic::{AtomicBool, Ordering};

/// The sums of a particle's first density pass, taken in the walk that
/// builds the pair lists (at the h of the build): Σ m_j f(q) and, for the
/// adaptive solve, Σ m_j (D f + q f') and Σ m_j q ((D + 1) f' + q f''),
/// q = r_ij/h_i.
#[derive(Clone, Copy, Debug, Default)]
pub struct WalkSums {
    inv_h: f64,
    sum: f64,
    dsum: f64,
    d2sum: f64,
}

/// One neighbour's terms of the adaptive solve's three sums at q = r/h
/// ([`WalkSums`]): m f, m (D f + q f′) and m q ((D + 1) f′ + q f″).
#[inline(always)]
fn adaptive_terms<K: Kernel, const D: usize>(m: f64, q: f64) -> [f64; 3] {
    let dim = D as f64;
    let (f, df) = (K::f(q, D), K::df(q, D));
    [
        m * f,
        m * (dim * f + q * df),
        m * q * ((dim + 1.0) * df + q * K::d2f(q, D)),
    ]
}

/// Build `pairs` and take every particle's [`WalkSums`] in the same walk
/// (with `ADAPTIVE`, the derivative sum too). The kernel's support is within
/// the particle's own search, so these are the sums over its whole list.
pub fn build_pairs_with_sums<K: Kernel, const D: usize, const ADAPTIVE: bool>(
    exec: Exec,
    cells: &CellList<D>,
    p: &Particles<D>,
    pairs: &mut PairList,
    reach: f64,
    out: &mut Vec<WalkSums>,
) -> crate::Result<()> {
    debug_assert!(reach >= K::SUPPORT);
    let (mass, hs) = (&p.mass, &p.smoothing_length);
    pairs.build_gathering(
        exec,
        cells,
        &p.position,
        hs,
        reach,
        out,
        |i| WalkSums {
            inv_h: 1.0 / hs[i],
            sum: 0.0,
            dsum: 0.0,
            d2sum: 0.0,
        },
        |s, j, r2| {
            let q = r2.sqrt() * s.inv_h;
            if ADAPTIVE {
                let [a, b, c] = adaptive_terms::<K, D>(mass[j], q);
                s.sum += a;
                s.dsum += b;
                s.d2sum += c;
            } else {
                s.sum += mass[j] * K::f(q, D);
            }
        },
    )
}

/// Summation density ρ_i = Σ_j m_j W(r_ij, h_i) with fixed h (particles of
/// constant state keep theirs); the sums from the walk that built `pairs`
/// when given.
pub fn summation_density<K: Kernel, const D: usize>(
    exec: Exec,
    p: &mut Particles<D>,
    pairs: &PairList,
    geometry: &Geometry<D>,
    walk: Option<&[WalkSums]>,
) -> DensityPass {
    let (position, mass, hs, kind) = (&p.position, &p.mass, &p.smoothing_length, &p.kind);
    let sigma = K::sigma(D);
    exec.for_each(&mut p.density, |i, rho| {
        if !kind[i].evolves() {
            return; // constant state
        }
        let inv_h = 1.0 / hs[i];
        let sum = match walk {
            Some(w) => w[i].sum,
            None => {
                let xi = position[i];
                let mut sum = 0.0;
                for &j in pairs.of(i) {
                    let j = j as usize;
                    let r2 = geometry.separation(&xi, &position[j]).norm_squared();
                    sum += mass[j] * K::f(r2.sqrt() * inv_h, D);
                }
                sum
            }
        };
        *rho = sum * sigma * inv_h.powi(D as i32);
    });
    let evolving = kind.iter().filter(|k| k.evolves()).count() as u64;
    DensityPass {
        needs_wider_lists: false,
        iterations: evolving,
        particles: evolving,
    }
}

/// The pressure of pressure–energy SPH (Saitoh & Makino 2013; Hopkins
/// 2013), P̄_i = (γ − 1) Σ_j m_j u_j W(r_ij, h_i), and c_i = (γ P̄_i/ρ_i)^½,
/// in place of the equation of state's, for the gas rows (boundary rows
/// keep theirs). The lists hold every neighbour within h_i's support, i
/// itself included.
pub fn smoothed_pressure<K: Kernel, const D: usize>(
    exec: Exec,
    p: &mut Particles<D>,
    pairs: &PairList,
    geometry: &Geometry<D>,
    gamma: f64,
) {
    let Particles {
        position,
        mass,
        smoothing_length: hs,
        kind,
        internal_energy: u,
        density,
        pressure,
        sound_speed,
        ..
    } = p;
    let norm = (gamma - 1.0) * K::sigma(D);
    exec.for_each2(pressure, sound_speed, |i, pr, c| {
        if !kind[i].evolves() {
            return;
        }
        let (xi, inv_h) = (position[i], 1.0 / hs[i]);
        let mut sum = 0.0;
        for &j in pairs.of(i) {
            let j = j as usize;
            let r2 = geometry.separation(&xi, &position[j]).norm_squared();
            sum += mass[j] * u[j] * K::f(r2.sqrt() * inv_h, D);
        }
        *pr = norm * inv_h.powi(D as i32) * sum;
        *c = (gamma * *pr / density[i]).sqrt();
    });
}

/// The name of the Ω column of the grad-h terms (not written out).
pub const OMEGA: &str = "omega";

/// The Ω column of the grad-h terms (1: no correction).
pub fn omega_column() -> ColumnSpec {
    ColumnSpec {
        name: OMEGA,
        initial: 1.0,
        output: false,
    }
}

/// The smallest Ω the force pass takes: a particle with almost no
/// neighbours (at a free edge) can have Ω near 0 or below, which would blow
/// up its pressure term. Any positive factor per particle keeps the pair
/// sums antisymmetric, so the floor costs no conservation.
const OMEGA_FLOOR: f64 = 0.2;

/// Summation density with the smoothing length solved consistently,
/// h_i = η (m_i/ρ_i)^(1/D), by Newton–Raphson on
/// ρ_sum(h) − m(η/h)^D = 0, each particle on its own (gather).
/// h may grow to `growth` times its starting value (the pair lists hold the
/// pairs within that reach); a particle that wants more flags the pass.
/// The first iteration takes the sums of the walk that built `pairs` when
/// given (they are at the h the particle starts from). A Newton step
/// below 10⁻³ h ends the solve without another sum (ρ to second order at
/// the new h). With `grad_h`, the Ω column gets Ω_i = 1 + (h_i/(D ρ_i))
/// ∂ρ_i/∂h_i = 1 − Σ m (D f + q f′)/(D Σ m f) at the h found (at least
/// [`OMEGA_FLOOR`]).
#[allow(clippy::too_many_arguments)]
pub fn adaptive_density<K: Kernel, const D: usize>(
    exec: Exec,
    p: &mut Particles<D>,
    pairs: &PairList,
    geometry: &Geometry<D>,
    walk: Option<&[WalkSums]>,
    eta: f64,
    growth: f64,
    grad_h: bool,
) -> DensityPass {
    // The Newton step on h below which h is taken as solved. It bounds how
    // far h may lag the relation: a warm start moves h by less than 10⁻³
    // of itself per time step at high N, so a tolerance of 10⁻³ left h
    // frozen until the lag passed it and then let it jump, a sawtooth
    // along the flow that grew into waves across rarefaction fans (the
    // seed tube's L1(p) at N = 30 000 stalled at 3.7e-4). 10⁻⁶ costs a
    // second sum only where the flow changes h.
    const TOLERANCE: f64 = 1e-6;
    // Newton's error after a step of δh is of order δh²/h: a step below
    // √TOLERANCE · h = 10⁻³ h lands within the tolerance, so h + δh is
    // taken as solved and ρ as its second-order value there,
    // ρ + ∂ρ/∂h δh + ½ ∂²ρ/∂h² δh² (error of order δh³/h³ ≤ 10⁻⁹),
    // instead of summing again only to confirm it. The 10⁻⁶ bound on the
    // lag stands (h moves every step, by its Newton step), and the second
    // sum is spared where the flow is smooth: 2.01 → 1.03 sums per particle
    // per pass on the galactic disk, 1.40 → 1.08 on the 2D seed strip.
    const ACCEPT: f64 = 1e-3;
    const MAX_ITERATIONS: u32 = 30;
    let eta_d = eta.powi(D as i32);
    let sigma = K::sigma(D);
    let dim = D as f64;
    let Particles {
        position,
        mass,
        kind,
        density,
        smoothing_length,
        extra,
        ..
    } = p;
    let (position, mass, kind) = (&*position, &*mass, &*kind);
    let capped_flag = AtomicBool::new(false);
    // (Newton iterations, Ω) of particle i; ρ_i and h_i written.
    let solve = |i: usize, rho: &mut f64, h_out: &mut f64| -> (u64, f64) {
        let x = position[i];
        let m = mass[i];
        let neighbours = pairs.of(i);
        let mut h = *h_out;
        let h_cap = growth * h;
        let mut capped = false;
        let mut iterations = 0;
        let omega = loop {
            iterations += 1;
            let inv_h = 1.0 / h;
            // Σ m_j f(q) and Σ m_j (D f + q f'), so that
            // ρ = σ/h^D Σ m f and ∂ρ/∂h = −σ/h^(D+1) Σ m (D f + q f').
            // ∂²ρ/∂h² = σ/h^(D+2) ((D + 1) Σ m (D f + q f') + Σ m q ((D + 1) f' + q f'')).
            let (mut sum, mut dsum, mut d2sum) = (0.0, 0.0, 0.0);
            match walk {
                Some(w) if iterations == 1 => {
                    (sum, dsum, d2sum) = (w[i].sum, w[i].dsum, w[i].d2sum)
                }
                _ => {
                    for &j in neighbours {
                        let j = j as usize;
                        let r2 = geometry.separation(&x, &position[j]).norm_squared();
                        let [a, b, c] = adaptive_terms::<K, D>(mass[j], r2.sqrt() * inv_h);
                        sum += a;
                        dsum += b;
                        d2sum += c;
                    }
                }
            }
            let norm = sigma * inv_h.powi(D as i32);
            let here = norm * sum;
            let omega = (1.0 - dsum / (dim * sum)).max(OMEGA_FLOOR);
            let drho_dh = -norm * inv_h * dsum;
            let target = m * eta_d * inv_h.powi(D as i32);
            let f = here - target;
            let fp = drho_dh + dim * target * inv_h;
            let mut h_new = if fp != 0.0 { h - f / fp } else { h * 1.2 };
            h_new = h_new.clamp(0.7 * h, 1.3 * h);
            let converged = (h_new - h).abs() < TOLERANCE * h;
            if !converged && (h_new - h).abs() < ACCEPT * h && h_new <= h_cap {
                let step = h_new - h;
                let d2rho_dh2 = norm * inv_h * inv_h * ((dim + 1.0) * dsum + d2sum);
                let rho_new = here + step * (drho_dh + 0.5 * d2rho_dh2 * step);
                *rho = rho_new;
                *h_out = h_new;
                // Ω at the new h, to first order as well.
                let slope = drho_dh + d2rho_dh2 * step;
                break (1.0 + h_new * slope / (dim * rho_new)).max(OMEGA_FLOOR);
            }
            if converged || iterations >= MAX_ITERATIONS {
                *rho = here;
                *h_out = h;
                break omega;
            }
            if h_new > h_cap {
                if h >= h_cap {
                    capped = true;
                    *rho = here;
                    *h_out = h;
                    break omega;
                }
                h_new = h_cap;
            }
            h = h_new;
        };
        if capped {
            capped_flag.store(true, Ordering::Relaxed);
        }
        (iterations as u64, omega)
    };
    let omega = if grad_h {
        extra
            .iter_mut()
            .find(|c| c.spec.name == OMEGA)
            .map(|c| c.values.as_mut_slice())
    } else {
        None
    };
    let iterations_total = match omega {
        Some(omega) => exec.for_each3_sum(density, smoothing_length, omega, |i, rho, h, om| {
            if !kind[i].evolves() {
                return 0; // constant state (Ω stays 1)
            }
            let (n, w) = solve(i, rho, h);
            *om = w;
            n
        }),
        None => exec.for_each2_sum(density, smoothing_length, |i, rho, h| {
            if !kind[i].evolves() {
                return 0; // constant state
            }
            solve(i, rho, h).0
        }),
    };
    let particles = kind.iter().filter(|k| k.evolves()).count() as u64;
    DensityPass {
        needs_wider_lists: capped_flag.into_inner(),
        iterations: iterations_total,
        particles,
    }
}
