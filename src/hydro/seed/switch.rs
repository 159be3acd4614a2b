//! The viscosity switches: α_i per particle, in the extra column
//! [`ALPHA`]. Morris & Monaghan (1997) relax it to α_min away from
//! compression and drive it towards α_max by −∇·v, Cullen & Dehnen (2010)
//! by d(∇·v)/dt, each with Balsara's (1995) shear limiter as an option;
//! `balsara` alone sets α_i = α f_i with that limiter. Updated once per
//! step (implicitly, so it stays in [α_min, α_max] for any Δt) from the
//! velocity gradient at the start of the step; each particle writes only
//! its own row (gather).

use super::PairFactor;
use crate::hydro::{ConductivitySwitch, SchemeConfig, Viscosity, ViscositySwitch};
use crate::kernel::Kernel;
use crate::math::Vector;
use crate::parallel::Exec;
use crate::particles::{ColumnSpec, Kind, Particles};
use crate::search::{Geometry, PairList};

/// The name of the α column (written into snapshots).
pub const ALPHA: &str = "alpha";

/// The name of the α_u column of a conductivity switch (written into
/// snapshots).
pub const ALPHA_U: &str = "alpha_u";

/// The α_u column of a conductivity switch, starting at 0: the switch
/// raises it where its source says (the first step's included).
pub fn conductivity_column() -> ColumnSpec {
    ColumnSpec {
        name: ALPHA_U,
        initial: 0.0,
        output: true,
    }
}

/// The name of the ∇·v column of the Cullen–Dehnen switch (not written out).
pub const DIV_V: &str = "div_v";

/// The ∇·v column of the Cullen–Dehnen switch.
pub fn div_column() -> ColumnSpec {
    ColumnSpec {
        name: DIV_V,
        initial: 0.0,
        output: false,
    }
}

/// The α column of a switch whose α_max is `alpha_max` (its starting value).
pub fn column(alpha_max: f64) -> ColumnSpec {
    ColumnSpec {
        name: ALPHA,
        initial: alpha_max,
        output: true,
    }
}

/// ∇·v_i and |∇×v_i| from Σ_j m_j (v_j − v_i) ⊗ ∇_i W_ij / ρ_i, with the
/// pair-mean kernel gradient of the force pass, read from that pass's
/// packed rows (`factors`, the state at the start of the step); with
/// `LAPLACIAN` also ∇²u_i = 2 Σ_j (m_j/ρ_j) (u_i − u_j) F_ij/r_ij
/// (Brookshaw 1985; ∇_i W_ij = r̂_ij F_ij) over the neighbours that are not
/// walls, from `internal_energy` (else 0).
pub fn velocity_gradient<K: Kernel, const D: usize, const LAPLACIAN: bool>(
    i: usize,
    factors: &[PairFactor<D>],
    pairs: &PairList,
    geometry: &Geometry<D>,
    kind: &[Kind],
    internal_energy: &[f64],
) -> Gradients {
    let me = &factors[i];
    let (xi, vi, inv_hi, gni) = (me.position, me.velocity, me.inv_h, me.grad_norm);
    let mut m = [[0.0f64; D]; D];
    let mut lap = 0.0f64;
    for &j in pairs.of(i) {
        let fj = &factors[j as usize];
        let dx: Vector<D> = geometry.separation(&xi, &fj.position);
        let r2 = dx.norm_squared();
        if r2 == 0.0 {
            continue;
        }
        let r = r2.sqrt();
        // ∇_i W = dx · g, with the mean of ∇W(h_i) and ∇W(h_j).
        let g = 0.5 * (gni * K::df(r * inv_hi, D) + fj.grad_norm * K::df(r * fj.inv_h, D)) / r;
        if g == 0.0 {
            continue;
        }
        let w = fj.mass * g;
        let vji = fj.velocity - vi;
        for (a, row) in m.iter_mut().enumerate() {
            for (b, e) in row.iter_mut().enumerate() {
                *e += w * vji[a] * dx[b];
            }
        }
        if LAPLACIAN && !kind[j as usize].is_wall() {
            // F/r = g (g ≤ 0).
            lap += w / fj.density * (internal_energy[i] - internal_energy[j as usize]);
        }
    }
    let inv_rho = 1.0 / me.density;
    let div: f64 = (0..D).map(|a| m[a][a]).sum::<f64>() * inv_rho;
    let mut curl2 = 0.0;
    for a in 0..D {
        for b in a + 1..D {
            let w = m[a][b] - m[b][a];
            curl2 += w * w;
        }
    }
    Gradients {
        div,
        curl: curl2.sqrt() * inv_rho,
        laplacian_u: 2.0 * lap,
    }
}

/// What a switch reads of the flow around a particle.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gradients {
    /// ∇·v.
    pub div: f64,
    /// |∇×v|.
    pub curl: f64,
    /// ∇²u (0 unless asked for).
    pub laplacian_u: f64,
}

/// One implicit step of dα_u/dt = −α_u/τ + S (α_u,max − α_u), τ = h/(σ_u c),
/// for the conductivity switch `kind`, α_u,max = `max`.
#[allow(clippy::too_many_arguments)]
pub fn update_conductivity(
    kind: ConductivitySwitch,
    max: f64,
    sigma: f64,
    alpha_u: f64,
    g: &Gradients,
    u: f64,
    c: f64,
    h: f64,
    dt: f64,
) -> f64 {
    let inv_tau = sigma * c / h;
    let source = match kind {
        ConductivitySwitch::None => return max,
        ConductivitySwitch::Laplacian => h * g.laplacian_u.abs() / u.max(f64::MIN_POSITIVE).sqrt(),
    };
    if !source.is_finite() {
        return max; // u → 0 beside a finite ∇²u: the strongest source
    }
    ((alpha_u + dt * source * max) / (1.0 + dt * (inv_tau + source))).clamp(0.0, max)
}

/// Balsara's (1995) shear limiter f = |∇·v|/(|∇·v| + |∇×v| + 10⁻⁴ c/h):
/// near 1 where the flow compresses or expands without shear, near 0 in
/// shear.
pub fn balsara_factor(div: f64, curl: f64, c: f64, h: f64) -> f64 {
    div.abs() / (div.abs() + curl + 1e-4 * c / h)
}

/// One implicit step of dα/dt = −(α − α_min)/τ + S (α_max − α) for a
/// particle with ∇·v = `div`, |∇×v| = `curl`, sound speed `c` and smoothing
/// length `h`.
pub fn update(v: &Viscosity, alpha: f64, div: f64, curl: f64, c: f64, h: f64, dt: f64) -> f64 {
    let inv_tau = v.sigma * c / h;
    let mut source = (-div).max(0.0);
    if v.balsara {
        source *= balsara_factor(div, curl, c, h);
    }
    let new =
        (alpha + dt * (v.alpha_min * inv_tau + source * v.alpha)) / (1.0 + dt * (inv_tau + source));
    new.clamp(v.alpha_min, v.alpha)
}

/// The Cullen–Dehnen update: α from the shock indicator A = max(−d(∇·v)/dt, 0)
/// (`ddiv` = d(∇·v)/dt), up at once, down by an implicit decay over `dt`.
#[allow(clippy::too_many_arguments)]
pub fn update_cd(
    v: &Viscosity,
    alpha: f64,
    div: f64,
    ddiv: f64,
    curl: f64,
    c: f64,
    h: f64,
    dt: f64,
) -> f64 {
    let mut a = (-ddiv).max(0.0);
    if v.balsara {
        a *= balsara_factor(div, curl, c, h);
    }
    let h2a = h * h * a;
    let local = (v.alpha * h2a / (h2a + c * c)).max(v.alpha_min);
    if local >= alpha {
        return local.min(v.alpha);
    }
    let inv_tau = v.sigma * c / h;
    (local + (alpha - local) / (1.0 + dt * inv_tau)).clamp(v.alpha_min, v.alpha)
}

/// Update the α of every gas particle (with a viscosity switch) and its
/// α_u (with a conductivity switch) over `dt` from the state in `p` (whose
/// force pass left `factors`); `last_dt` is the previous step's Δt (0 at
/// the first step), for the Cullen–Dehnen switch's d(∇·v)/dt.
#[allow(clippy::too_many_arguments)]
pub fn advance<K: Kernel, const D: usize>(
    exec: Exec,
    config: &SchemeConfig,
    p: &mut Particles<D>,
    factors: &[PairFactor<D>],
    pairs: &PairList,
    geometry: &Geometry<D>,
    dt: f64,
    last_dt: f64,
) {
    let cs = config.conductivity_switch;
    if cs == ConductivitySwitch::Laplacian {
        advance_with::<K, D, true>(exec, config, p, factors, pairs, geometry, dt, last_dt)
    } else {
        advance_with::<K, D, false>(exec, config, p, factors, pairs, geometry, dt, last_dt)
    }
}

#[allow(clippy::too_many_arguments)]
fn advance_with<K: Kernel, const D: usize, const LAPLACIAN: bool>(
    exec: Exec,
    config: &SchemeConfig,
    p: &mut Particles<D>,
    factors: &[PairFactor<D>],
    pairs: &PairList,
    geometry: &Geometry<D>,
    dt: f64,
    last_dt: f64,
) {
    let v = &config.viscosity;
    let position = |p: &Particles<D>, name| p.extra.iter().position(|c| c.spec.name == name);
    let (ka, kd, ku) = (position(p, ALPHA), position(p, DIV_V), position(p, ALPHA_U));
    let cd = v.switch == ViscositySwitch::CullenDehnen;
    // The columns this step writes (empty when absent), taken out of `p`
    // so that `p` can be read while each particle writes its own rows.
    let mut take =
        |k: Option<usize>| k.map_or(Vec::new(), |k| std::mem::take(&mut p.extra[k].values));
    let (mut alpha, mut div_v, mut alpha_u) = (take(ka), take(kd), take(ku));
    let q: &Particles<D> = p;
    let (cs, cmax, csigma) = (
        config.conductivity_switch,
        config.conductivity,
        config.conductivity_sigma,
    );
    let new_values =
        |i: usize, a: Option<&mut f64>, div_old: Option<&mut f64>, au: Option<&mut f64>| {
            if !q.kind[i].evolves() {
                return; // boundary rows keep their starting values
            }
            let g = velocity_gradient::<K, D, LAPLACIAN>(
                i,
                factors,
                pairs,
                geometry,
                &q.kind,
                &q.internal_energy,
            );
            let (c, h) = (q.sound_speed[i], q.smoothing_length[i]);
            if let Some(a) = a {
                *a = if v.switch == ViscositySwitch::Balsara {
                    v.alpha * balsara_factor(g.div, g.curl, c, h)
                } else if cd {
                    let old = div_old.as_deref().copied().unwrap_or(0.0);
                    let ddiv = if last_dt > 0.0 {
                        (g.div - old) / last_dt
                    } else {
                        0.0
                    };
                    update_cd(v, *a, g.div, ddiv, g.curl, c, h, dt)
                } else {
                    update(v, *a, g.div, g.curl, c, h, dt)
                };
            }
            if let Some(d) = div_old {
                *d = g.div;
            }
            if let Some(au) = au {
                let u = q.internal_energy[i];
                *au = update_conductivity(cs, cmax, csigma, *au, &g, u, c, h, dt);
            }
        };
    match (!alpha.is_empty(), !div_v.is_empty(), !alpha_u.is_empty()) {
        (true, true, true) => {
            exec.for_each3_sum(&mut alpha, &mut div_v, &mut alpha_u, |i, a, d, u| {
                new_values(i, Some(a), Some(d), Some(u));
                0
            });
        }
        (true, true, false) => exec.for_each2(&mut alpha, &mut div_v, |i, a, d| {
            new_values(i, Some(a), Some(d), None)
        }),
        (true, false, true) => exec.for_each2(&mut alpha, &mut alpha_u, |i, a, u| {
            new_values(i, Some(a), None, Some(u))
        }),
        (true, false, false) => {
            exec.for_each(&mut alpha, |i, a| new_values(i, Some(a), None, None))
        }
        (false, _, true) => exec.for_each(&mut alpha_u, |i, u| new_values(i, None, None, Some(u))),
        (false, _, false) => {}
    }
    let mut put = |k: Option<usize>, values: Vec<f64>| {
        if let Some(k) = k {
            p.extra[k].values = values;
        }
    };
    put(ka, alpha);
    put(kd, div_v);
    put(ku, alpha_u);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_rises_in_compression_decays_elsewhere_and_stays_in_bounds() {
        let v = Viscosity {
            alpha_min: 0.1,
            sigma: 0.1,
            ..Viscosity::default()
        };
        // Quiet flow: relaxes towards α_min at the rate σ c/h.
        let a = update(&v, 1.0, 0.0, 0.0, 1.0, 0.01, 0.01);
        assert!((a - (1.0 + 0.01 * 0.1 * 10.0) / (1.0 + 0.1)).abs() < 1e-15);
        assert!(update(&v, 1.0, 0.0, 0.0, 1.0, 0.01, 1e9) - 0.1 < 1e-9);
        // Strong compression: to α_max; expansion adds nothing.
        assert!(update(&v, 0.1, -1e6, 0.0, 1.0, 0.01, 1e-3) > 0.99);
        assert_eq!(
            update(&v, 0.5, 10.0, 0.0, 1.0, 0.01, 1e-3),
            update(&v, 0.5, 0.0, 0.0, 1.0, 0.01, 1e-3)
        );
        // Balsara: shear dominated compression barely drives α.
        let b = Viscosity { balsara: true, ..v };
        let plain = update(&v, 0.1, -1.0, 100.0, 1.0, 0.01, 1e-2);
        let limited = update(&b, 0.1, -1.0, 100.0, 1.0, 0.01, 1e-2);
        assert!(limited < 0.1 + 0.02 * (plain - 0.1), "{limited} vs {plain}");
    }

    #[test]
    fn alpha_u_follows_the_curvature_of_u_and_stays_in_bounds() {
        let lap = ConductivitySwitch::Laplacian;
        let g = |laplacian_u| Gradients {
            laplacian_u,
            ..Gradients::default()
        };
        // Smooth u: α_u decays at the rate σ_u c/h, implicitly.
        let a = update_conductivity(lap, 0.1, 0.1, 0.1, &g(0.0), 1.0, 1.0, 0.01, 0.01);
        assert!((a - 0.1 / (1.0 + 0.1)).abs() < 1e-15, "{a}");
        // A jump of u over h: S = h|∇²u|/u^½ ≫ 1/τ drives α_u to
        // α_u,max S/(S + 1/τ) (here S = 10⁴, 1/τ = 10).
        let a = update_conductivity(lap, 0.1, 0.1, 0.0, &g(-1e6), 1.0, 1.0, 0.01, 1e3);
        assert!((a - 0.1 * 1e4 / (1e4 + 10.0)).abs() < 1e-6, "{a}");
        // Never outside [0, α_u,max], whatever the step; u = 0 does not divide by zero.
        let a = update_conductivity(lap, 0.1, 0.1, 0.0, &g(1e300), 0.0, 1.0, 0.01, 1e9);
        assert!((0.0..=0.1).contains(&a), "{a}");
        // No switch: the constant α_u.
        let none = ConductivitySwitch::None;
        assert_eq!(
            update_conductivity(none, 0.05, 0.1, 0.0, &g(1.0), 1.0, 1.0, 0.01, 1.0),
            0.05
        );
    }

    #[test]
    fn balsaras_factor_is_one_without_shear_and_small_in_shear() {
        // Pure compression (a planar shock, the 1D flows): f → 1.
        assert!(balsara_factor(-1000.0, 0.0, 1.0, 0.01) > 0.9999);
        // Shear a hundred times the divergence: f ≈ 1/101.
        let f = balsara_factor(-1.0, 100.0, 1.0, 0.01);
        assert!((f - 1.0 / 101.0).abs() < 1e-4, "{f}");
        // A flow at rest: no division by zero, and f = 0.
        assert_eq!(balsara_factor(0.0, 0.0, 1.0, 0.01), 0.0);
    }
}
