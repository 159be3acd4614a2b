//! Scene files (TOML): everything a run needs. Unknown keys and bad values
//! are refused with an error that names the key.
//!
//! ```toml
//! dimension = 1
//! t_end = 0.3
//! output_times = [0.1, 0.2]      # optional; t = 0 and t_end are always written
//! reference = "riemann"          # optional: L1 errors against the exact solution
//! # l1_window = [-0.4, 0.4]      # optional: x range of the L1 errors (default: the middle 80 %)
//! [domain]
//! lo = [-0.5]
//! hi = [0.5]
//! [gas]
//! gamma = 1.6666666666666667
//! [scheme]                       # optional; see SchemeConfig for keys and defaults
//! density = "summation"
//! [boundary.x]                   # per axis and side: free (default), periodic,
//! low = "morris_wall"            #   morris_wall, monaghan_wall, recycle, inflow,
//! high = "morris_wall"           #   outflow
//! # inflow = { density = 1.0, pressure = 1.0, velocity = [1.0] }   # for recycle, inflow
//! # repulsion = { strength = 2.0, range = 0.002, p1 = 12, p2 = 6 } # monaghan_wall; optional
//! [[region]]                     # a lattice of gas particles
//! lo = [-0.5]
//! hi = [0.0]
//! spacing = 0.001                # or: particles = 500
//! density = 1.0
//! pressure = 1.0
//! velocity = [0.0]               # optional, default 0
//! # lattice = "hexagonal"        # 2D: close-packed rows (default "cubic": the axes' grid)
//! # jitter = 0.1                 # sites displaced by up to ±0.1 spacing per axis (default 0)
//! ```
//!
//! Instead of (or beside) lattice regions, a 2D or 3D scene may hold the
//! seed's galactic gas disk, `[disk]` (keys in [`DiskSpec`]), and any scene
//! may switch on fixed external potentials, summed, each a `[[potential]]`
//! table (keys in [`PotentialSpec`]):
//!
//! ```toml
//! [[potential]]
//! kind = "quasi_isothermal_halo"  # or "point_mass", "plummer"
//! gravitational_constant = 1.0
//! central_density = 0.3708
//! core_radius = 1.0
//! exponent = 1.0
//! centre = [0.0, 0.0]            # optional, default the origin
//! [disk]
//! surface_density = 1.0
//! scale_length = 1.0
//! radius = 3.0
//! particles = 20000
//! pressure_law = "isothermal"
//! sound_speed = 0.1
//! ```
//!
//! A `[problem]` table applies a named set-up to the gas (the regions', and
//! an `[initial]` file's) once it is laid out (keys in [`ProblemSpec`]):
//!
//! ```toml
//! [problem]
//! kind = "sedov"                 # energy added to the gas within radius of centre
//! energy = 1.0
//! radius = 0.02
//! # kind = "noh", speed = 1.0    # or: all the gas falling in towards centre
//! centre = [0.0, 0.0]            # optional, default the origin
//! ```
//!
//! The other kinds, each with its defaults (every key optional):
//!
//! ```toml
//! [problem]                      # 2D, or a column along z in 3D; the gas of one density
//! kind = "gresho"                # Gresho–Chan vortex: v_φ and p(r) (through e) set
//! peak_velocity = 1.0            # v0 = v_φ at r = 0.2; p = central_pressure + ρ v0² × the rise
//! central_pressure = 5.0         # p at r = 0 (5: the standard vortex)
//! centre = [0.0, 0.0]
//! ```
//!
//! ```toml
//! [problem]                      # 2D; regions: a dense stripe (middle half in y), light layers
//! kind = "kelvin_helmholtz"      # McNally et al. 2012: velocities set, densities from the regions (smoothed with [relax])
//! shear_velocity = 1.0           # Δv: layers at +Δv/2, the stripe at −Δv/2
//! smoothing = 0.025              # δ, the width of the velocity change at each interface
//! amplitude = 0.01               # v_y = amplitude sin(k (x − x0)), k = 2π mode / L_x
//! mode = 2
//! ```
//!
//! ```toml
//! [problem]                      # 2D; regions: the dense square (middle half in x and y)
//! kind = "square"                #   and the gas around it
//! velocity = [0.0, 0.0]          # all the gas carried at this velocity
//! ```
//!
//! Gas particles may also come from a CSV file with the columns of our
//! snapshots (`id,x[,y[,z]],vx[,vy[,vz]],rho,p,e,m,h`), beside or instead of
//! regions; they are added after the regions' gas, with new ids in row
//! order, and a `[problem]` acts on them too:
//!
//! ```toml
//! [initial]
//! file = "ics.csv"               # relative to the scene file's folder (Scene::from_file),
//!                                # else to the working directory (Scene::from_toml)
//! ```
//!
//! Positions, `m` and `rho` are required; `e`, or else `p` (e from the gas
//! law); each velocity component defaults to 0; `id` and `h` are read and
//! ignored; other columns are refused. A file named `*.hdf5` or `*.h5` is
//! read as HDF5 in the SWIFT/GADGET layout of our snapshots
//! ([`crate::io::read_hdf5_particles`]: `PartType0/Coordinates`, `Masses`,
//! `Density`, `InternalEnergy` or else `Pressure`, `Velocities` optional),
//! with the same checks. A bad value is refused with its row
//! and column under the key `initial.file`
//! (`ics.csv: row 17 (line 18), column rho: not a number: "abc"`), and so
//! is a particle outside the domain. The rules are those of
//! [`crate::io::read_particles`]. `--particles` cannot rescale such a
//! scene.
//!
//! Lattices meet badly where two spacings touch, and cannot give a density
//! that varies smoothly with equal masses. A `[relax]` table moves the
//! regions' particles, before t = 0, towards a glass whose SPH density is
//! the regions' (for `kind = "kelvin_helmholtz"`, McNally et al.'s density
//! smoothed over δ), by damped steps of the scheme ([`Sim::relax`]); each
//! particle then takes the state of the region where it ended. Every side
//! must be periodic or a wall, and the gas all the regions' (keys in
//! [`RelaxSpec`]):
//!
//! ```toml
//! [relax]
//! iterations = 200               # damped steps (short-wave errors go in tens)
//! ```
//!
//! The Kelvin–Helmholtz and square set-ups take the densities from the
//! regions: with equal-mass particles a density ratio is a ratio of lattice
//! spacings (ρ ∝ spacing^−D), so each region gets its own spacing, and all
//! regions must share one pressure (`region[k].pressure` named if not).
//! The Gresho vortex needs one density for all regions. Their references:
//! [`Scene::gresho`], [`Scene::kelvin_helmholtz`] and [`Scene::shear_layer`],
//! [`Scene::square`].

use super::blast::{self, RadialReference, RadialSolution, Seed};
pub use super::disk::DiskSpec;
use super::kelvin_helmholtz::KelvinHelmholtz;
use super::riemann::RiemannReference;
use super::square::Square;
use super::vortex::GreshoReference;
use crate::boundary::{Boundaries, BoundaryKind, InflowState, Repulsion, WholeGas};
use crate::decomposition::{Decomposition, RankBox};
use crate::domain::{Domain, Side};
use crate::eos::IdealGas;
use crate::exact::{GreshoVortex, Noh, RiemannProblem, SedovTaylor, ShearLayer, State};
use crate::hydro::SchemeConfig;
use crate::io::checkpoint::CheckpointFile;
use crate::io::{self, ParticleTable};
use crate::math::{point_or_origin, Vector, AXIS_NAMES};
use crate::potential::{
    plummer, CentralPull, ExternalAcceleration, PointMass, Potential, PotentialComponent,
    QuasiIsothermalHalo,
};
use crate::sim::{Sim, Simulation};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub name: Option<String>,
    pub dimension: usize,
    pub t_end: f64,
    #[serde(default)]
    pub output_times: Vec<f64>,
    #[serde(default)]
    pub reference: Option<Reference>,
    /// The x range over which a Riemann reference's L1 errors are taken
    /// (default: the domain's middle 80 % along x, see
    /// [`RiemannReference::default_window`]).
    #[serde(default)]
    pub l1_window: Option<[f64; 2]>,
    pub domain: DomainSpec,
    pub gas: GasSpec,
    #[serde(default)]
    pub scheme: SchemeConfig,
    pub boundary: BTreeMap<String, AxisBoundary>,
    #[serde(rename = "region", default)]
    pub regions: Vec<RegionSpec>,
    /// The seed's galactic gas disk (2D, or thin 3D).
    #[serde(default)]
    pub disk: Option<DiskSpec>,
    /// Fixed external potentials, summed (none: no body force at all).
    #[serde(rename = "potential", default)]
    pub potentials: Vec<PotentialSpec>,
    /// A named set-up applied to the gas of the regions and of the
    /// initial file (keys in [`ProblemSpec`]).
    #[serde(default)]
    pub problem: Option<ProblemSpec>,
    /// Gas particles read from a CSV file (keys in [`InitialSpec`]).
    #[serde(default)]
    pub initial: Option<InitialSpec>,
    /// The regions' gas relaxed towards a glass before t = 0 (keys in
    /// [`RelaxSpec`]).
    #[serde(default)]
    pub relax: Option<RelaxSpec>,
    /// The folder a relative `initial.file` is resolved against: the scene
    /// file's folder for [`Scene::from_file`], else the working directory.
    #[serde(skip)]
    pub base_dir: Option<std::path::PathBuf>,
}

/// What a scene's simulation will take in memory ([`Scene::memory_estimate`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// Gas particles the scene creates.
    pub gas: usize,
    /// Boundary particles its walls and flow sides will add (to a layer).
    pub boundary: usize,
    /// Pair-list slots a particle: the longest expected neighbour list with
    /// the lists' margin.
    pub stride: usize,
    /// Bytes of the simulation's per-particle buffers: the particle
    /// columns, the state saved in a step, the rates, the cell and pair
    /// lists, the scheme's and the integrator's scratch.
    pub bytes: u64,
}

impl MemoryEstimate {
    /// Gas and boundary particles.
    pub fn particles(&self) -> usize {
        self.gas + self.boundary
    }
}

/// `[initial]`: gas particles from a CSV file with the columns of our
/// snapshots (the rules of [`crate::io::read_particles`]).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// The CSV file; a relative path is relative to the scene file's folder.
    pub file: std::path::PathBuf,
}

/// `[relax]`: before t = 0 the regions' lattices are relaxed, by damped
/// steps of the scheme ([`Sim::relax`]), towards an arrangement whose
/// summed density is the regions' (or, for `kind = "kelvin_helmholtz"`,
/// McNally et al.'s smoothed profile, [`KelvinHelmholtz::density`]); each
/// particle then takes the density, pressure and velocity of the region
/// where it ended. Every side must be periodic or a wall, and the gas all
/// the regions' (no `[disk]`, no `[initial]` file).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RelaxSpec {
    /// Damped steps (at least 1).
    pub iterations: usize,
}

/// A named set-up applied to the gas of the regions (and of `initial.file`)
/// once it is laid out.
/// `centre` is optional (default the origin).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProblemSpec {
    /// Sedov–Taylor blast: `energy` added as internal energy, the same per
    /// unit mass, to the gas within `radius` of the centre.
    Sedov {
        energy: f64,
        radius: f64,
        #[serde(default)]
        centre: Option<Vec<f64>>,
    },
    /// Noh's implosion: all the gas moves at `speed` towards the centre
    /// (replacing the regions' velocities).
    Noh {
        speed: f64,
        #[serde(default)]
        centre: Option<Vec<f64>>,
    },
    /// The Gresho–Chan vortex ([`GreshoVortex`]) about the centre (2D, or a
    /// column along z in 3D): the gas, of one density, rotates at
    /// `peak_velocity` (default 1) × the standard profile, with the pressure
    /// `central_pressure` (default 5) + ρ v0² × the standard rise.
    Gresho {
        #[serde(default)]
        centre: Option<Vec<f64>>,
        #[serde(default = "one")]
        peak_velocity: f64,
        #[serde(default = "five")]
        central_pressure: f64,
    },
    /// McNally et al.'s Kelvin–Helmholtz shear layers (2D; see
    /// [`KelvinHelmholtz`]): the regions give the dense stripe (the middle
    /// half in y) and the light layers; the set-up sets the velocities.
    KelvinHelmholtz {
        /// Δv (default 1): the layers at +Δv/2, the stripe at −Δv/2.
        #[serde(default = "one")]
        shear_velocity: f64,
        /// δ (default 0.025).
        #[serde(default = "mcnally_smoothing")]
        smoothing: f64,
        /// A of v_y = A sin(k x) (default 0.01).
        #[serde(default = "mcnally_amplitude")]
        amplitude: f64,
        /// n: k = 2π n / L_x (default 2).
        #[serde(default = "mcnally_mode")]
        mode: u32,
    },
    /// The square test (2D; see [`Square`]): the regions give the dense
    /// square (the middle half of the box in x and y) and the gas around
    /// it, at one pressure; all the gas moves at `velocity` (default at
    /// rest).
    Square {
        #[serde(default)]
        velocity: Option<Vec<f64>>,
    },
}

fn one() -> f64 {
    1.0
}
fn five() -> f64 {
    5.0
}
fn mcnally_smoothing() -> f64 {
    0.025
}
fn mcnally_amplitude() -> f64 {
    0.01
}
fn mcnally_mode() -> u32 {
    2
}

/// A fixed mass distribution whose pull acts on the gas, in scene units.
/// `centre` is optional (default the origin).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PotentialSpec {
    /// The seed's halo, ρ(ξ) = ρ_h0 / (1 + ξ²/a²)^k (eq. 27).
    QuasiIsothermalHalo {
        gravitational_constant: f64,
        /// ρ_h0.
        central_density: f64,
        /// a.
        core_radius: f64,
        /// k.
        exponent: f64,
        #[serde(default)]
        centre: Option<Vec<f64>>,
    },
    /// G M r / (r² + ε²)^(3/2); ε = `softening`, default 0.
    PointMass {
        gravitational_constant: f64,
        mass: f64,
        #[serde(default)]
        softening: f64,
        #[serde(default)]
        centre: Option<Vec<f64>>,
    },
    /// A Plummer sphere of mass `mass` and scale `scale_radius`.
    Plummer {
        gravitational_constant: f64,
        mass: f64,
        scale_radius: f64,
        #[serde(default)]
        centre: Option<Vec<f64>>,
    },
}

/// Which exact solution errors are measured against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// Two regions meeting at x = x0 make a Riemann problem along x.
    Riemann,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GasSpec {
    pub gamma: f64,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AxisBoundary {
    pub low: BoundaryKind,
    pub high: BoundaryKind,
    /// The state fed in by `recycle` and `inflow` sides.
    #[serde(default)]
    pub inflow: Option<InflowSpec>,
    /// The force of `monaghan_wall` sides (defaults derived from the gas).
    #[serde(default)]
    pub repulsion: Option<Repulsion>,
}

/// An analytic boundary state.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InflowSpec {
    pub density: f64,
    pub pressure: f64,
    pub velocity: Vec<f64>,
}

/// A box filled with a regular lattice of equal-mass gas particles.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    #[serde(default)]
    pub spacing: Option<f64>,
    #[serde(default)]
    pub particles: Option<u64>,
    pub density: f64,
    pub pressure: f64,
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// How the particles are arranged (default `cubic`).
    #[serde(default)]
    pub lattice: LatticeKind,
    /// Each particle displaced from its site by a uniform random offset of
    /// up to ± `jitter` × the lattice spacing along each axis, the same for
    /// every run (default 0; at most 0.25, so that every particle stays
    /// inside its region).
    #[serde(default)]
    pub jitter: f64,
}

impl RegionSpec {
    /// The region's velocity in D dimensions (zero where it gives none).
    fn velocity_vector<const D: usize>(&self) -> Vector<D> {
        Vector::<D>::from_fn(|a, _| self.velocity.as_ref().map_or(0.0, |v| v[a]))
    }
}

/// The arrangement of a region's particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LatticeKind {
    /// Sites on the axes' grid (a square lattice in 2D, simple cubic in 3D).
    #[default]
    Cubic,
    /// 2D only: close-packed rows along x, every other row shifted by half
    /// a site, rows √3/2 of the site distance apart, so that each particle
    /// has six nearest neighbours at one distance. The area per particle is
    /// spacing² as on the square lattice (the same mass for a density); the
    /// number of rows is even, so the pattern repeats across a periodic y.
    Hexagonal,
}

/// A region turned into lattice parameters.
#[derive(Clone, Debug)]
struct Lattice {
    counts: Vec<usize>,
    /// The sites' distance along each axis (for `Hexagonal`, along x the
    /// distance within a row, along y between rows).
    spacing: Vec<f64>,
    kind: LatticeKind,
}

impl Lattice {
    fn len(&self) -> usize {
        self.counts.iter().product()
    }

    /// The site of particle `idx` (row-major, x fastest) in a region
    /// starting at `lo`.
    fn site<const D: usize>(&self, lo: &[f64], idx: usize) -> Vector<D> {
        let mut rem = idx;
        let mut cell = [0usize; D];
        for (a, c) in cell.iter_mut().enumerate() {
            *c = rem % self.counts[a];
            rem /= self.counts[a];
        }
        Vector::<D>::from_fn(|a, _| {
            let shift = match self.kind {
                // Rows alternate between a quarter and three quarters of a
                // site, symmetric within the region.
                LatticeKind::Hexagonal if a == 0 => 0.25 + 0.5 * (cell[1] % 2) as f64,
                _ => 0.5,
            };
            lo[a] + (cell[a] as f64 + shift) * self.spacing[a]
        })
    }
}

/// A uniform number in [−1, 1) from `key` (SplitMix64's finaliser): the
/// same for every run and platform.
fn unit_hash(key: u64) -> f64 {
    let mut z = key.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

impl Scene {
    /// Parse and validate a scene.
    pub fn from_toml(text: &str) -> Result<Scene> {
        let scene = Scene::parse(text)?;
        scene.validate()?;
        Ok(scene)
    }

    /// Parse a scene, unvalidated; a TOML error names the key.
    fn parse(text: &str) -> Result<Scene> {
        toml::from_str(text).map_err(|e| {
            let message = e.message().to_string();
            let key = toml_error_key(text, e.span(), &message);
            let at = e.span().map_or(0, |s| s.start.min(text.len()));
            let line = text[..at].matches('\n').count() + 1;
            let column = at - text[..at].rfind('\n').map_or(0, |p| p + 1) + 1;
            Error::scene(key, format!("{message} (line {line}, column {column})"))
        })
    }

    /// Read and parse a scene file (a relative `initial.file` is resolved
    /// against its folder).
    pub fn from_file(path: &std::path::Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
        let dir = path.parent().unwrap_or(std::path::Path::new(""));
        Scene::from_toml_in(&text, dir)
    }

    /// Parse and validate a scene whose relative `initial.file` is in `dir`.
    pub fn from_toml_in(text: &str, dir: &std::path::Path) -> Result<Scene> {
        let mut scene = Scene::parse(text)?;
        scene.base_dir = Some(dir.to_path_buf());
        scene.validate()?;
        Ok(scene)
    }

    pub fn validate(&self) -> Result<()> {
        let d = self.dimension;
        if !(1..=3).contains(&d) {
            return Err(Error::scene(
                "dimension",
                format!("must be 1, 2 or 3, got {d}"),
            ));
        }
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(Error::scene("t_end", "must be a positive number"));
        }
        let mut prev = 0.0;
        for (k, &t) in self.output_times.iter().enumerate() {
            if !(t.is_finite() && t > prev && t <= self.t_end) {
                return Err(Error::scene(
                    format!("output_times[{k}]"),
                    "must increase, be > 0 and <= t_end",
                ));
            }
            prev = t;
        }
        self.gas()?;
        check_len("domain.lo", &self.domain.lo, d)?;
        check_len("domain.hi", &self.domain.hi, d)?;
        match d {
            1 => self.domain::<1>().map(drop)?,
            2 => self.domain::<2>().map(drop)?,
            _ => self.domain::<3>().map(drop)?,
        }
        self.scheme
            .validate()
            .map_err(|e| e.prefixed("scheme").in_scene())?;
        for key in self.boundary.keys() {
            match AXIS_NAMES[..d].iter().position(|n| n == key) {
                Some(_) => {}
                None => {
                    return Err(Error::scene(
                        format!("boundary.{key}"),
                        format!(
                            "not an axis of a {d}D scene (axes: {})",
                            AXIS_NAMES[..d].join(", ")
                        ),
                    ))
                }
            }
        }
        for name in &AXIS_NAMES[..d] {
            if !self.boundary.contains_key(*name) {
                return Err(Error::scene(
                    format!("boundary.{name}"),
                    "missing: say low and high kinds",
                ));
            }
        }
        self.boundaries::<3>()?
            .validate()
            .map_err(|e| e.prefixed("boundary").in_scene())?;
        if self.regions.is_empty() && self.disk.is_none() && self.initial.is_none() {
            return Err(Error::scene(
                "region",
                "no gas: give at least one [[region]], a [disk] or an [initial] file",
            ));
        }
        if let Some(relax) = &self.relax {
            self.check_relax(relax)?;
        }
        if self.initial.is_some() {
            self.initial_particles()?;
        }
        self.potential::<3>()?;
        if let Some(spec) = &self.disk {
            self.check_disk(spec)?;
        }
        if let Some(problem) = &self.problem {
            self.check_problem(problem)?;
        }
        for (k, r) in self.regions.iter().enumerate() {
            self.lattice(k, r)?;
            let key = |f: &str| format!("region[{k}].{f}");
            if !(r.density.is_finite() && r.density > 0.0) {
                return Err(Error::scene(
                    key("density"),
                    format!("must be positive, got {}", r.density),
                ));
            }
            if !(r.pressure.is_finite() && r.pressure > 0.0) {
                return Err(Error::scene(
                    key("pressure"),
                    format!("must be positive, got {}", r.pressure),
                ));
            }
            if let Some(v) = &r.velocity {
                check_len(&key("velocity"), v, d)?;
            }
            for a in 0..d {
                let tol = 1e-12 * (self.domain.hi[a] - self.domain.lo[a]);
                if r.lo[a] < self.domain.lo[a] - tol || r.hi[a] > self.domain.hi[a] + tol {
                    return Err(Error::scene(
                        key("lo/hi"),
                        "region extends outside the domain",
                    ));
                }
            }
            for (k2, r2) in self.regions[..k].iter().enumerate() {
                if (0..d).all(|a| r.lo[a] < r2.hi[a] && r2.lo[a] < r.hi[a]) {
                    return Err(Error::scene(key("lo/hi"), format!("overlaps region[{k2}]")));
                }
            }
        }
        if self.reference.is_some() {
            self.riemann_problem()?;
        }
        if let Some([lo, hi]) = self.l1_window {
            if self.reference.is_none() {
                return Err(Error::scene("l1_window", "needs reference = \"riemann\""));
            }
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::scene(
                    "l1_window",
                    format!("need finite lo < hi, got [{lo}, {hi}]"),
                ));
            }
        }
        Ok(())
    }

    /// The gas (the key `gas.gamma` named if γ is unusable).
    pub fn gas(&self) -> Result<IdealGas> {
        IdealGas::new(self.gas.gamma).map_err(|e| e.at_key("gas.gamma"))
    }

    /// The box in dimension D (the key `domain` named if it is unusable;
    /// the lengths of `lo` and `hi` are checked by `validate`).
    fn domain<const D: usize>(&self) -> Result<Domain<D>> {
        Domain::from_slices(&self.domain.lo, &self.domain.hi).map_err(|e| e.at_key("domain"))
    }

    /// Boundaries, for dimension D (axes beyond the scene's are free).
    fn boundaries<const D: usize>(&self) -> Result<Boundaries<D>> {
        let mut b = Boundaries::<D>::default();
        for (a, name) in AXIS_NAMES[..self.dimension.min(D)].iter().enumerate() {
            if let Some(ab) = self.boundary.get(*name) {
                b.low[a] = ab.low;
                b.high[a] = ab.high;
                if let Some(r) = ab.repulsion {
                    if ab.low != BoundaryKind::MonaghanWall && ab.high != BoundaryKind::MonaghanWall
                    {
                        return Err(Error::scene(
                            format!("boundary.{name}.repulsion"),
                            "repulsion is only used by monaghan_wall sides",
                        ));
                    }
                    b.repulsion[a] = r;
                }
                if let Some(s) = &ab.inflow {
                    check_len(
                        &format!("boundary.{name}.inflow.velocity"),
                        &s.velocity,
                        self.dimension,
                    )?;
                    b.inflow[a] = Some(InflowState {
                        density: s.density,
                        pressure: s.pressure,
                        velocity: Vector::<D>::from_fn(|k, _| {
                            s.velocity.get(k).copied().unwrap_or(0.0)
                        }),
                    });
                }
            }
        }
        Ok(b)
    }

    fn lattice(&self, k: usize, r: &RegionSpec) -> Result<Lattice> {
        let d = self.dimension;
        let key = |f: &str| format!("region[{k}].{f}");
        check_len(&key("lo"), &r.lo, d)?;
        check_len(&key("hi"), &r.hi, d)?;
        let mut volume = 1.0;
        for a in 0..d {
            if !(r.lo[a].is_finite() && r.hi[a].is_finite() && r.hi[a] > r.lo[a]) {
                return Err(Error::scene(
                    key("hi"),
                    format!(
                        "empty region: axis {} has [{}, {}]",
                        AXIS_NAMES[a], r.lo[a], r.hi[a]
                    ),
                ));
            }
            volume *= r.hi[a] - r.lo[a];
        }
        let spacing = match (r.spacing, r.particles) {
            (Some(_), Some(_)) => {
                return Err(Error::scene(
                    key("spacing"),
                    "give spacing or particles, not both",
                ))
            }
            (None, None) => {
                return Err(Error::scene(
                    key("spacing"),
                    "missing: give spacing or particles",
                ))
            }
            (Some(s), None) => {
                if !(s.is_finite() && s > 0.0) {
                    return Err(Error::scene(
                        key("spacing"),
                        format!("must be positive, got {s}"),
                    ));
                }
                s
            }
            (None, Some(n)) => {
                if n == 0 {
                    return Err(Error::scene(key("particles"), "empty region: 0 particles"));
                }
                (volume / n as f64).powf(1.0 / d as f64)
            }
        };
        if r.lattice == LatticeKind::Hexagonal && d != 2 {
            return Err(Error::scene(
                key("lattice"),
                format!("\"hexagonal\" needs dimension 2, the scene is {d}D"),
            ));
        }
        if !(r.jitter.is_finite() && (0.0..=0.25).contains(&r.jitter)) {
            return Err(Error::scene(
                key("jitter"),
                format!("must be in [0, 0.25], got {}", r.jitter),
            ));
        }
        // The sites' distance along each axis before it is fitted to the
        // region: for the hexagonal lattice, the site distance a with
        // a² √3/2 = spacing² along a row, and a √3/2 between rows.
        let step = |a: usize| match r.lattice {
            LatticeKind::Cubic => spacing,
            LatticeKind::Hexagonal => {
                let site = spacing * (2.0 / 3f64.sqrt()).sqrt();
                if a == 0 {
                    site
                } else {
                    site * 3f64.sqrt() / 2.0
                }
            }
        };
        let mut counts = Vec::with_capacity(d);
        let mut spacings = Vec::with_capacity(d);
        for a in 0..d {
            let len = r.hi[a] - r.lo[a];
            let mut n = (len / step(a)).round().max(1.0);
            if r.lattice == LatticeKind::Hexagonal && a == 1 {
                n = (2.0 * (len / (2.0 * step(a))).round()).max(2.0);
            }
            if n > 1e9 {
                return Err(Error::scene(key("spacing"), "too many particles"));
            }
            counts.push(n as usize);
            spacings.push(len / n);
        }
        let lattice = Lattice {
            counts,
            spacing: spacings,
            kind: r.lattice,
        };
        if lattice.len() > 500_000_000 {
            return Err(Error::scene(key("spacing"), "too many particles"));
        }
        Ok(lattice)
    }

    /// The path of `initial.file`, resolved against [`Scene::base_dir`].
    pub fn initial_path(&self) -> Option<std::path::PathBuf> {
        let spec = self.initial.as_ref()?;
        Some(match &self.base_dir {
            Some(dir) if spec.file.is_relative() => dir.join(&spec.file),
            _ => spec.file.clone(),
        })
    }

    /// The particles of `initial.file` (none without one), read and checked:
    /// every bad value named by row and column, every particle inside the
    /// domain (errors under the key `initial.file`). The file is read at
    /// every call.
    pub fn initial_particles(&self) -> Result<Option<ParticleTable>> {
        let Some(path) = self.initial_path() else {
            return Ok(None);
        };
        let d = self.dimension;
        let hdf5 = path.extension().is_some_and(|e| e == "hdf5" || e == "h5");
        let table = if hdf5 {
            io::read_hdf5_particles(&path, d, &self.gas()?)
        } else {
            io::read_particles_file(&path, d, &self.gas()?)
        };
        let table = table.map_err(|e| match e {
            Error::InvalidArgument { reason, .. } | Error::Io(reason) => {
                Error::scene("initial.file", reason)
            }
            e => e,
        })?;
        if table.is_empty() {
            return Err(Error::scene(
                "initial.file",
                format!("{}: no particles", path.display()),
            ));
        }
        for k in 0..table.len() {
            for a in 0..d {
                let (lo, hi) = (self.domain.lo[a], self.domain.hi[a]);
                let x = table.position[k * d + a];
                let tol = 1e-12 * (hi - lo);
                if x < lo - tol || x > hi + tol {
                    return Err(Error::scene(
                        "initial.file",
                        format!(
                            "{}: row {}, column {}: {x} is outside the domain [{lo}, {hi}]",
                            path.display(),
                            k + 1,
                            AXIS_NAMES[a]
                        ),
                    ));
                }
            }
        }
        Ok(Some(table))
    }

    /// Number of gas particles the scene creates (for a disk, the number
    /// it asks for: its rings give within a ring of that).
    pub fn gas_particle_count(&self) -> usize {
        let disk = self.disk.as_ref().map_or(0, |d| d.particles as usize)
            + self
                .initial_particles()
                .ok()
                .flatten()
                .map_or(0, |t| t.len());
        self.regions
            .iter()
            .enumerate()
            .filter_map(|(k, r)| self.lattice(k, r).ok())
            .map(|l| l.len())
            .sum::<usize>()
            + disk
    }

    /// Rescale every region's lattice so that the scene has about `n` gas particles.
    pub fn set_particle_count(&mut self, n: usize) -> Result<()> {
        if n == 0 {
            return Err(Error::arg("particles", "must be at least 1"));
        }
        if self.initial.is_some() {
            return Err(Error::arg(
                "particles",
                "the particles of initial.file cannot be rescaled",
            ));
        }
        let current = self.gas_particle_count() as f64;
        let factor = (current / n as f64).powf(1.0 / self.dimension as f64);
        let spacings: Vec<f64> = self
            .regions
            .iter()
            .enumerate()
            .map(|(k, r)| self.lattice(k, r).map(|l| geometric_mean(&l.spacing)))
            .collect::<Result<_>>()?;
        for (r, s) in self.regions.iter_mut().zip(spacings) {
            r.particles = None;
            r.spacing = Some(s * factor);
        }
        if let Some(d) = &mut self.disk {
            d.particles = ((d.particles as f64 * n as f64 / current).round() as u64).max(2);
        }
        self.validate()
    }

    /// Override `[scheme]` keys with TOML lines (`energy = "asymmetric"`,
    /// dotted keys for the tables: `viscosity.alpha = 0.5`), as `sphgas
    /// suite --scheme` does. Errors name the key under `scheme`.
    pub fn override_scheme(&mut self, lines: &str) -> Result<()> {
        self.scheme = override_scheme(&self.scheme, lines)?;
        Ok(())
    }

    /// Stop at `t_end` instead; output times after it are dropped.
    pub fn set_t_end(&mut self, t_end: f64) -> Result<()> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(Error::arg(
                "t_end",
                format!("must be a positive number, got {t_end}"),
            ));
        }
        self.t_end = t_end;
        self.output_times.retain(|&t| t < t_end);
        Ok(())
    }

    /// The exact Riemann problem of a `reference = "riemann"` scene: the two
    /// regions, ordered along x, meeting at x0.
    pub fn riemann_problem(&self) -> Result<Option<RiemannProblem>> {
        if self.reference != Some(Reference::Riemann) {
            return Ok(None);
        }
        if self.regions.len() != 2 {
            return Err(Error::scene(
                "reference",
                "a Riemann reference needs exactly two regions",
            ));
        }
        let (mut l, mut r) = (&self.regions[0], &self.regions[1]);
        if l.lo[0] > r.lo[0] {
            std::mem::swap(&mut l, &mut r);
        }
        if (l.hi[0] - r.lo[0]).abs() > 1e-12 {
            return Err(Error::scene(
                "reference",
                "the two regions must meet at one x",
            ));
        }
        let vx = |s: &RegionSpec| s.velocity.as_ref().map_or(0.0, |v| v[0]);
        let state = |s: &RegionSpec| State {
            density: s.density,
            velocity: vx(s),
            pressure: s.pressure,
        };
        Ok(Some(RiemannProblem::new(
            state(l),
            state(r),
            self.gas.gamma,
            l.hi[0],
        )))
    }

    /// The reference of a `reference = "riemann"` scene: the exact solution
    /// of its Riemann problem and the window of its L1 errors.
    pub fn riemann(&self) -> Result<Option<RiemannReference>> {
        let Some(problem) = self.riemann_problem()? else {
            return Ok(None);
        };
        let solution = problem
            .solve()
            .map_err(|e| Error::scene("reference", e.to_string()))?;
        let window = match self.l1_window {
            Some([lo, hi]) => (lo, hi),
            None => RiemannReference::default_window(self.domain.lo[0], self.domain.hi[0]),
        };
        Ok(Some(RiemannReference { solution, window }))
    }

    /// The exact solution of a `[problem]` blast or implosion, about its
    /// centre, in gas of the first region's density (the set-ups assume
    /// uniform gas); None for other scenes.
    pub fn radial_reference(&self) -> Result<Option<RadialReference>> {
        let (Some(problem), Some(region)) = (&self.problem, self.regions.first()) else {
            return Ok(None);
        };
        let gamma = self.gas.gamma;
        let (solution, centre) = match problem {
            ProblemSpec::Sedov { energy, centre, .. } => (
                RadialSolution::Sedov {
                    exact: SedovTaylor::new(gamma, self.dimension)
                        .map_err(|e| e.under("problem"))?,
                    energy: *energy,
                    density: region.density,
                },
                centre,
            ),
            ProblemSpec::Noh { speed, centre } => (
                RadialSolution::Noh(
                    Noh::new(gamma, self.dimension, region.density, *speed)
                        .map_err(|e| e.under("problem"))?,
                ),
                centre,
            ),
            _ => return Ok(None),
        };
        Ok(Some(RadialReference {
            solution,
            centre: centre.clone().unwrap_or_else(|| vec![0.0; self.dimension]),
        }))
    }

    /// Build the simulation the scene describes.
    pub fn build(&self) -> Result<Box<dyn Simulation>> {
        Ok(match self.dimension {
            1 => Box::new(self.build_sim::<1>()?),
            2 => Box::new(self.build_sim::<2>()?),
            3 => Box::new(self.build_sim::<3>()?),
            d => {
                return Err(Error::scene(
                    "dimension",
                    format!("must be 1, 2 or 3, got {d}"),
                ))
            }
        })
    }

    /// The simulation saved in a checkpoint written from this scene,
    /// with the scene's external potential attached again (a checkpoint
    /// does not hold it): see [`Sim::from_checkpoint`]. Returns the
    /// simulation and the host text saved with it.
    pub fn resume(&self, file: &CheckpointFile) -> Result<(Box<dyn Simulation>, String)> {
        fn resume_in<const D: usize>(
            scene: &Scene,
            file: &CheckpointFile,
        ) -> Result<(Box<dyn Simulation>, String)> {
            let external = scene
                .potential::<D>()?
                .map(|p| Box::new(p) as Box<dyn ExternalAcceleration<D>>);
            let resumed = Sim::<D>::from_checkpoint(file, external)?;
            Ok((Box::new(resumed.sim), resumed.host))
        }
        if file.dimension != self.dimension {
            return Err(Error::checkpoint(
                "checkpoint",
                format!(
                    "it holds a {}D simulation, the scene is {}D",
                    file.dimension, self.dimension
                ),
            ));
        }
        match self.dimension {
            1 => resume_in::<1>(self, file),
            2 => resume_in::<2>(self, file),
            _ => resume_in::<3>(self, file),
        }
    }

    /// What the simulation of the scene will take in memory, before it is
    /// built: the particles it creates (gas, and the boundary particles its
    /// walls and flow sides add, to a layer), the pair lists' slots a
    /// particle for its lattices, and the bytes of every buffer the
    /// simulation keeps per particle (see [`Sim::memory_for`]).
    pub fn memory_estimate(&self) -> Result<MemoryEstimate> {
        fn in_dimension<const D: usize>(scene: &Scene) -> Result<MemoryEstimate> {
            scene.validate()?;
            let mut sim = Sim::<D>::with_threads(
                scene.gas()?,
                scene.domain::<D>()?,
                scene.boundaries::<D>()?,
                scene.scheme,
                1,
            )
            .map_err(Error::in_scene)?;
            scene.estimate_with(&mut sim)
        }
        match self.dimension {
            1 => in_dimension::<1>(self),
            2 => in_dimension::<2>(self),
            3 => in_dimension::<3>(self),
            d => Err(Error::scene(
                "dimension",
                format!("must be 1, 2 or 3, got {d}"),
            )),
        }
    }

    /// [`Scene::memory_estimate`] with the scene's (empty) simulation.
    fn estimate_with<const D: usize>(&self, sim: &mut Sim<D>) -> Result<MemoryEstimate> {
        let gas = self.gas_particle_count();
        let boundaries = self.boundaries::<D>()?;
        // Per region: its lattice, particle mass and h.
        let mut lattices = Vec::with_capacity(self.regions.len());
        for (k, r) in self.regions.iter().enumerate() {
            let lat = self.lattice(k, r)?;
            let mass = r.density * lat.spacing.iter().product::<f64>();
            let h = sim.smoothing_length_for(mass, r.density);
            lattices.push((r, lat, mass, h));
        }
        let h_max = lattices.iter().map(|l| l.3).fold(0.0, f64::max);
        let mut stride = 0;
        let mut boundary = 0.0;
        for (r, lat, mass, _) in &lattices {
            let spacing = geometric_mean(&lat.spacing);
            stride = stride.max(sim.expected_stride(*mass, r.density, spacing, r.jitter));
            for a in 0..D {
                // The particles of one layer across axis a.
                let layer = (lat.len() / lat.counts[a]) as f64;
                for side in [Side::Low, Side::High] {
                    let (plane, edge) = match side {
                        Side::Low => (self.domain.lo[a], r.lo[a]),
                        Side::High => (self.domain.hi[a], r.hi[a]),
                    };
                    if (plane - edge).abs() <= lat.spacing[a] {
                        let kind = boundaries.get(a, side);
                        boundary += sim.expected_boundary_rows(kind, layer, lat.spacing[a], h_max);
                    }
                }
            }
        }
        let lattice_gas: usize = lattices.iter().map(|l| l.1.len()).sum();
        if gas > lattice_gas {
            // Gas off a lattice (a disk, a file): spread over the domain.
            let volume: f64 = (0..D)
                .map(|a| self.domain.hi[a] - self.domain.lo[a])
                .product();
            let spacing = (volume / (gas - lattice_gas) as f64).powf(1.0 / D as f64);
            let mass = spacing.powi(D as i32);
            stride = stride.max(sim.expected_stride(mass, 1.0, spacing, 0.0));
        }
        let boundary = boundary.round() as usize;
        let bytes = sim.memory_for(gas + boundary, stride);
        Ok(MemoryEstimate {
            gas,
            boundary,
            stride,
            bytes,
        })
    }

    /// Build the simulation in a dimension known at compile time. The
    /// memory of its particles ([`Scene::memory_estimate`]) is taken before
    /// any is made: if it is not there, [`Error::OutOfMemory`] with the
    /// estimate.
    pub fn build_sim<const D: usize>(&self) -> Result<Sim<D>> {
        Ok(self.assemble::<D>(None)?.0)
    }

    /// The part of [`Scene::build_sim`]'s simulation that rank `rank` of
    /// `ranks` holds in a distributed run, and the regions it is part of
    /// (without particles, [`Decomposition::into_regions`]): the whole gas
    /// is split by orthogonal recursive bisection of its count
    /// ([`Decomposition::bisect`], over the domain), and only the gas in
    /// the rank's region ([`Decomposition::locate`]) becomes rows, with the
    /// ids it has in the whole simulation — and, as copies that the first
    /// exchange drops ([`crate::partition::OWNED`] 0), the gas beside the
    /// sides that make boundary particles, so that every part makes the
    /// whole simulation's boundary particles, ids included, when it is
    /// prepared. Memory for the rows is reserved for this part only, so
    /// the whole scene need not fit one process as rows: what every rank
    /// still holds whole, for the length of this call, is the initial gas
    /// as 2D + 3 values a particle (position, velocity, mass, density,
    /// energy) and the bisection's positions, ones and order (D + 1 values
    /// and two 4-byte indices a particle). The union of the parts' own gas
    /// is the whole simulation's gas, bit for bit.
    pub fn build_part<const D: usize>(
        &self,
        rank: usize,
        ranks: usize,
    ) -> Result<(Sim<D>, Decomposition<D>)> {
        if rank >= ranks {
            return Err(Error::arg(
                "rank",
                format!("rank {rank} of {ranks}: must be below the rank count"),
            ));
        }
        let (sim, split) = self.assemble::<D>(Some((rank, ranks)))?;
        Ok((sim, split.expect("a part build bisects")))
    }

    /// [`Scene::build_sim`], or with `part` = (rank, ranks) [`Scene::build_part`].
    fn assemble<const D: usize>(
        &self,
        part: Option<(usize, usize)>,
    ) -> Result<(Sim<D>, Option<Decomposition<D>>)> {
        if self.dimension != D {
            return Err(Error::scene(
                "dimension",
                format!("scene is {}D, asked for {D}D", self.dimension),
            ));
        }
        self.validate()?;
        let eos = self.gas()?;
        let mut sim = Sim::<D>::new(
            eos,
            self.domain::<D>()?,
            self.boundaries::<D>()?,
            self.scheme,
        )
        .map_err(Error::in_scene)?;
        let estimate = self.estimate_with(&mut sim)?;
        if part.is_none() {
            sim.reserve_rows(estimate.particles(), estimate.stride)?;
        }
        let mut gas: Vec<Seed<D>> = Vec::new();
        let seeds = estimate.gas;
        crate::memory::grow(&mut gas, seeds).map_err(|_| {
            let size = std::mem::size_of::<Seed<D>>() as u64;
            Error::out_of_memory(
                "the scene's gas particles",
                seeds as u64 * size,
                seeds as u64,
            )
        })?;
        for (k, r) in self.regions.iter().enumerate() {
            let lat = self.lattice(k, r)?;
            let cell_volume: f64 = lat.spacing.iter().product();
            let mass = r.density * cell_volume;
            let e = eos.internal_energy(r.density, r.pressure);
            let v = r.velocity_vector::<D>();
            for idx in 0..lat.len() {
                let mut x = lat.site::<D>(&r.lo, idx);
                if r.jitter > 0.0 {
                    for a in 0..D {
                        let key = (((k as u64) << 40) ^ ((idx as u64) << 2)) | a as u64;
                        x[a] += r.jitter * lat.spacing[a] * unit_hash(key);
                    }
                }
                gas.push(Seed {
                    position: x,
                    velocity: v,
                    mass,
                    density: r.density,
                    internal_energy: e,
                });
            }
        }
        if let Some(spec) = self.relax {
            self.relax_regions(&mut gas, &eos, spec.iterations)?;
        }
        if let Some(table) = self.initial_particles()? {
            for k in 0..table.len() {
                let column = |c: &[f64]| Vector::<D>::from_fn(|a, _| c[k * D + a]);
                gas.push(Seed {
                    position: column(&table.position),
                    velocity: column(&table.velocity),
                    mass: table.mass[k],
                    density: table.density[k],
                    internal_energy: table.internal_energy[k],
                });
            }
        }
        match &self.problem {
            Some(ProblemSpec::Sedov {
                energy,
                radius,
                centre,
            }) => blast::deposit(
                &mut gas,
                *energy,
                *radius,
                point_or_origin(centre.as_deref()),
            )
            .map_err(|e| e.under("problem"))?,
            Some(ProblemSpec::Noh { speed, centre }) => {
                blast::implode(&mut gas, *speed, point_or_origin(centre.as_deref()))
            }
            Some(ProblemSpec::Gresho { .. }) => {
                if let Some(vortex) = self.gresho()? {
                    vortex.spin(&mut gas, &eos);
                }
            }
            Some(ProblemSpec::KelvinHelmholtz { .. }) => {
                if let Some(kh) = self.kelvin_helmholtz()? {
                    kh.seed(&mut gas);
                }
            }
            Some(ProblemSpec::Square { .. }) => {
                if let Some(square) = self.square()? {
                    square.advect(&mut gas);
                }
            }
            None => {}
        }
        let potential = self.potential::<D>()?;
        if let Some(spec) = &self.disk {
            let disk = spec.disk("disk", self.gas.gamma, D)?;
            let pull = |x: &Vector<D>| potential.as_ref().map_or(Vector::<D>::zeros(), |p| p.at(x));
            let made = disk.particles::<D>(
                spec.particles as usize,
                spec.centre::<D>(),
                self.gas.gamma,
                pull,
            )?;
            gas.extend(made.into_iter().map(|q| Seed {
                position: q.position,
                velocity: q.velocity,
                mass: q.mass,
                density: q.density,
                internal_energy: q.internal_energy,
            }));
        }
        let split = match part {
            None => {
                for s in gas {
                    sim.add_gas(s.position, s.velocity, s.mass, s.density, s.internal_energy)?;
                }
                None
            }
            Some((rank, ranks)) => Some(self.add_part(&mut sim, gas, rank, ranks, &estimate)?),
        };
        if let Some(p) = potential {
            sim.set_external_acceleration(Some(Box::new(p)));
        }
        Ok((sim, split))
    }

    /// Rank `rank`'s gas of `gas`, the whole initial gas, into `sim`: the
    /// gas is bisected by count over the domain into `ranks` regions, and
    /// the rank makes the rows of `crate::sim::Share` (its own region's
    /// gas, and as copies the gas beside the sides that make boundary
    /// particles); every other particle only takes its id. Returns the
    /// bisection.
    fn add_part<const D: usize>(
        &self,
        sim: &mut Sim<D>,
        gas: Vec<Seed<D>>,
        rank: usize,
        ranks: usize,
        estimate: &MemoryEstimate,
    ) -> Result<Decomposition<D>> {
        let n = gas.len();
        let mut position: Vec<Vector<D>> = Vec::new();
        let mut work: Vec<f64> = Vec::new();
        if crate::memory::grow(&mut position, n).is_err()
            || crate::memory::grow(&mut work, n).is_err()
        {
            let bytes = (n * (D + 1) * std::mem::size_of::<f64>()) as u64;
            return Err(Error::out_of_memory(
                "the bisection's positions",
                bytes,
                n as u64,
            ));
        }
        position.extend(gas.iter().map(|s| s.position));
        work.resize(n, 1.0);
        let domain = *sim.domain();
        let bounds = RankBox {
            lo: domain.lo,
            hi: domain.hi,
        };
        let split = Decomposition::bisect(&position, &work, &bounds, ranks)?.into_regions();
        drop((position, work));
        let mut whole = WholeGas::default();
        for s in &gas {
            let (m, rho) = (s.mass, s.density);
            sim.fold_whole_gas(&mut whole, m, rho, &s.velocity, s.internal_energy);
        }
        let share = crate::sim::Share::new(sim, &split, rank, &whole);
        let row = |x: &Vector<D>| share.row(x);
        let rows = gas.iter().filter(|s| row(&s.position).is_some()).count();
        sim.reserve_rows(rows + estimate.boundary, estimate.stride)?;
        sim.set_whole_gas(whole);
        for s in gas {
            let (x, v, m, rho, e) = (s.position, s.velocity, s.mass, s.density, s.internal_energy);
            match row(&x) {
                Some(true) => sim.add_gas(x, v, m, rho, e)?,
                Some(false) => sim.add_gas_copy(x, v, m, rho, e)?,
                None => sim.pass_over_gas(x, v, m, rho, e)?,
            };
        }
        Ok(split)
    }

    /// The scene's potential in dimension D (None: no potential).
    pub fn potential<const D: usize>(&self) -> Result<Option<Potential<D>>> {
        if self.potentials.is_empty() {
            return Ok(None);
        }
        let mut components = Vec::with_capacity(self.potentials.len());
        for (k, spec) in self.potentials.iter().enumerate() {
            let prefix = format!("potential[{k}]");
            let key = |f: &str| format!("{prefix}.{f}");
            let positive = |f: &str, v: f64| Error::positive(key(f), v);
            let centre = |c: &Option<Vec<f64>>| -> Result<Vector<D>> {
                if let Some(c) = c {
                    check_len(&key("centre"), c, self.dimension)?;
                }
                Ok(point_or_origin(c.as_deref()))
            };
            components.push(match spec {
                PotentialSpec::QuasiIsothermalHalo {
                    gravitational_constant,
                    central_density,
                    core_radius,
                    exponent,
                    centre: c,
                } => {
                    // The constructor checks its parameters; its errors name them.
                    let halo = QuasiIsothermalHalo::new(
                        *gravitational_constant,
                        *central_density,
                        *core_radius,
                        *exponent,
                        QuasiIsothermalHalo::table_radius(
                            &self.domain.lo,
                            &self.domain.hi,
                            *core_radius,
                        ),
                    )
                    .map_err(|e| e.under(&prefix))?;
                    PotentialComponent::Halo(CentralPull {
                        mass: halo,
                        centre: centre(c)?,
                    })
                }
                PotentialSpec::PointMass {
                    gravitational_constant,
                    mass,
                    softening,
                    centre: c,
                } => {
                    if !(softening.is_finite() && *softening >= 0.0) {
                        return Err(Error::scene(key("softening"), "must be >= 0"));
                    }
                    let gm = positive("gravitational_constant", *gravitational_constant)?
                        * positive("mass", *mass)?;
                    PotentialComponent::PointMass(CentralPull {
                        mass: PointMass {
                            gm,
                            softening: *softening,
                        },
                        centre: centre(c)?,
                    })
                }
                PotentialSpec::Plummer {
                    gravitational_constant,
                    mass,
                    scale_radius,
                    centre: c,
                } => {
                    let gm = positive("gravitational_constant", *gravitational_constant)?
                        * positive("mass", *mass)?;
                    PotentialComponent::PointMass(CentralPull {
                        mass: plummer(gm, positive("scale_radius", *scale_radius)?),
                        centre: centre(c)?,
                    })
                }
            });
        }
        Ok(Some(Potential { components }))
    }

    /// The problem's own keys.
    fn check_problem(&self, problem: &ProblemSpec) -> Result<()> {
        if self.regions.is_empty() {
            return Err(Error::scene(
                "problem",
                "needs the gas of at least one [[region]]",
            ));
        }
        let centre = match problem {
            ProblemSpec::Sedov {
                energy,
                radius,
                centre,
            } => {
                Error::positive("problem.energy", *energy)?;
                Error::positive("problem.radius", *radius)?;
                centre
            }
            ProblemSpec::Noh { speed, centre } => {
                Error::positive("problem.speed", *speed)?;
                centre
            }
            ProblemSpec::Gresho { centre, .. } => {
                self.check_problem_dimension("gresho", &[2, 3])?;
                self.one_region_value("density", |r| r.density)?;
                self.gresho()?;
                centre
            }
            ProblemSpec::KelvinHelmholtz {
                shear_velocity,
                smoothing,
                amplitude,
                mode,
            } => {
                self.check_problem_dimension("kelvin_helmholtz", &[2])?;
                self.one_region_value("pressure", |r| r.pressure)?;
                Error::positive("problem.shear_velocity", *shear_velocity)?;
                Error::positive("problem.smoothing", *smoothing)?;
                if !(amplitude.is_finite() && *amplitude >= 0.0) {
                    return Err(Error::scene(
                        "problem.amplitude",
                        format!("must be >= 0, got {amplitude}"),
                    ));
                }
                if *mode == 0 {
                    return Err(Error::scene("problem.mode", "must be at least 1"));
                }
                &None
            }
            ProblemSpec::Square { velocity } => {
                self.check_problem_dimension("square", &[2])?;
                self.one_region_value("pressure", |r| r.pressure)?;
                if let Some(v) = velocity {
                    check_len("problem.velocity", v, self.dimension)?;
                }
                &None
            }
        };
        if let Some(c) = centre {
            check_len("problem.centre", c, self.dimension)?;
        }
        Ok(())
    }

    /// `problem.kind` refused for a dimension it is not made for.
    fn check_problem_dimension(&self, kind: &str, dimensions: &[usize]) -> Result<()> {
        if dimensions.contains(&self.dimension) {
            return Ok(());
        }
        let allowed: Vec<String> = dimensions.iter().map(|d| format!("{d}D")).collect();
        Err(Error::scene(
            "problem.kind",
            format!(
                "{kind} is a {} problem, the scene is {}D",
                allowed.join(" or "),
                self.dimension
            ),
        ))
    }

    /// The one value of a region key that every region must share (the
    /// problem's equilibrium needs it).
    fn one_region_value(&self, key: &str, value: impl Fn(&RegionSpec) -> f64) -> Result<f64> {
        let first = value(&self.regions[0]);
        for (k, r) in self.regions.iter().enumerate().skip(1) {
            if value(r) != first {
                return Err(Error::scene(
                    format!("region[{k}].{key}"),
                    format!(
                        "this problem needs one {key} for all the gas: {} here, {first} in region[0]",
                        value(r)
                    ),
                ));
            }
        }
        Ok(first)
    }

    /// The lower corner and the lengths of the domain's x–y plane.
    fn plane(&self) -> ([f64; 2], [f64; 2]) {
        let (lo, hi) = (&self.domain.lo, &self.domain.hi);
        ([lo[0], lo[1]], [hi[0] - lo[0], hi[1] - lo[1]])
    }

    /// The vortex of a `kind = "gresho"` scene (the regions' density; the
    /// keys checked and named).
    pub fn gresho(&self) -> Result<Option<GreshoReference>> {
        let Some(ProblemSpec::Gresho {
            centre,
            peak_velocity,
            central_pressure,
        }) = &self.problem
        else {
            return Ok(None);
        };
        let density = self.regions.first().map_or(1.0, |r| r.density);
        let vortex = GreshoVortex::new(*peak_velocity, *central_pressure, density)
            .map_err(|e| e.under("problem"))?;
        let c = centre.as_deref().unwrap_or(&[0.0, 0.0]);
        Ok(Some(GreshoReference {
            vortex,
            centre: [c[0], c.get(1).copied().unwrap_or(0.0)],
        }))
    }

    /// The flow of a `kind = "kelvin_helmholtz"` scene in its box.
    pub fn kelvin_helmholtz(&self) -> Result<Option<KelvinHelmholtz>> {
        let Some(ProblemSpec::KelvinHelmholtz {
            shear_velocity,
            smoothing,
            amplitude,
            mode,
        }) = &self.problem
        else {
            return Ok(None);
        };
        let (origin, [length, height]) = self.plane();
        Ok(Some(KelvinHelmholtz {
            origin,
            length,
            height,
            shear_velocity: *shear_velocity,
            smoothing: *smoothing,
            amplitude: *amplitude,
            mode: *mode,
        }))
    }

    /// The densities of a `kind = "kelvin_helmholtz"` scene's layers and
    /// stripe: those of the regions at the box's corner and centre.
    fn kelvin_helmholtz_densities(&self) -> [f64; 2] {
        let (origin, size) = self.plane();
        let mut corner = origin.to_vec();
        let mut centre = vec![origin[0] + 0.5 * size[0], origin[1] + 0.5 * size[1]];
        corner.resize(self.dimension, 0.0);
        centre.resize(self.dimension, 0.0);
        [
            self.region_at(&corner).density,
            self.region_at(&centre).density,
        ]
    }

    /// Linear theory's amplitude of a `kind = "kelvin_helmholtz"` scene's
    /// seeded mode at `times` ([`KelvinHelmholtz::linear_amplitudes`]):
    /// the layers' and the stripe's densities smoothed as the velocity is
    /// where the scene relaxes its start to that profile (`[relax]`), else
    /// jumping at the interfaces; the pressure of the first region.
    pub fn kelvin_helmholtz_linear(&self, times: &[f64]) -> Result<Option<Vec<f64>>> {
        let Some(kh) = self.kelvin_helmholtz()? else {
            return Ok(None);
        };
        let pressure = self.regions.first().map_or(0.0, |r| r.pressure);
        kh.linear_amplitudes(
            self.kelvin_helmholtz_densities(),
            self.relax.is_some(),
            pressure,
            self.gas.gamma,
            times,
        )
        .map(Some)
        .map_err(|e| e.under("problem"))
    }

    /// The shear layer whose sharp-interface growth rate a
    /// `kind = "kelvin_helmholtz"` scene is compared with: the least and
    /// the greatest density of its regions, its Δv and k.
    pub fn shear_layer(&self) -> Result<Option<ShearLayer>> {
        let Some(kh) = self.kelvin_helmholtz()? else {
            return Ok(None);
        };
        let densities = self.regions.iter().map(|r| r.density);
        let low = densities.clone().fold(f64::INFINITY, f64::min);
        let high = densities.fold(0.0, f64::max);
        ShearLayer::new([low, high], kh.shear_velocity, kh.wavenumber())
            .map(Some)
            .map_err(|e| e.under("problem"))
    }

    /// The square of a `kind = "square"` scene: the middle half of the box
    /// in x and y, its density that of the region holding the box's centre,
    /// the density outside that of the region holding the box's corner.
    pub fn square(&self) -> Result<Option<Square>> {
        let Some(ProblemSpec::Square { velocity }) = &self.problem else {
            return Ok(None);
        };
        let (origin, size) = self.plane();
        let at = |f: [f64; 2]| -> f64 {
            let p = [origin[0] + f[0] * size[0], origin[1] + f[1] * size[1]];
            self.regions
                .iter()
                .find(|r| (0..2).all(|a| r.lo[a] <= p[a] && p[a] <= r.hi[a]))
                .map_or(0.0, |r| r.density)
        };
        let v = velocity.as_deref().unwrap_or(&[0.0, 0.0]);
        Ok(Some(Square {
            lo: [origin[0] + 0.25 * size[0], origin[1] + 0.25 * size[1]],
            hi: [origin[0] + 0.75 * size[0], origin[1] + 0.75 * size[1]],
            box_lo: origin,
            box_hi: [origin[0] + size[0], origin[1] + size[1]],
            velocity: [v[0], v[1]],
            densities: [at([0.5, 0.5]), at([0.0, 0.0])],
        }))
    }

    /// `[relax]`'s own key and what it needs of the rest of the scene.
    fn check_relax(&self, spec: &RelaxSpec) -> Result<()> {
        if spec.iterations == 0 {
            return Err(Error::scene("relax.iterations", "must be at least 1"));
        }
        if self.disk.is_some() || self.initial.is_some() || self.regions.is_empty() {
            return Err(Error::scene(
                "relax",
                "relaxes the regions' gas only: give [[region]]s, and no [disk] or [initial] file",
            ));
        }
        for name in &AXIS_NAMES[..self.dimension] {
            let Some(ab) = self.boundary.get(*name) else {
                continue;
            };
            for (side, kind) in [("low", ab.low), ("high", ab.high)] {
                use BoundaryKind::{MonaghanWall, MorrisWall, Periodic};
                if !matches!(kind, Periodic | MorrisWall | MonaghanWall) {
                    return Err(Error::scene(
                        "relax",
                        format!(
                            "needs every side periodic or a wall (boundary.{name}.{side} is {}): \
                             the relaxing gas would leave through it",
                            crate::boundary::kind_name(kind)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The first region holding the point `x` (the regions' boxes closed),
    /// else the nearest region's box.
    fn region_at(&self, x: &[f64]) -> &RegionSpec {
        let gap = |r: &RegionSpec| -> f64 {
            (0..x.len())
                .map(|a| (r.lo[a] - x[a]).max(x[a] - r.hi[a]).max(0.0).powi(2))
                .sum()
        };
        self.regions
            .iter()
            .min_by(|a, b| gap(a).total_cmp(&gap(b)))
            .expect("a relaxed scene has regions")
    }

    /// The density a relaxation aims for at `x`: McNally et al.'s smoothed
    /// profile for `kind = "kelvin_helmholtz"` (the stripe's and the
    /// layers' densities from the regions at the box's centre and corner),
    /// else the density of the region holding x.
    fn target_density(&self, x: &[f64], kh: Option<(KelvinHelmholtz, [f64; 2])>) -> f64 {
        match kh {
            Some((kh, [outer, inner])) => kh.density(x[1], outer, inner),
            None => self.region_at(x).density,
        }
    }

    /// `[relax]`: the regions' `gas` relaxed ([`Sim::relax`], with the
    /// scene's kernel and η), then each particle given the state of the
    /// region where it ended (the target density, the region's pressure
    /// and velocity).
    fn relax_regions<const D: usize>(
        &self,
        gas: &mut [Seed<D>],
        eos: &IdealGas,
        iterations: usize,
    ) -> Result<crate::sim::Relaxation> {
        let config = SchemeConfig {
            kernel: Some(self.scheme.kernel_for(D)),
            eta: Some(self.scheme.eta_for(D)),
            ..SchemeConfig::default()
        };
        let mut sim = Sim::<D>::new(*eos, self.domain::<D>()?, self.boundaries::<D>()?, config)
            .map_err(Error::in_scene)?;
        sim.reserve(gas.len())?;
        for s in gas.iter() {
            sim.add_gas(
                s.position,
                Vector::<D>::zeros(),
                s.mass,
                s.density,
                s.internal_energy,
            )?;
        }
        let kh = self
            .kelvin_helmholtz()?
            .map(|kh| (kh, self.kelvin_helmholtz_densities()));
        let target = |x: &Vector<D>| self.target_density(x.as_slice(), kh);
        let relaxation = sim
            .relax(&target, iterations)
            .map_err(|e| e.at_key("relax"))?;
        let p = sim.particles();
        for i in 0..sim.gas_count() {
            gas[p.id[i] as usize].position = p.position[i];
        }
        for s in gas.iter_mut() {
            let x = s.position.as_slice();
            let region = self.region_at(x);
            s.density = self.target_density(x, kh);
            s.internal_energy = eos.internal_energy(s.density, region.pressure);
            s.velocity = region.velocity_vector::<D>();
        }
        Ok(relaxation)
    }

    /// The disk's own keys, its place in the domain, and a common centre
    /// with the potentials (rotational equilibrium is about one axis).
    fn check_disk(&self, spec: &DiskSpec) -> Result<()> {
        let d = self.dimension;
        spec.disk("disk", self.gas.gamma, d)?;
        let centre = spec.centre::<3>();
        for a in 0..2 {
            if centre[a] - spec.radius < self.domain.lo[a]
                || centre[a] + spec.radius > self.domain.hi[a]
            {
                return Err(Error::scene(
                    "disk.radius",
                    "the disk extends outside the domain",
                ));
            }
        }
        if let Some(p) = self.potential::<3>()? {
            for (k, c) in p.components.iter().enumerate() {
                if (c.centre() - centre).norm() > 1e-12 * spec.radius {
                    return Err(Error::scene(
                        format!("potential[{k}].centre"),
                        "must be the disk's centre (its rotational equilibrium is about one axis)",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The dotted path (`gas.gamma`, `region[1].density`) of the key a TOML
/// error points at: the key on the line of the error's span, or the field
/// the message names, inside the table whose header precedes it.
fn toml_error_key(text: &str, span: Option<std::ops::Range<usize>>, message: &str) -> String {
    let named = message.split('`').nth(1).map(str::to_string);
    let at = span.map_or(0, |s| s.start.min(text.len()));
    let line_start = text[..at].rfind('\n').map_or(0, |p| p + 1);
    let line_end = text[at..].find('\n').map_or(text.len(), |p| at + p);
    let line = text[line_start..line_end].trim();
    // The table the line belongs to; arrays of tables get their index.
    let mut table = String::new();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for l in text[..line_end].lines() {
        let l = l.trim();
        if let Some(name) = l.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let k = counts.entry(name.clone()).or_insert(0);
            table = format!("{name}[{k}]");
            *k += 1;
        } else if let Some(name) = l.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    let line_key = line
        .split('=')
        .next()
        .unwrap_or("")
        .trim()
        .trim_matches('"')
        .to_string();
    // A field missing from, or unknown in, an inline table `key = { ... }`
    // is a field of that key.
    let inline_table = line
        .split_once('=')
        .is_some_and(|(_, value)| value.trim_start().starts_with('{'));
    let missing = message.starts_with("missing field");
    let field_error = missing || message.starts_with("unknown field");
    let key = match named {
        Some(field) if inline_table && field_error => format!("{line_key}.{field}"),
        named if missing || line.starts_with('[') || !line.contains('=') => {
            named.unwrap_or_default()
        }
        _ => line_key,
    };
    match (table.is_empty(), key.is_empty()) {
        (_, true) if table.is_empty() => "scene".to_string(),
        (_, true) => table,
        (true, false) => key,
        (false, false) => format!("{table}.{key}"),
    }
}

/// `base` with the `[scheme]` keys of the TOML `lines` overridden (a scene's
/// `[scheme]` table, or part of it: `compatible_energy = false`, dotted
/// keys for the sub-tables: `viscosity.alpha = 0.5`), checked as a scene's
/// scheme is. Errors name the key under `scheme` (`scheme.courant`).
/// [`Scene::override_scheme`], `sphgas suite --scheme` and the C API's
/// `sphgas_set_scheme_options` take the scheme through here.
pub fn override_scheme(base: &SchemeConfig, lines: &str) -> Result<SchemeConfig> {
    let patch: toml::Table = lines
        .parse()
        .map_err(|e: toml::de::Error| Error::scene("scheme", e.message().to_string()))?;
    let mut table =
        toml::Table::try_from(*base).map_err(|e| Error::scene("scheme", e.to_string()))?;
    merge_tables(&mut table, patch);
    // Through text, so that an error has a span and names its key as a
    // scene's does (`scheme.kernel` for a bad kernel, not the bad value).
    let text = table.to_string();
    let scheme: SchemeConfig = toml::from_str(&text).map_err(|e: toml::de::Error| {
        let message = e.message().to_string();
        let key = match toml_error_key(&text, e.span(), &message) {
            k if k == "scene" || k.is_empty() => "scheme".to_string(),
            k => format!("scheme.{k}"),
        };
        Error::scene(key, message)
    })?;
    scheme
        .validate()
        .map_err(|e| e.prefixed("scheme").in_scene())?;
    Ok(scheme)
}

/// `patch`'s keys into `table`, table by table.
fn merge_tables(table: &mut toml::Table, patch: toml::Table) {
    for (key, value) in patch {
        match (table.get_mut(&key), value) {
            (Some(toml::Value::Table(t)), toml::Value::Table(p)) => merge_tables(t, p),
            (_, value) => {
                table.insert(key, value);
            }
        }
    }
}

fn geometric_mean(v: &[f64]) -> f64 {
    v.iter().product::<f64>().powf(1.0 / v.len() as f64)
}

fn check_len(key: &str, v: &[f64], d: usize) -> Result<()> {
    if v.len() != d {
        return Err(Error::scene(
            key,
            format!("needs {d} values (dimension {d}), got {}", v.len()),
        ));
    }
    if !v.iter().all(|x| x.is_finite()) {
        return Err(Error::scene(key, "values must be finite"));
    }
    Ok(())
}
