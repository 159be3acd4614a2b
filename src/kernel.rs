//! Smoothing kernels W(r, h) = σ_D / h^D · f(q), q = r/h.
//!
//! A kernel is a zero-sized type implementing [`Kernel`]; the engine is
//! monomorphised over it, so the kernel costs no dispatch in the pair loop.

use crate::math::Vector;

/// A radially symmetric smoothing kernel with compact support `SUPPORT · h`.
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Name used in scene files.
    const NAME: &'static str;
    /// Support radius in units of h.
    const SUPPORT: f64;
    /// Normalisation σ_D in dimension `dim` (1, 2 or 3).
    fn sigma(dim: usize) -> f64;
    /// Shape function f(q) (dimension enters only through `dim` for kernels whose
    /// shape differs between 1D and 2D/3D).
    fn f(q: f64, dim: usize) -> f64;
    /// df/dq.
    fn df(q: f64, dim: usize) -> f64;
    /// d²f/dq² (the adaptive solve's second-order density at a new h).
    fn d2f(q: f64, dim: usize) -> f64;

    /// W(r, h).
    #[inline(always)]
    fn w<const D: usize>(r: f64, h: f64) -> f64 {
        Self::sigma(D) / h.powi(D as i32) * Self::f(r / h, D)
    }
    /// ∇_i W(r_ij, h) for dx = r_i − r_j, r = |dx|.
    #[inline(always)]
    fn grad_w<const D: usize>(dx: &Vector<D>, r: f64, h: f64) -> Vector<D> {
        if r <= 0.0 {
            return Vector::<D>::zeros();
        }
        let scale = Self::sigma(D) / h.powi(D as i32 + 1) * Self::df(r / h, D) / r;
        dx * scale
    }
    /// ∂W/∂h at fixed r, used by the adaptive smoothing-length solve.
    #[inline(always)]
    fn dw_dh<const D: usize>(r: f64, h: f64) -> f64 {
        let q = r / h;
        -Self::sigma(D) / h.powi(D as i32 + 1) * (D as f64 * Self::f(q, D) + q * Self::df(q, D))
    }
}

/// The seed's cubic spline (eq. 6): f = 1 − 1.5q² + 0.75q³ (q < 1),
/// 0.25(2 − q)³ (1 ≤ q < 2); σ = 2/3, 10/(7π), 1/π.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    const NAME: &'static str = "cubic_spline";
    const SUPPORT: f64 = 2.0;
    #[inline(always)]
    fn sigma(dim: usize) -> f64 {
        match dim {
            1 => 2.0 / 3.0,
            2 => 10.0 / (7.0 * std::f64::consts::PI),
            _ => 1.0 / std::f64::consts::PI,
        }
    }
    // Written without branches (the pair loop cannot predict q < 1):
    // with t = max(2 − q, 0) and u = max(1 − q, 0), f = t³/4 − u³,
    // which is 1 − 1.5q² + 0.75q³ for q < 1 and (2 − q)³/4 for 1 ≤ q < 2.
    #[inline(always)]
    fn f(q: f64, _dim: usize) -> f64 {
        let t = (2.0 - q).max(0.0);
        let u = (1.0 - q).max(0.0);
        0.25 * t * t * t - u * u * u
    }
    #[inline(always)]
    fn df(q: f64, _dim: usize) -> f64 {
        let t = (2.0 - q).max(0.0);
        let u = (1.0 - q).max(0.0);
        3.0 * u * u - 0.75 * t * t
    }
    #[inline(always)]
    fn d2f(q: f64, _dim: usize) -> f64 {
        let t = (2.0 - q).max(0.0);
        let u = (1.0 - q).max(0.0);
        1.5 * t - 6.0 * u
    }
}

/// Wendland C2 (Wendland 1995; Dehnen & Aly 2012) with support 2h:
/// 1D f = (1 − q/2)³(1 + 3q/2), 2D/3D f = (1 − q/2)⁴(1 + 2q).
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

impl Kernel for WendlandC2 {
    const NAME: &'static str = "wendland_c2";
    const SUPPORT: f64 = 2.0;
    #[inline(always)]
    fn sigma(dim: usize) -> f64 {
        match dim {
            1 => 5.0 / 8.0,
            2 => 7.0 / (4.0 * std::f64::consts::PI),
            _ => 21.0 / (16.0 * std::f64::consts::PI),
        }
    }
    #[inline(always)]
    fn f(q: f64, dim: usize) -> f64 {
        let t = (1.0 - 0.5 * q).max(0.0);
        if dim == 1 {
            t * t * t * (1.0 + 1.5 * q)
        } else {
            let t2 = t * t;
            t2 * t2 * (1.0 + 2.0 * q)
        }
    }
    #[inline(always)]
    fn df(q: f64, dim: usize) -> f64 {
        let t = (1.0 - 0.5 * q).max(0.0);
        if dim == 1 {
            // d/dq [t³(1 + 1.5q)] = −1.5t²(1 + 1.5q) + 1.5t³ = −3 q t²
            -3.0 * q * t * t
        } else {
            // d/dq [t⁴(1 + 2q)] = −2t³(1 + 2q) + 2t⁴ = −5 q t³
            -5.0 * q * t * t * t
        }
    }
    #[inline(always)]
    fn d2f(q: f64, dim: usize) -> f64 {
        // dt/dq = −½.
        let t = (1.0 - 0.5 * q).max(0.0);
        if dim == 1 {
            3.0 * t * (q - t)
        } else {
            t * t * (7.5 * q - 5.0 * t)
        }
    }
}

/// Wendland C4 (Wendland 1995; Dehnen & Aly 2012) with support 2h:
/// 1D f = (1 − q/2)⁵(1 + 5q/2 + 2q²), 2D/3D f = (1 − q/2)⁶(1 + 3q + 35q²/12).
/// Smoother than C2 and stable against pairing at many neighbours: it wants
/// a larger η than the cubic spline.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC4;

impl Kernel for WendlandC4 {
    const NAME: &'static str = "wendland_c4";
    const SUPPORT: f64 = 2.0;

    #[inline(always)]
    fn sigma(dim: usize) -> f64 {
        match dim {
            1 => 3.0 / 4.0,
            2 => 9.0 / (4.0 * std::f64::consts::PI),
            _ => 495.0 / (256.0 * std::f64::consts::PI),
        }
    }

    #[inline(always)]
    fn f(q: f64, dim: usize) -> f64 {
        let t = (1.0 - 0.5 * q).max(0.0);
        let t2 = t * t;
        if dim == 1 {
            t2 * t2 * t * (1.0 + 2.5 * q + 2.0 * q * q)
        } else {
            t2 * t2 * t2 * (1.0 + 3.0 * q + 35.0 / 12.0 * q * q)
        }
    }

    #[inline(always)]
    fn df(q: f64, dim: usize) -> f64 {
        let t = (1.0 - 0.5 * q).max(0.0);
        let t2 = t * t;
        if dim == 1 {
            // d/dq [t⁵(1 + 5q/2 + 2q²)] = −(7/2) q (1 + 2q) t⁴
            -3.5 * q * (1.0 + 2.0 * q) * t2 * t2
        } else {
            // d/dq [t⁶(1 + 3q + 35q²/12)] = −(14/3) q (1 + 5q/2) t⁵
            -14.0 / 3.0 * q * (1.0 + 2.5 * q) * t2 * t2 * t
        }
    }

    #[inline(always)]
    fn d2f(q: f64, dim: usize) -> f64 {
        // dt/dq = −½.
        let t = (1.0 - 0.5 * q).max(0.0);
        let t3 = t * t * t;
        if dim == 1 {
            -3.5 * t3 * ((1.0 + 4.0 * q) * t - 2.0 * q * (1.0 + 2.0 * q))
        } else {
            -14.0 / 3.0 * t3 * t * ((1.0 + 5.0 * q) * t - 2.5 * q * (1.0 + 2.5 * q))
        }
    }
}

/// The quintic spline M6 (Schoenberg 1946; Morris 1996) with support 3h:
/// f = (3 − q)⁵ − 6(2 − q)⁵ + 15(1 − q)⁵, each term where it is positive;
/// σ = 1/120, 7/(478π), 1/(120π). Closer to a Gaussian than the cubic
/// spline and stable against pairing at more neighbours (Dehnen & Aly
/// 2012), at (3/2)^D times the cubic spline's neighbours for one η.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuinticSpline;

impl Kernel for QuinticSpline {
    const NAME: &'static str = "quintic_spline";
    const SUPPORT: f64 = 3.0;

    #[inline(always)]
    fn sigma(dim: usize) -> f64 {
        match dim {
            1 => 1.0 / 120.0,
            2 => 7.0 / (478.0 * std::f64::consts::PI),
            _ => 1.0 / (120.0 * std::f64::consts::PI),
        }
    }

    // Without branches, as the cubic spline.
    #[inline(always)]
    fn f(q: f64, _dim: usize) -> f64 {
        let (a, b, c) = ((3.0 - q).max(0.0), (2.0 - q).max(0.0), (1.0 - q).max(0.0));
        let (a2, b2, c2) = (a * a, b * b, c * c);
        a2 * a2 * a - 6.0 * b2 * b2 * b + 15.0 * c2 * c2 * c
    }

    #[inline(always)]
    fn df(q: f64, _dim: usize) -> f64 {
        let (a, b, c) = ((3.0 - q).max(0.0), (2.0 - q).max(0.0), (1.0 - q).max(0.0));
        let (a2, b2, c2) = (a * a, b * b, c * c);
        -5.0 * a2 * a2 + 30.0 * b2 * b2 - 75.0 * c2 * c2
    }

    #[inline(always)]
    fn d2f(q: f64, _dim: usize) -> f64 {
        let (a, b, c) = ((3.0 - q).max(0.0), (2.0 - q).max(0.0), (1.0 - q).max(0.0));
        20.0 * a * a * a - 120.0 * b * b * b + 300.0 * c * c * c
    }
}

/// The kernels a scene can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    #[default]
    CubicSpline,
    WendlandC2,
    WendlandC4,
    QuinticSpline,
}

/// Run `$body` with the type `$k` bound to the kernel that `$kind` names,
/// so that the engine is monomorphised over it:
/// `with_kernel!(config.kernel, K => density_with::<K>(…))`.
macro_rules! with_kernel {
    ($kind:expr, $k:ident => $body:expr) => {
        match $kind {
            $crate::kernel::KernelKind::CubicSpline => {
                type $k = $crate::kernel::CubicSpline;
                $body
            }
            $crate::kernel::KernelKind::WendlandC2 => {
                type $k = $crate::kernel::WendlandC2;
                $body
            }
            $crate::kernel::KernelKind::WendlandC4 => {
                type $k = $crate::kernel::WendlandC4;
                $body
            }
            $crate::kernel::KernelKind::QuinticSpline => {
                type $k = $crate::kernel::QuinticSpline;
                $body
            }
        }
    };
}
pub(crate) use with_kernel;

impl KernelKind {
    /// The kernel's support in units of h.
    pub fn support(self) -> f64 {
        with_kernel!(self, K => K::SUPPORT)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫W dV and ∫∇W dV by a midpoint rule on a Cartesian grid over the
    /// support, [−S h, S h]^D.
    fn integrals<K: Kernel, const D: usize>(h: f64, n: usize) -> (f64, Vector<D>) {
        let cell = 2.0 * K::SUPPORT * h / n as f64;
        let vol = cell.powi(D as i32);
        let mut sum = 0.0;
        let mut grad = Vector::<D>::zeros();
        let total = n.pow(D as u32);
        for idx in 0..total {
            let mut x = Vector::<D>::zeros();
            let mut rem = idx;
            for a in 0..D {
                x[a] = -K::SUPPORT * h + (rem % n) as f64 * cell + 0.5 * cell;
                rem /= n;
            }
            let r = x.norm();
            sum += K::w::<D>(r, h) * vol;
            grad += K::grad_w::<D>(&x, r, h) * vol;
        }
        (sum, grad)
    }

    fn check<K: Kernel>() {
        let h = 0.7;
        let (s1, g1) = integrals::<K, 1>(h, 4000);
        assert!((s1 - 1.0).abs() < 1e-6, "{} 1D ∫W = {s1}", K::NAME);
        assert!(g1.norm() < 1e-12);
        let (s2, g2) = integrals::<K, 2>(h, 800);
        assert!((s2 - 1.0).abs() < 2e-5, "{} 2D ∫W = {s2}", K::NAME);
        assert!(g2.norm() < 1e-10);
        let (s3, g3) = integrals::<K, 3>(h, 160);
        assert!((s3 - 1.0).abs() < 5e-4, "{} 3D ∫W = {s3}", K::NAME);
        assert!(g3.norm() < 1e-10);
    }

    #[test]
    fn cubic_spline_is_normalised_with_zero_mean_gradient() {
        check::<CubicSpline>();
    }

    #[test]
    fn wendland_c2_is_normalised_with_zero_mean_gradient() {
        check::<WendlandC2>();
    }

    #[test]
    fn wendland_c4_is_normalised_with_zero_mean_gradient() {
        check::<WendlandC4>();
    }

    #[test]
    fn quintic_spline_is_normalised_with_zero_mean_gradient() {
        check::<QuinticSpline>();
    }

    /// Radial quadrature is far more precise than the Cartesian grid: 1e-10.
    #[test]
    fn radial_normalisation_is_exact() {
        fn radial<K: Kernel>(dim: usize) -> f64 {
            let n = 300_000;
            let dq = K::SUPPORT / n as f64;
            let shell = |q: f64| match dim {
                1 => 2.0,
                2 => 2.0 * std::f64::consts::PI * q,
                _ => 4.0 * std::f64::consts::PI * q * q,
            };
            (0..n)
                .map(|i| {
                    let q = (i as f64 + 0.5) * dq;
                    K::sigma(dim) * K::f(q, dim) * shell(q) * dq
                })
                .sum()
        }
        for dim in 1..=3 {
            assert!((radial::<CubicSpline>(dim) - 1.0).abs() < 1e-9);
            assert!((radial::<WendlandC2>(dim) - 1.0).abs() < 1e-9);
            assert!((radial::<WendlandC4>(dim) - 1.0).abs() < 1e-9);
            assert!((radial::<QuinticSpline>(dim) - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        fn check<K: Kernel>() {
            for dim in 1..=3 {
                for i in 1..(100.0 * K::SUPPORT) as usize {
                    let q = i as f64 * 0.01 + 0.0031;
                    let e = 1e-6;
                    let fd = (K::f(q + e, dim) - K::f(q - e, dim)) / (2.0 * e);
                    assert!((fd - K::df(q, dim)).abs() < 1e-7, "{} q={q}", K::NAME);
                    let fd2 = (K::df(q + e, dim) - K::df(q - e, dim)) / (2.0 * e);
                    let scale = 1.0f64.max(K::d2f(q, dim).abs());
                    assert!(
                        (fd2 - K::d2f(q, dim)).abs() < 1e-6 * scale,
                        "{} d2f q={q} dim={dim}: {fd2} against {}",
                        K::NAME,
                        K::d2f(q, dim)
                    );
                    let h = 0.9;
                    let r = q * h;
                    let fdh = (K::w::<2>(r, h + e) - K::w::<2>(r, h - e)) / (2.0 * e);
                    assert!((fdh - K::dw_dh::<2>(r, h)).abs() < 1e-6);
                }
                assert_eq!(K::f(K::SUPPORT, dim), 0.0);
                assert_eq!(K::df(K::SUPPORT, dim), 0.0);
                assert_eq!(K::d2f(K::SUPPORT, dim), 0.0);
            }
        }
        check::<CubicSpline>();
        check::<WendlandC2>();
        check::<WendlandC4>();
        check::<QuinticSpline>();
    }
}
