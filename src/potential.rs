//! External accelerations: a body force on the gas evaluated with the
//! hydrodynamic rates (gravity of a fixed potential, a host's callback).

use crate::math::{RunningIntegral, Vector};

/// A body force per unit mass acting on the gas particles, added to the
/// hydrodynamic acceleration of eq. 9 at every rate evaluation (both RK2
/// stages). Wall particles do not move and are not passed.
pub trait ExternalAcceleration<const D: usize>: Send {
    /// Write into `out[i]` the acceleration of the gas particle at
    /// `position[i]` at time `time` (the time of the stage: the start of the
    /// step, then its end). `out` has the length of `position` and is zeroed
    /// before the call. Rows are in the engine's current order, which changes
    /// between steps: an implementation must not keep per-row state.
    fn accelerations(&mut self, time: f64, position: &[Vector<D>], out: &mut [Vector<D>]);

    /// Σ m Φ(x) of the gas in this field, if it derives from a potential Φ
    /// (which may be shifted by a constant: only changes are meaningful).
    /// `None` (the default): not known, as for a host's callback.
    fn potential_energy(&self, _position: &[Vector<D>], _mass: &[f64]) -> Option<f64> {
        None
    }
}

/// The same acceleration everywhere (uniform gravity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniform<const D: usize>(pub Vector<D>);

impl<const D: usize> ExternalAcceleration<D> for Uniform<D> {
    fn accelerations(&mut self, _time: f64, _position: &[Vector<D>], out: &mut [Vector<D>]) {
        out.fill(self.0);
    }

    /// Φ = −g·x.
    fn potential_energy(&self, position: &[Vector<D>], mass: &[f64]) -> Option<f64> {
        Some(
            position
                .iter()
                .zip(mass)
                .map(|(x, m)| -m * self.0.dot(x))
                .sum(),
        )
    }
}

/// A spherically symmetric mass distribution centred at `centre`, pulling
/// the gas towards it with g(r) = G M(<r) / r² (the disk of the seed lies in
/// a plane through the centre; in 2D r is the distance within the plane).
pub trait SphericalMass: Send + Sync {
    /// G M(<r) / r², the magnitude of the pull at radius r.
    fn pull(&self, r: f64) -> f64;
    /// The potential Φ(r), dΦ/dr = `pull(r)`, up to a constant.
    fn potential(&self, r: f64) -> f64;
}

/// The seed's quasi-isothermal halo ρ(ξ) = ρ_h0 / (1 + ξ²/a²)^k. For k = 1
/// the enclosed mass is closed-form, M(r) = 4π ρ_h0 a² (r − a atan(r/a));
/// for other k it is integrated once at set-up (Simpson on a table of
/// `TABLE` radii up to `r_max`) and interpolated in between (cubic Hermite
/// with the exact slope 4π G r² ρ).
#[derive(Clone, Debug)]
pub struct QuasiIsothermalHalo {
    pub gravitational_constant: f64,
    pub central_density: f64,
    pub core_radius: f64,
    pub exponent: f64,
    /// G M(<r) tabulated in r (None for k = 1).
    table: Option<RunningIntegral>,
    /// Φ(r) − Φ(0) = ∫₀ʳ g, tabulated (None for k = 1).
    potential_table: Option<RunningIntegral>,
}

impl QuasiIsothermalHalo {
    /// Radii in the enclosed-mass table.
    pub const TABLE: usize = 4096;

    /// A halo; `r_max` bounds the table for k ≠ 1 (beyond it the mass is
    /// taken as constant: choose it beyond the gas).
    pub fn new(
        gravitational_constant: f64,
        central_density: f64,
        core_radius: f64,
        exponent: f64,
        r_max: f64,
    ) -> crate::Result<Self> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        for (name, v) in [
            ("gravitational_constant", gravitational_constant),
            ("central_density", central_density),
            ("core_radius", core_radius),
            ("exponent", exponent),
            ("r_max", r_max),
        ] {
            if !ok(v) {
                return Err(crate::Error::arg(
                    name,
                    format!("must be positive, got {v}"),
                ));
            }
        }
        let mut halo = QuasiIsothermalHalo {
            gravitational_constant,
            central_density,
            core_radius,
            exponent,
            table: None,
            potential_table: None,
        };
        if exponent != 1.0 {
            halo.tabulate(r_max);
        }
        Ok(halo)
    }

    /// The table reach for a halo seen by gas in the box [lo, hi]: four box
    /// diagonals (and at least four core radii), so that gas that leaves the
    /// box still feels the right pull.
    pub fn table_radius(lo: &[f64], hi: &[f64], core_radius: f64) -> f64 {
        let diagonal = lo
            .iter()
            .zip(hi)
            .map(|(l, h)| (h - l) * (h - l))
            .sum::<f64>()
            .sqrt();
        4.0 * diagonal.max(core_radius)
    }

    /// ρ(ξ).
    pub fn density(&self, xi: f64) -> f64 {
        let s = xi / self.core_radius;
        self.central_density / (1.0 + s * s).powf(self.exponent)
    }

    /// G M(<r) by Simpson's rule on each table interval.
    fn tabulate(&mut self, r_max: f64) {
        let shell = |xi: f64| {
            self.gravitational_constant * 4.0 * std::f64::consts::PI * xi * xi * self.density(xi)
        };
        self.table = Some(RunningIntegral::new(shell, r_max, Self::TABLE));
        let pull = RunningIntegral::new(|r| self.pull(r), r_max, Self::TABLE);
        self.potential_table = Some(pull);
    }

    /// G M(<r).
    pub fn enclosed(&self, r: f64) -> f64 {
        match &self.table {
            Some(table) => table.at(r),
            None => {
                let a = self.core_radius;
                self.gravitational_constant
                    * 4.0
                    * std::f64::consts::PI
                    * self.central_density
                    * a
                    * a
                    * (r - a * (r / a).atan())
            }
        }
    }

    /// Circular speed v_c(r) = (r g(r))^½ (no gas pressure).
    pub fn circular_speed(&self, r: f64) -> f64 {
        (r * self.pull(r)).sqrt()
    }
}

impl SphericalMass for QuasiIsothermalHalo {
    fn pull(&self, r: f64) -> f64 {
        if r <= 0.0 {
            return 0.0;
        }
        self.enclosed(r) / (r * r)
    }

    /// Φ(r) − Φ(0): for k = 1 in closed form,
    /// 4πGρ_h0 a² [(a/r) atan(r/a) − 1 + ½ ln(1 + r²/a²)]; otherwise from the
    /// table, and beyond it that of the constant mass, G M (1/r_max − 1/r).
    fn potential(&self, r: f64) -> f64 {
        let r = r.abs();
        match &self.potential_table {
            Some(table) if r > table.x_max() => {
                let edge = table.x_max();
                table.total() + self.enclosed(edge) * (1.0 / edge - 1.0 / r)
            }
            Some(table) => table.at(r),
            None => {
                let a = self.core_radius;
                if r == 0.0 {
                    return 0.0;
                }
                let s = r / a;
                4.0 * std::f64::consts::PI
                    * self.gravitational_constant
                    * self.central_density
                    * a
                    * a
                    * (s.atan() / s - 1.0 + 0.5 * s.mul_add(s, 1.0).ln())
            }
        }
    }
}

/// A point mass with Plummer softening ε: g = G M r / (r² + ε²)^(3/2)
/// (ε = 0: Newton's point mass). With ε = b this is also the pull of a
/// Plummer sphere of mass M and scale radius b.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMass {
    /// G M.
    pub gm: f64,
    pub softening: f64,
}

/// A Plummer sphere of mass M and scale b: ρ ∝ (1 + r²/b²)^(−5/2), with
/// the same pull as a point mass softened by b.
pub fn plummer(gm: f64, scale_radius: f64) -> PointMass {
    PointMass {
        gm,
        softening: scale_radius,
    }
}

impl SphericalMass for PointMass {
    fn pull(&self, r: f64) -> f64 {
        let d2 = r * r + self.softening * self.softening;
        if d2 <= 0.0 {
            return 0.0;
        }
        self.gm * r / (d2 * d2.sqrt())
    }

    /// −G M / (r² + ε²)^½.
    fn potential(&self, r: f64) -> f64 {
        -self.gm / (r * r + self.softening * self.softening).sqrt()
    }
}

/// A spherical mass as an external acceleration: −g(r) r̂ about `centre`.
#[derive(Clone, Debug)]
pub struct CentralPull<M, const D: usize> {
    pub mass: M,
    pub centre: Vector<D>,
}

impl<M: SphericalMass, const D: usize> CentralPull<M, D> {
    /// The acceleration at `x` (zero at the centre).
    #[inline]
    pub fn at(&self, x: &Vector<D>) -> Vector<D> {
        let d = x - self.centre;
        let r = d.norm();
        if r > 0.0 {
            d * (-self.mass.pull(r) / r)
        } else {
            Vector::<D>::zeros()
        }
    }

    /// Σ m Φ(|x − centre|).
    pub fn potential_energy(&self, position: &[Vector<D>], mass: &[f64]) -> f64 {
        position
            .iter()
            .zip(mass)
            .map(|(x, m)| m * self.mass.potential((x - self.centre).norm()))
            .sum()
    }
}

impl<M: SphericalMass, const D: usize> ExternalAcceleration<D> for CentralPull<M, D> {
    /// Adds the pull to `out` (so that pulls can be summed).
    fn accelerations(&mut self, _time: f64, position: &[Vector<D>], out: &mut [Vector<D>]) {
        for (x, a) in position.iter().zip(out.iter_mut()) {
            *a += self.at(x);
        }
    }

    fn potential_energy(&self, position: &[Vector<D>], mass: &[f64]) -> Option<f64> {
        Some(CentralPull::potential_energy(self, position, mass))
    }
}

/// One fixed mass distribution of a scene's potential.
#[derive(Clone, Debug)]
pub enum PotentialComponent<const D: usize> {
    Halo(CentralPull<QuasiIsothermalHalo, D>),
    /// A point mass, softened or not (a Plummer sphere is a softened one).
    PointMass(CentralPull<PointMass, D>),
}

impl<const D: usize> PotentialComponent<D> {
    pub fn centre(&self) -> Vector<D> {
        match self {
            PotentialComponent::Halo(p) => p.centre,
            PotentialComponent::PointMass(p) => p.centre,
        }
    }

    pub fn at(&self, x: &Vector<D>) -> Vector<D> {
        match self {
            PotentialComponent::Halo(p) => p.at(x),
            PotentialComponent::PointMass(p) => p.at(x),
        }
    }

    pub fn potential_energy(&self, position: &[Vector<D>], mass: &[f64]) -> f64 {
        match self {
            PotentialComponent::Halo(p) => p.potential_energy(position, mass),
            PotentialComponent::PointMass(p) => p.potential_energy(position, mass),
        }
    }
}

/// The pull of a sum of fixed mass distributions (the halo of the seed's
/// galactic disk, a central point mass, ...), as one external acceleration.
#[derive(Clone, Debug, Default)]
pub struct Potential<const D: usize> {
    pub components: Vec<PotentialComponent<D>>,
}

impl<const D: usize> Potential<D> {
    /// The acceleration at `x`.
    pub fn at(&self, x: &Vector<D>) -> Vector<D> {
        self.components.iter().map(|c| c.at(x)).sum()
    }
}

impl<const D: usize> ExternalAcceleration<D> for Potential<D> {
    fn accelerations(&mut self, time: f64, position: &[Vector<D>], out: &mut [Vector<D>]) {
        // One pass per component keeps each loop free of the dispatch.
        for c in &mut self.components {
            match c {
                PotentialComponent::Halo(p) => p.accelerations(time, position, out),
                PotentialComponent::PointMass(p) => p.accelerations(time, position, out),
            }
        }
    }

    fn potential_energy(&self, position: &[Vector<D>], mass: &[f64]) -> Option<f64> {
        Some(
            self.components
                .iter()
                .map(|c| c.potential_energy(position, mass))
                .sum(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabulated_halo_matches_the_closed_form_for_k_1() {
        let closed = QuasiIsothermalHalo::new(1.0, 2.0, 0.5, 1.0, 10.0).unwrap();
        let mut table = closed.clone();
        table.tabulate(10.0);
        for &r in &[0.003, 0.01, 0.1, 0.5, 1.0, 3.7, 9.9] {
            let (a, b) = (closed.pull(r), table.pull(r));
            // Measured: 1.4e-6 relative at r = 0.003 (inside the first table
            // interval), 9e-10 at 0.01, 2e-10 at 0.1, below 1e-12 from 0.5.
            assert!((a - b).abs() < 2e-6 * a, "r = {r}: {a} vs {b}");
        }
    }

    #[test]
    fn halo_pull_is_finite_at_the_centre_and_flat_far_out() {
        // k = 1: ρ ~ 1/ξ² far out, so M ~ r and v_c tends to a constant,
        // (4π G ρ_h0 a²)^½.
        let h = QuasiIsothermalHalo::new(1.0, 1.0, 1.0, 1.0, 1.0).unwrap();
        let v_inf = (4.0 * std::f64::consts::PI).sqrt();
        assert!((h.circular_speed(1e4) - v_inf).abs() < 2e-2 * v_inf);
        assert!(h.pull(1e-6).is_finite() && h.pull(1e-6) < 1e-5);
        // Steeper k: the enclosed mass converges (k = 2: M → π² ρ_h0 a³).
        let h2 = QuasiIsothermalHalo::new(1.0, 1.0, 1.0, 2.0, 200.0).unwrap();
        let m_inf = std::f64::consts::PI.powi(2);
        assert!(
            (h2.enclosed(199.0) - m_inf).abs() < 1e-2 * m_inf,
            "{}",
            h2.enclosed(199.0)
        );
    }

    #[test]
    fn potentials_are_the_integrals_of_the_pulls() {
        // dΦ/dr = g by central differences, for the closed form (k = 1),
        // the table (k = 2), beyond the table, and the point masses.
        let closed = QuasiIsothermalHalo::new(1.0, 2.0, 0.5, 1.0, 10.0).unwrap();
        let table = QuasiIsothermalHalo::new(1.0, 2.0, 0.5, 2.0, 10.0).unwrap();
        let point = plummer(2.0, 0.3);
        let masses: [&dyn SphericalMass; 3] = [&closed, &table, &point];
        for m in masses {
            for &r in &[0.01, 0.3, 1.0, 4.0, 9.5, 12.0] {
                let e = 1e-5 * r;
                let slope = (m.potential(r + e) - m.potential(r - e)) / (2.0 * e);
                assert!(
                    (slope - m.pull(r)).abs() < 1e-6 * m.pull(r),
                    "r = {r}: {slope}"
                );
            }
        }
        // The table agrees with the closed form for k = 1.
        let mut tabulated = closed.clone();
        tabulated.tabulate(10.0);
        for &r in &[0.2, 3.0, 9.0] {
            assert!((tabulated.potential(r) - closed.potential(r)).abs() < 1e-9);
        }
    }

    #[test]
    fn point_mass_and_plummer_pull() {
        let p = PointMass {
            gm: 2.0,
            softening: 0.0,
        };
        assert!((p.pull(2.0) - 0.5).abs() < 1e-15);
        let s = plummer(2.0, 1.0);
        // r = b: G M r / (2 b²)^(3/2).
        assert!((s.pull(1.0) - 2.0 / 2f64.powf(1.5)).abs() < 1e-15);
        let mut pull = CentralPull {
            mass: p,
            centre: Vector::<2>::zeros(),
        };
        let x = [Vector::<2>::new(0.0, 2.0)];
        let mut a = [Vector::<2>::zeros()];
        pull.accelerations(0.0, &x, &mut a);
        assert!((a[0] - Vector::<2>::new(0.0, -0.5)).norm() < 1e-15);
    }
}
