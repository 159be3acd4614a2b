//! The seed's galactic gas disk (section 3): initial conditions of a gas
//! disk in rotational equilibrium in a fixed external potential.
//!
//! Surface density Σ(R) = Σ₀ / cosh(R/L) out to R_max (eq. 28), in the x–y
//! plane about `centre`, turning counter-clockwise about +z. The particles
//! have equal masses and sit on rings: each annulus of the disk is as wide
//! as the local particle spacing and holds a whole number of particles,
//! evenly spaced in angle with a phase that changes from ring to ring (the
//! golden ratio), so that no lattice direction is preferred. One particle
//! sits at the centre.
//!
//! In 2D the SPH density is Σ. The thin 3D variant stacks every ring into
//! layers in z that follow the isothermal vertical equilibrium in the
//! potential, ρ(R, z) = Σ(R) / (√(2π) H) exp(−z²/2H²) with H = c/ν(R) and
//! ν² = ∂²Φ/∂z² in the mid-plane (the thin-disk approximation).
//!
//! Velocities come from rotational equilibrium with the pressure gradient,
//! v_φ² = R ∂Φ/∂R + (R/ρ) ∂P/∂R, for a barotropic gas: isothermal,
//! P = c² ρ, or polytropic, P = K ρ^Γ. The gas then evolves adiabatically
//! with the scene's γ: the initial state is a steady state whatever γ is.

use crate::diagnostics::Snapshot;
use crate::math::{point_or_origin, relative_change, RunningIntegral, Vector};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the initial pressure follows the density.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureLaw {
    /// P = c² ρ (c: `sound_speed`, the isothermal sound speed).
    Isothermal,
    /// P = K ρ^Γ (`polytropic_constant`, `polytropic_exponent`).
    Polytropic,
}

impl PressureLaw {
    /// The scene's name of the law.
    pub fn name(self) -> &'static str {
        match self {
            PressureLaw::Isothermal => "isothermal",
            PressureLaw::Polytropic => "polytropic",
        }
    }
}

/// The `[disk]` table of a scene.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DiskSpec {
    /// Centre of the disk (default: the origin).
    #[serde(default)]
    pub centre: Option<Vec<f64>>,
    /// Σ₀, the surface density at the centre.
    pub surface_density: f64,
    /// L, the radial scale of eq. 28.
    pub scale_length: f64,
    /// R_max, the edge of the disk.
    pub radius: f64,
    /// About this many particles (the rings give a few more or fewer).
    pub particles: u64,
    pub pressure_law: PressureLaw,
    /// Isothermal sound speed c (isothermal law).
    #[serde(default)]
    pub sound_speed: Option<f64>,
    /// K (polytropic law).
    #[serde(default)]
    pub polytropic_constant: Option<f64>,
    /// Γ (polytropic law; default: the gas's γ, i.e. isentropic).
    #[serde(default)]
    pub polytropic_exponent: Option<f64>,
}

/// A barotropic law P(ρ) with its slope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Barotrope {
    Isothermal { sound_speed: f64 },
    Polytropic { constant: f64, exponent: f64 },
}

impl Barotrope {
    pub fn pressure(&self, density: f64) -> f64 {
        match *self {
            Barotrope::Isothermal { sound_speed } => sound_speed * sound_speed * density,
            Barotrope::Polytropic { constant, exponent } => constant * density.powf(exponent),
        }
    }

    /// dP/dρ.
    pub fn slope(&self, density: f64) -> f64 {
        match *self {
            Barotrope::Isothermal { sound_speed } => sound_speed * sound_speed,
            Barotrope::Polytropic { constant, exponent } => {
                constant * exponent * density.powf(exponent - 1.0)
            }
        }
    }
}

/// One ring of particles: `count` particles at radius `radius`, the first
/// at angle 2π·`phase`/`count`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ring {
    pub radius: f64,
    pub count: usize,
    pub phase: f64,
    /// Layers in z (1 in 2D); the ring has `count` particles per layer.
    pub layers: usize,
}

/// The disk, ready to place particles.
#[derive(Clone, Debug)]
pub struct Disk {
    pub surface_density: f64,
    pub scale_length: f64,
    pub radius: f64,
    pub gas: Barotrope,
    /// M(<R) = ∫ 2πR Σ dR.
    mass: RunningIntegral,
}

/// Nodes of the enclosed-mass table.
const TABLE: usize = 4096;

impl DiskSpec {
    /// Check the values (keys under `prefix`) and make the disk; `gamma`
    /// is the gas's γ (the default Γ), `dimension` the scene's.
    pub fn disk(&self, prefix: &str, gamma: f64, dimension: usize) -> Result<Disk> {
        let key = |f: &str| format!("{prefix}.{f}");
        let positive = |f: &str, v: f64| Error::positive(key(f), v);
        if dimension == 1 {
            return Err(Error::scene(prefix, "a disk needs dimension 2 or 3"));
        }
        if let Some(c) = &self.centre {
            if c.len() != dimension || !c.iter().all(|v| v.is_finite()) {
                return Err(Error::scene(
                    key("centre"),
                    format!("needs {dimension} finite values"),
                ));
            }
        }
        positive("surface_density", self.surface_density)?;
        positive("scale_length", self.scale_length)?;
        positive("radius", self.radius)?;
        if self.particles < 2 {
            return Err(Error::scene(key("particles"), "needs at least 2"));
        }
        if self.particles > 100_000_000 {
            return Err(Error::scene(key("particles"), "too many particles"));
        }
        let unused = |f: &str, v: &Option<f64>| match v {
            Some(_) => Err(Error::scene(
                key(f),
                format!(
                    "not used by pressure_law = \"{}\"",
                    self.pressure_law.name()
                ),
            )),
            None => Ok(()),
        };
        let needed = |f: &str, v: Option<f64>| {
            v.ok_or_else(|| {
                Error::scene(
                    key(f),
                    format!("missing: {} gas needs it", self.pressure_law.name()),
                )
            })
            .and_then(|v| positive(f, v))
        };
        let gas = match self.pressure_law {
            PressureLaw::Isothermal => {
                unused("polytropic_constant", &self.polytropic_constant)?;
                unused("polytropic_exponent", &self.polytropic_exponent)?;
                Barotrope::Isothermal {
                    sound_speed: needed("sound_speed", self.sound_speed)?,
                }
            }
            PressureLaw::Polytropic => {
                unused("sound_speed", &self.sound_speed)?;
                if dimension == 3 {
                    return Err(Error::scene(
                        key("pressure_law"),
                        "the thin 3D disk's vertical structure is isothermal",
                    ));
                }
                Barotrope::Polytropic {
                    constant: needed("polytropic_constant", self.polytropic_constant)?,
                    exponent: positive(
                        "polytropic_exponent",
                        self.polytropic_exponent.unwrap_or(gamma),
                    )?,
                }
            }
        };
        Ok(Disk::new(
            self.surface_density,
            self.scale_length,
            self.radius,
            gas,
        ))
    }

    /// The centre as a vector (the origin if not given).
    pub fn centre<const D: usize>(&self) -> Vector<D> {
        point_or_origin(self.centre.as_deref())
    }
}

impl Disk {
    pub fn new(surface_density: f64, scale_length: f64, radius: f64, gas: Barotrope) -> Self {
        let sigma = |r: f64| 2.0 * PI * r * surface_density / (r / scale_length).cosh();
        Disk {
            surface_density,
            scale_length,
            radius,
            gas,
            mass: RunningIntegral::new(sigma, radius, TABLE),
        }
    }

    /// Σ(R) of eq. 28 (0 beyond R_max).
    pub fn surface_density_at(&self, r: f64) -> f64 {
        if r > self.radius {
            return 0.0;
        }
        self.surface_density / (r / self.scale_length).cosh()
    }

    /// M(<R).
    pub fn mass_within(&self, r: f64) -> f64 {
        self.mass.at(r)
    }

    pub fn total_mass(&self) -> f64 {
        self.mass.total()
    }

    /// The rings for about `particles` equal-mass particles, and the mass
    /// of each. `layers(R, w)` is the number of z layers of a ring at
    /// radius R and width w (1 in 2D); `spacing(R, m)` the particle
    /// spacing at R for particles of mass m.
    fn rings(
        &self,
        particles: usize,
        spacing: impl Fn(f64, f64) -> f64,
        layers: impl Fn(f64, f64) -> usize,
    ) -> (Vec<Ring>, f64) {
        let total = self.total_mass();
        let nominal = total / particles as f64;
        const GOLDEN: f64 = 0.618_033_988_749_894_9;
        // Greedy: an annulus from the inner edge a is about one spacing
        // wide and holds count × layers particles of the nominal mass.
        let mut counts: Vec<(usize, usize)> = vec![(1, 1)]; // the centre
        let mut placed = 1usize;
        loop {
            let a = self.mass.inverse(placed as f64 * nominal);
            let remaining = total - placed as f64 * nominal;
            let w = spacing(a, nominal);
            let r = a + 0.5 * w;
            let count = ((2.0 * PI * r / w).round() as usize).max(1);
            let layers = layers(r, w).max(1);
            let n = count * layers;
            if remaining < 0.5 * n as f64 * nominal {
                break;
            }
            counts.push((count, layers));
            placed += n;
        }
        // Equal masses that add up to the disk's mass exactly; each ring at
        // the radius that halves its annulus's mass.
        let mass = total / placed as f64;
        let mut before = 0usize;
        let rings = counts
            .iter()
            .enumerate()
            .map(|(k, &(count, layers))| {
                let n = count * layers;
                let radius = if k == 0 {
                    0.0
                } else {
                    self.mass.inverse((before as f64 + 0.5 * n as f64) * mass)
                };
                before += n;
                Ring {
                    radius,
                    count,
                    phase: (k as f64 * GOLDEN).fract(),
                    layers,
                }
            })
            .collect();
        (rings, mass)
    }

    /// v_φ² = R [g_R + (dP/dρ) ∂ln ρ/∂R] at (R, z) for a gas of density ρ
    /// there; `dlnrho_dr` is ∂ln ρ/∂R. Negative where pressure outweighs
    /// the pull.
    fn rotation_squared(&self, r: f64, g_r: f64, density: f64, dlnrho_dr: f64) -> f64 {
        r * (g_r + self.gas.slope(density) * dlnrho_dr)
    }

    /// The gas particles of the disk in D = 2 or 3 dimensions about
    /// `centre`, in rotational equilibrium in the acceleration field
    /// `pull` (the scene's potential), with specific internal energy
    /// P/((γ − 1) ρ). Refuses a disk whose pressure outweighs the pull
    /// somewhere (v_φ² < 0), naming the radius.
    pub fn particles<const D: usize>(
        &self,
        particles: usize,
        centre: Vector<D>,
        gamma: f64,
        pull: impl Fn(&Vector<D>) -> Vector<D>,
    ) -> Result<Vec<DiskParticle<D>>> {
        assert!(D == 2 || D == 3, "a disk lives in 2 or 3 dimensions");
        let at = |r: f64, z: f64| {
            let mut x = centre;
            x[0] += r;
            if D == 3 {
                x[2] += z;
            }
            x
        };
        // g_R in the mid-plane, and ν² = −∂g_z/∂z there (3D).
        let g_r = |r: f64, z: f64| -pull(&at(r, z))[0];
        let dz = 1e-4 * self.scale_length;
        let vertical = |r: f64| -pull(&at(r, dz))[D - 1] / dz;
        let (sound_speed, thin) = match self.gas {
            Barotrope::Isothermal { sound_speed } => (sound_speed, D == 3),
            Barotrope::Polytropic { .. } => (0.0, false),
        };
        let height = |r: f64| -> Result<f64> {
            let nu2 = vertical(r);
            if !(nu2.is_finite() && nu2 > 0.0) {
                return Err(Error::scene(
                    "disk",
                    format!("the potential does not confine the disk vertically at R = {r}"),
                ));
            }
            Ok(sound_speed / nu2.sqrt())
        };
        // Mid-plane density and the particle spacing there.
        let midplane = |r: f64| -> f64 {
            let sigma = self.surface_density_at(r.min(self.radius));
            if thin {
                sigma / ((2.0 * PI).sqrt() * height(r).unwrap_or(f64::INFINITY))
            } else {
                sigma
            }
        };
        let spacing = |r: f64, m: f64| (m / midplane(r)).powf(1.0 / D as f64);
        // Layers: the column Σ holds Σ/(ρ_mid w) spacings of height w.
        let layers = |r: f64, w: f64| {
            if thin {
                (self.surface_density_at(r.min(self.radius)) / (midplane(r) * w)).round() as usize
            } else {
                1
            }
        };
        let (rings, mass) = self.rings(particles, spacing, layers);
        // Quantiles of the Gaussian for the layers: ∫₀^u e^(−s²/2) ds.
        let gauss = RunningIntegral::new(|s| (-0.5 * s * s).exp(), 8.0, 2048);
        let dlnsigma = |r: f64| -(r / self.scale_length).tanh() / self.scale_length;
        let mut out = Vec::with_capacity(rings.iter().map(|r| r.count * r.layers).sum());
        for ring in &rings {
            let r = ring.radius;
            let sigma = self.surface_density_at(r);
            let h = if thin { height(r)? } else { 0.0 };
            // Equal-mass slices of the Gaussian column, at their middles,
            // spread to keep the column's second moment H².
            let quantile = |layer: usize| {
                let q = (layer as f64 + 0.5) / ring.layers as f64;
                let half = gauss.total();
                if q >= 0.5 {
                    gauss.inverse((2.0 * q - 1.0) * half)
                } else {
                    -gauss.inverse((1.0 - 2.0 * q) * half)
                }
            };
            let second_moment =
                (0..ring.layers).map(|l| quantile(l).powi(2)).sum::<f64>() / ring.layers as f64;
            let spread = if second_moment > 0.0 {
                second_moment.sqrt().recip()
            } else {
                1.0
            };
            for layer in 0..ring.layers {
                let u = quantile(layer) * spread;
                let z = u * h;
                let density = if thin {
                    sigma / ((2.0 * PI).sqrt() * h) * (-0.5 * u * u).exp()
                } else {
                    sigma
                };
                // ∂ln ρ/∂R: of Σ, and in 3D of 1/H and of the Gaussian,
                // by central differences of ln H (H is smooth).
                let dlnrho = if thin && r > 0.0 {
                    let e = 1e-5 * self.scale_length;
                    let dlnh = ((height(r + e)? / height((r - e).max(0.0))?).ln())
                        / (r + e - (r - e).max(0.0));
                    dlnsigma(r) - dlnh * (1.0 - u * u)
                } else {
                    dlnsigma(r)
                };
                let v2 = self.rotation_squared(r, g_r(r, z), density, dlnrho);
                if v2 < 0.0 && r > 0.0 {
                    return Err(Error::scene(
                        "disk",
                        format!(
                            "pressure outweighs the pull at R = {r:.4}: v_phi^2 = {v2:.3e} < 0 \
                             (a colder disk or a deeper potential)"
                        ),
                    ));
                }
                let speed = v2.max(0.0).sqrt();
                let pressure = self.gas.pressure(density);
                let internal_energy = pressure / ((gamma - 1.0) * density);
                for j in 0..ring.count {
                    let theta = 2.0 * PI * (j as f64 + ring.phase) / ring.count as f64;
                    let (s, c) = theta.sin_cos();
                    let mut position = at(0.0, z);
                    position[0] += r * c;
                    position[1] += r * s;
                    let mut velocity = Vector::<D>::zeros();
                    velocity[0] = -speed * s;
                    velocity[1] = speed * c;
                    out.push(DiskParticle {
                        position,
                        velocity,
                        mass,
                        density,
                        internal_energy,
                    });
                }
            }
        }
        Ok(out)
    }
}

/// One gas particle of the disk's initial state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskParticle<const D: usize> {
    pub position: Vector<D>,
    pub velocity: Vector<D>,
    pub mass: f64,
    pub density: f64,
    pub internal_energy: f64,
}

/// What a disk run is measured by: the disk of the scene about its centre
/// (angular momentum L_z and the mass still inside R_max).
#[derive(Clone, Debug)]
pub struct DiskReference {
    /// Centre in the x–y plane.
    pub centre: [f64; 2],
    /// The initial disk: Σ(R) = Σ₀/cosh(R/L) out to R_max, its total mass.
    pub profile: Disk,
}

/// The same centre and law Σ(R) (the enclosed-mass table follows from them).
impl PartialEq for DiskReference {
    fn eq(&self, other: &Self) -> bool {
        let law = |d: &Disk| (d.surface_density, d.scale_length, d.radius, d.gas);
        self.centre == other.centre && law(&self.profile) == law(&other.profile)
    }
}

impl DiskReference {
    /// The disk of `scene`; `None` without one (or with a disk the scene's
    /// validation would refuse).
    pub fn of(scene: &super::Scene) -> Option<Self> {
        let spec = scene.disk.as_ref()?;
        let profile = spec.disk("disk", scene.gas.gamma, scene.dimension).ok()?;
        let c = spec.centre::<2>();
        Some(DiskReference {
            centre: [c[0], c[1]],
            profile,
        })
    }

    /// R_max, the initial edge of the disk.
    pub fn radius(&self) -> f64 {
        self.profile.radius
    }

    /// L_z and the mass inside R_max of a snapshot.
    pub fn totals(&self, s: &Snapshot) -> DiskTotals {
        DiskTotals {
            angular_momentum: s.angular_momentum_z(self.centre),
            mass_within: (0..s.len())
                .filter(|&k| s.radius(k, self.centre) <= self.radius())
                .map(|k| s.mass[k])
                .sum(),
        }
    }

    /// The share of the disk's initial mass inside R_max.
    pub fn mass_fraction(&self, t: &DiskTotals) -> f64 {
        t.mass_within / self.profile.total_mass()
    }

    /// Σ(R) at the centres of [`PROFILE_ANNULI`] equal annuli out to
    /// R_max: the particles' density (in 2D the density is Σ) averaged with
    /// cloud-in-cell weights ([`Snapshot::radial_profile_smooth`]), so the
    /// profile does not jump when the disk's rings drift across an
    /// annulus' edge; `None` where no particle is near.
    pub fn surface_density_profile(&self, s: &Snapshot) -> Vec<Option<f64>> {
        s.radial_profile_smooth(self.centre, self.radius(), PROFILE_ANNULI, |k| s.density[k])
    }

    /// Σ(R, t)/Σ(R, 0) in every annulus: `None` for one empty at t = 0, 0
    /// for one emptied since.
    pub fn profile_ratios(&self, start: &Snapshot, now: &Snapshot) -> Vec<Option<f64>> {
        self.surface_density_profile(start)
            .into_iter()
            .zip(self.surface_density_profile(now))
            .map(|(a, b)| a.map(|a| b.unwrap_or(0.0) / a))
            .collect()
    }

    /// How far the disk has moved from its profile: the worst
    /// |Σ(R, t)/Σ(R, 0) − 1| over the [`PROFILE_INNER`] annuli inside
    /// 0.8 R_max (the edge spreads into the vacuum by design; an annulus
    /// empty at t = 0 is skipped, one emptied since counts as 1). 0.014
    /// after two turns of the seed's disk at 20 000 particles
    /// (tests/galactic_disk.rs).
    pub fn profile_error(&self, start: &Snapshot, now: &Snapshot) -> f64 {
        self.profile_ratios(start, now)
            .into_iter()
            .take(PROFILE_INNER)
            .flatten()
            .map(|r| (r - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

/// Equal annuli of the disk's profile out to R_max…
pub const PROFILE_ANNULI: usize = 20;
/// …of which [`DiskReference::profile_error`] reads the inner ones, out to
/// 0.8 R_max.
pub const PROFILE_INNER: usize = 16;

/// What a disk conserves, or loses, of one snapshot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiskTotals {
    /// L_z = Σ m (Δx v_y − Δy v_x) about the centre.
    pub angular_momentum: f64,
    /// Σ m over the particles with R ≤ R_max.
    pub mass_within: f64,
}

impl DiskTotals {
    /// (L_z − L_z0)/|L_z0| (L_z − L_z0 when L_z0 = 0), the drift of L_z since `start`.
    pub fn angular_momentum_drift(&self, start: &DiskTotals) -> f64 {
        relative_change(start.angular_momentum, self.angular_momentum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk() -> Disk {
        Disk::new(1.0, 1.0, 3.0, Barotrope::Isothermal { sound_speed: 0.1 })
    }

    #[test]
    fn rings_hold_the_disk_mass_in_equal_particles() {
        let d = disk();
        let p = d
            .particles::<2>(20_000, Vector::<2>::zeros(), 5.0 / 3.0, |x| -x)
            .unwrap();
        let n = p.len();
        assert!((n as f64 - 20_000.0).abs() < 200.0, "{n} particles");
        let m: f64 = p.iter().map(|q| q.mass).sum();
        assert!((m - d.total_mass()).abs() < 1e-12 * m);
        // M(<R) of ∫ 2πR/cosh R, by a fine midpoint sum.
        let exact: f64 = (0..300_000)
            .map(|k| {
                let r = (k as f64 + 0.5) * 1e-5;
                2.0 * PI * r / r.cosh() * 1e-5
            })
            .sum();
        assert!((d.total_mass() - exact).abs() < 1e-9, "{}", d.total_mass());
        // The mass inside R follows M(<R) to within a ring.
        for &r in &[0.5, 1.0, 2.0] {
            let inside: f64 = p
                .iter()
                .filter(|q| q.position.norm() < r)
                .map(|q| q.mass)
                .sum();
            let ring = 2.0
                * PI
                * r
                * d.surface_density_at(r)
                * (p[0].mass / d.surface_density_at(r)).sqrt();
            assert!(
                (inside - d.mass_within(r)).abs() < ring,
                "R = {r}: {inside}"
            );
        }
    }

    #[test]
    fn rotation_balances_pull_and_pressure() {
        // Pull g = R (harmonic), isothermal: v² = R² − c² R tanh R.
        let d = disk();
        let p = d
            .particles::<2>(2_000, Vector::<2>::zeros(), 1.4, |x| -x)
            .unwrap();
        for q in &p[1..] {
            let r = q.position.norm();
            let v2 = r * r - 0.01 * r * r.tanh();
            assert!((q.velocity.norm_squared() - v2).abs() < 1e-12, "R = {r}");
            assert!(q.velocity.dot(&q.position).abs() < 1e-12);
            assert!((q.internal_energy - 0.01 / 0.4).abs() < 1e-15);
        }
        // Too hot for the pull: refused, with the radius.
        let hot = Disk::new(1.0, 1.0, 3.0, Barotrope::Isothermal { sound_speed: 2.0 });
        let e = hot.particles::<2>(2_000, Vector::<2>::zeros(), 1.4, |x| -x * 0.1);
        assert!(e.unwrap_err().to_string().contains("pressure outweighs"));
    }
}

#[cfg(test)]
mod measures {
    use super::*;
    use std::f64::consts::PI;

    /// A disk of Σ₀ = 2, L = 1, R_max = 3 centred at (1, −1).
    pub fn disk_info() -> DiskReference {
        DiskReference {
            centre: [1.0, -1.0],
            profile: Disk::new(2.0, 1.0, 3.0, Barotrope::Isothermal { sound_speed: 0.1 }),
        }
    }

    /// A 2D snapshot of particles at `(x, y, v_x, v_y, mass, density)`.
    pub fn snapshot(rows: &[[f64; 6]]) -> Snapshot {
        Snapshot {
            dimension: 2,
            id: (0..rows.len() as u64).collect(),
            position: rows.iter().flat_map(|r| [r[0], r[1]]).collect(),
            velocity: rows.iter().flat_map(|r| [r[2], r[3]]).collect(),
            mass: rows.iter().map(|r| r[4]).collect(),
            density: rows.iter().map(|r| r[5]).collect(),
            pressure: rows.iter().map(|r| 0.01 * r[5]).collect(),
            internal_energy: vec![0.015; rows.len()],
            smoothing_length: vec![0.1; rows.len()],
            sound_speed: vec![0.1; rows.len()],
            ..Default::default()
        }
    }

    #[test]
    fn radius_rotation_and_angular_momentum_about_the_centre() {
        let d = disk_info();
        // (2, −1) is R = 1 east of the centre moving north at 3: v_φ = 3;
        // (1, 1) is R = 2 north moving east at 0.5: clockwise, v_φ = −0.5;
        // the centre itself has v_φ = 0 whatever it does.
        let s = snapshot(&[
            [2.0, -1.0, 0.0, 3.0, 1.0, 1.0],
            [1.0, 1.0, 0.5, 0.0, 2.0, 1.0],
            [1.0, -1.0, 4.0, 4.0, 5.0, 1.0],
            [4.0, 3.0, 0.0, 1.0, 1.5, 1.0],
        ]);
        assert_eq!(s.radius(0, d.centre), 1.0);
        assert_eq!(s.radius(1, d.centre), 2.0);
        assert_eq!(s.radius(3, d.centre), 5.0);
        assert_eq!(s.rotation_speed(0, d.centre), 3.0);
        assert_eq!(s.rotation_speed(1, d.centre), -0.5);
        assert_eq!(s.rotation_speed(2, d.centre), 0.0);
        // (3, 4) from the centre moving +y at 1: j = 3, v_φ = 3/5.
        assert_eq!(s.specific_angular_momentum(3, d.centre), 3.0);
        assert!((s.rotation_speed(3, d.centre) - 0.6).abs() < 1e-15);
        let t = d.totals(&s);
        // L_z = 1·3 + 2·(−2·0.5) + 5·0 + 1.5·3.
        assert_eq!(t.angular_momentum, 3.0 - 2.0 + 4.5);
        // R = 5 is beyond R_max = 3.
        assert_eq!(t.mass_within, 8.0);
    }

    #[test]
    fn a_rigidly_turning_ring_has_l_equal_m_r_squared_omega() {
        let d = disk_info();
        let (r, omega, n) = (2.0, 0.7, 12);
        let rows: Vec<[f64; 6]> = (0..n)
            .map(|j| {
                let (s, c) = (2.0 * PI * j as f64 / n as f64).sin_cos();
                [
                    1.0 + r * c,
                    -1.0 + r * s,
                    -omega * r * s,
                    omega * r * c,
                    0.25,
                    1.0,
                ]
            })
            .collect();
        let s = snapshot(&rows);
        let t = d.totals(&s);
        let expected = n as f64 * 0.25 * r * r * omega;
        assert!((t.angular_momentum - expected).abs() < 1e-12, "{t:?}");
        for k in 0..n {
            assert!((s.rotation_speed(k, d.centre) - omega * r).abs() < 1e-12);
        }
        // All of the ring's mass is inside R_max; the disk's mass is
        // ∫ 2πR Σ₀/cosh R dR to R = 3, by a fine midpoint sum.
        let disk_mass: f64 = (0..300_000)
            .map(|k| {
                let r = (k as f64 + 0.5) * 1e-5;
                2.0 * PI * r * 2.0 / r.cosh() * 1e-5
            })
            .sum();
        assert!((d.mass_fraction(&t) - 3.0 / disk_mass).abs() < 1e-9);
    }

    #[test]
    fn the_disk_of_a_scene() {
        let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
        let scene = crate::Scene::from_file(&scenes.join("galactic_disk.toml")).unwrap();
        let d = DiskReference::of(&scene).unwrap();
        assert_eq!(d.centre, [0.0, 0.0]);
        assert_eq!(d.radius(), 5.0);
        assert_eq!(d.profile.surface_density_at(0.0), 1.0);
        let tube = crate::Scene::from_file(&scenes.join("sod_seed_1d.toml")).unwrap();
        assert!(DiskReference::of(&tube).is_none());
    }
}
