//! Numerical configuration of a simulation: kernel, density method,
//! smoothing-length rule, energy equation, viscosity, time step. The defaults
//! were chosen from the hard-case suite and the seed's tests together
//! (docs/validation.md, "The hard-case suite and the choice of a default
//! scheme"); [`SchemeConfig::seed`] is the seed paper's scheme as written.

use crate::kernel::KernelKind;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// How density is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DensityMethod {
    /// ρ_i = Σ_j m_j W(r_ij, h_i), recomputed from the positions every stage.
    #[default]
    Summation,
    /// The seed's choice: ρ integrated with the continuity equation (7).
    Continuity,
}

/// How the smoothing length is chosen. In both rules h = η (m/ρ)^(1/D): once
/// from the initial state (`fixed`) or at every evaluation (`adaptive`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothingRule {
    Fixed,
    #[default]
    Adaptive,
}

/// Form of the energy equation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EnergyEquation {
    /// The seed's eq. 8: dE_i/dt = ½ Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) v_ij·∇_i W_ij.
    /// The neighbours' pressure enters, so dE_i/dt need not vanish as E_i → 0:
    /// a cold particle among expanding hotter ones can be driven through zero
    /// (the free-ended seed tube, particle 500 at the contact, t ≈ 1.43;
    /// Toro 3 and Woodward–Colella at t = 0).
    Symmetric,
    /// dE_i/dt = Σ_j m_j (p_i/ρ_i² + ½ Π_ij) v_ij·∇_i W_ij: the pressure
    /// work of particle i's own pressure (the form that goes with summation
    /// density), plus the same viscous heating. The pair sums still conserve
    /// total energy exactly (the momentum equation is unchanged), and dE_i/dt → 0 as
    /// p_i → 0 apart from viscous heating (≥ 0), so E stays positive in
    /// expansion. Against a particle of prescribed state (a wall) the gas
    /// takes the pair's whole work, as in eq. 8, so energy stays conserved.
    /// The default: the hard cases run to their end with it.
    #[default]
    Asymmetric,
}

/// How the state is advanced over a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// The seed's two-stage Runge–Kutta (eqs. 13–21): rates at the start of
    /// the step and at the predicted state, averaged; two force
    /// evaluations a step.
    Rk2,
    /// Kick–drift–kick leapfrog (as GADGET and SWIFT), the default: half a
    /// kick with the rates a_n, a drift to x_{n+1} = x_n + v_n Δt + a_n
    /// Δt²/2, the rates a_{n+1} at the new positions (velocity and energy
    /// predicted with a_n), the second half kick; a_{n+1} serves the next
    /// step's first half. One force evaluation a step; the same positions
    /// as RK2's corrector; E by the compatible update unless
    /// `compatible_energy = false`. Where the boundaries create, remove or
    /// mirror particles in a step, the next step evaluates its rates afresh.
    #[default]
    Kdk,
}

/// The signal speed v_u of the artificial conductivity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConductivitySignal {
    /// v_u = (|p_i − p_j|/ρ̄_ij)^½ (Price 2008): heat flows where the
    /// pressure jumps.
    #[default]
    Pressure,
    /// v_u = |v_ij · r̂_ij| (Wadsley et al. 2008; Price et al. 2018): heat
    /// flows only where the particles move relative to each other, not at
    /// a contact at rest nor in a smooth flow at rest.
    Velocity,
}

/// Which thermodynamic variables the SPH equations are written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// The seed's: the summed (or integrated) density ρ_i and
    /// p_i = (γ − 1) ρ_i u_i in the pressure terms p/ρ² of eqs. 8–9. At a
    /// contact ρ is smooth and u jumps, so p has a blip there that pushes
    /// the two sides apart (the 2D square loses its corners, the
    /// Kelvin–Helmholtz billows are held back).
    #[default]
    DensityEnergy,
    /// Pressure–energy SPH (Saitoh & Makino 2013; Hopkins 2013): the
    /// pressure is itself a kernel sum, P̄_i = (γ − 1) Σ_j m_j u_j W(r_ij, h_i),
    /// smooth across a contact in pressure equilibrium. Momentum:
    /// dv_i/dt = −Σ_j m_j (γ − 1)² u_i u_j (∇_i W(h_i)/P̄_i + ∇_i W(h_j)/P̄_j)
    /// − viscosity; energy: du_i/dt = (γ − 1)² Σ_j m_j u_i u_j/P̄_i
    /// v_ij·∇_i W(h_i) + viscous heating (the own-pressure form, so it needs
    /// `energy = "asymmetric"`). ρ still sets h and enters the viscosity;
    /// the pressure and sound speed in snapshots and in the time step are
    /// P̄ and (γ P̄/ρ)^½. Without the grad-h terms. Boundary particles keep
    /// p = (γ − 1) ρ u.
    PressureEnergy,
}

/// How α_u of the artificial conductivity varies per particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConductivitySwitch {
    /// α_u = `conductivity` everywhere (Price 2008 as written; the default).
    #[default]
    None,
    /// Price (2008): α_u,i in an extra column `alpha_u` (from 0), evolved
    /// like the Morris–Monaghan viscosity switch, dα_u/dt = −α_u/τ +
    /// S (α_u,max − α_u) with τ = h/(σ_u c) and the source
    /// S = h |∇²u| / u^½ (∇²u by Brookshaw's (1985) pair sum), up to
    /// α_u,max = `conductivity`: heat flows where u has a jump or a kink (a
    /// contact, a shock, a start-up), and the conductivity decays in smooth
    /// flow (a rarefaction).
    Laplacian,
}

/// Everything numerical about a run (the physics is γ plus the boundaries).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SchemeConfig {
    /// The kernel; `None` means the default for the dimension (see
    /// [`Self::kernel_for`]).
    pub kernel: Option<KernelKind>,
    pub density: DensityMethod,
    pub smoothing: SmoothingRule,
    /// η in h = η (m/ρ)^(1/D); `None` means the default for the dimension.
    pub eta: Option<f64>,
    /// With `smoothing = "fixed"`: this h for every particle instead of
    /// η (m/ρ)^(1/D) (how a host that knows its h sets it, e.g. the C API's
    /// `sphgas_set_smoothing_length`). `None`: h from η.
    pub smoothing_length: Option<f64>,
    pub viscosity: Viscosity,
    /// Courant number K of eq. 22; `None` means the default for the
    /// integrator and density method (see [`Self::courant`]).
    pub courant: Option<f64>,
    /// How a step advances the state (default: the leapfrog; the seed's
    /// scheme uses RK2).
    pub integrator: Integrator,
    /// Form of the energy equation (default: the own-pressure form; the
    /// seed's eq. 8 is `symmetric`).
    pub energy: EnergyEquation,
    /// α_u of Price's (2008) artificial conductivity (0, the default: none).
    pub conductivity: f64,
    /// The conductivity's signal speed (default `pressure`, Price 2008's).
    pub conductivity_signal: ConductivitySignal,
    /// Whether α_u varies per particle (default `none`: α_u = `conductivity`,
    /// which is then α_u's maximum).
    pub conductivity_switch: ConductivitySwitch,
    /// With a conductivity switch: σ_u of its decay time τ = h/(σ_u c)
    /// (default 0.1).
    pub conductivity_sigma: f64,
    /// The variables of the SPH equations (default `density_energy`, the
    /// seed's; or `pressure_energy`).
    pub formulation: Formulation,
    /// C_u of the energy limiter of the time step: Δt ≤ C_u E_i/(−dE_i/dt)
    /// over the gas that cools, so that no particle loses more than that
    /// share of its internal energy in the step's first stage (0, the
    /// default: off).
    pub energy_limiter: f64,
    /// The grad-h terms (Springel & Hernquist 2002; Price 2012): with h
    /// solved with ρ, Ω_i = 1 + (h_i/(D ρ_i)) ∂ρ_i/∂h_i divides particle i's
    /// pressure term, and each particle's term takes the kernel at its own
    /// h (p_i/(Ω_i ρ_i²) ∇W(h_i) + p_j/(Ω_j ρ_j²) ∇W(h_j)) instead of the
    /// mean kernel: the equations that follow from the Lagrangian with
    /// adaptive h. Needs summation density with adaptive h; `None` means
    /// the default for the dimension (see [`Self::grad_h_for`]).
    pub grad_h: Option<bool>,
    /// The compatibly differenced energy update (Owen 2014) of the
    /// leapfrog: each half kick changes E_i by the work of the very pair
    /// forces that kick the velocities, over the kick's mean velocity,
    /// (v_old + v_new)/2, instead of by dE/dt at the predicted velocity. The
    /// kinetic energy gained and the internal energy lost then cancel pair
    /// by pair: the total energy is conserved to round-off, at any Δt. One
    /// more (light) pass over the pair lists a step, shared by the closing
    /// half kick and the next step's opening one. Leapfrog only
    /// (`Some(true)` with RK2 is refused); unset means on with the leapfrog
    /// (see [`Self::compatible`]), `Some(false)` the mean of the two dE/dt.
    pub compatible_energy: Option<bool>,
}

impl Default for SchemeConfig {
    fn default() -> Self {
        SchemeConfig {
            kernel: None,
            density: DensityMethod::Summation,
            smoothing: SmoothingRule::Adaptive,
            eta: None,
            smoothing_length: None,
            viscosity: Viscosity::default(),
            courant: None,
            integrator: Integrator::Kdk,
            energy: EnergyEquation::Asymmetric,
            conductivity: 0.0,
            conductivity_signal: ConductivitySignal::Pressure,
            conductivity_switch: ConductivitySwitch::None,
            conductivity_sigma: 0.1,
            formulation: Formulation::DensityEnergy,
            energy_limiter: 0.0,
            grad_h: None,
            compatible_energy: None,
        }
    }
}

impl SchemeConfig {
    /// The configuration as TOML, the keys of a scene's `[scheme]` table.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scheme configuration is TOML")
    }

    /// The seed paper's scheme as written: continuity density (7), h fixed
    /// at η (m/ρ)^(1/D) with η = 2, the symmetric energy equation (8) and
    /// the constant α = 1, β = 2 of eqs. 11–12 (the default viscosity).
    pub fn seed() -> Self {
        SchemeConfig {
            density: DensityMethod::Continuity,
            smoothing: SmoothingRule::Fixed,
            eta: Some(2.0),
            integrator: Integrator::Rk2,
            courant: Some(0.3),
            energy: EnergyEquation::Symmetric,
            kernel: Some(KernelKind::CubicSpline),
            ..SchemeConfig::default()
        }
    }

    /// The Courant number K of eq. 22: the configured one, else 0.6 for
    /// the leapfrog with summation density (the default scheme) and 0.3
    /// otherwise (RK2, the seed's; continuity density, whose seed-scheme
    /// wall run goes unstable at 0.6 by t = 3). At 0.6 the default scheme
    /// measures as at 0.3 on every case of the hard-case suite (the same 9
    /// of 16 pass, the 1D L1 errors within 2.1 %; 0.8 starts to cost:
    /// LeBlanc's L1(v) +29 %, the square's σ_p +5 %) in half the steps
    /// (docs/validation.md, "The leapfrog's Courant number").
    pub fn courant(&self) -> f64 {
        self.courant
            .unwrap_or(match (self.integrator, self.density) {
                (Integrator::Kdk, DensityMethod::Summation) => 0.6,
                _ => 0.3,
            })
    }

    /// Whether a step updates E compatibly (`compatible_energy`): the
    /// leapfrog's default, never with RK2.
    pub fn compatible(&self) -> bool {
        self.integrator == Integrator::Kdk && self.compatible_energy.unwrap_or(true)
    }

    /// The kernel for dimension `dim`: the configured one, else the
    /// default — the quintic spline in 1D and 2D, and the cubic spline in
    /// 3D (stable on an FCC lattice at η = 1.2, with 3.4× fewer neighbours
    /// than the quintic's). In 2D the cubic spline at the η that resolves
    /// shocks (1.3) lets a hexagonal lattice's noise grow (the pairing
    /// instability; `lattice_at_rest` in the suite); in 1D the quintic at
    /// η = 1.0 with the grad-h terms is more accurate than the cubic
    /// spline on every 1D hard case and on the seed tube at every N
    /// measured. docs/validation.md ("Lattice stability in 2D", "The
    /// default in 1D") has the measurements.
    pub fn kernel_for(&self, dim: usize) -> KernelKind {
        self.kernel.unwrap_or(match dim {
            1 | 2 => KernelKind::QuinticSpline,
            _ => KernelKind::CubicSpline,
        })
    }

    /// η for dimension `dim`: the configured one, else the default. For
    /// the quintic spline (the default kernel in 1D and 2D) 1.0 in 1D,
    /// where h = Δx makes it a partition of unity on a uniform lattice (a
    /// lattice's summed density is exact, as the cubic spline's at η = 2)
    /// and it is the most accurate of 1.0–1.3 on the 1D hard cases, and
    /// 1.2 in 2D; for another kernel 2.0 in 1D (the seed's value, exact
    /// for the cubic spline) and 1.3 in 2D; 1.2 in 3D (docs/validation.md
    /// has the measurements).
    pub fn eta_for(&self, dim: usize) -> f64 {
        let quintic = self.kernel_for(dim) == KernelKind::QuinticSpline;
        self.eta.unwrap_or(match dim {
            1 if quintic => 1.0,
            2 if quintic => 1.2,
            1 => 2.0,
            2 => 1.3,
            _ => 1.2,
        })
    }

    /// Whether the grad-h terms are on in dimension `dim`: as configured,
    /// else by default in 1D wherever they apply (summation density with
    /// adaptive h), off in 2D and 3D. With them the 1D default (the
    /// quintic spline at η = 1.0) puts Toro 3's L1(ρ) at 0.0075 against
    /// the cubic spline's 0.0179 at 2 000 particles and LeBlanc's shock at
    /// 7.968 against 8.152 (exact 7.975). In 2D they put Sedov 2D's shock
    /// 2.5 % ahead of the similarity solution (0.374 against 0.365).
    pub fn grad_h_for(&self, dim: usize) -> bool {
        self.grad_h.unwrap_or(
            dim == 1
                && self.formulation == Formulation::DensityEnergy
                && self.density == DensityMethod::Summation
                && self.smoothing == SmoothingRule::Adaptive,
        )
    }

    /// Check the values. Errors name the field (`eta`, `viscosity.alpha`):
    /// a scene puts its table's key in front, the C API its own words.
    pub fn validate(&self) -> Result<()> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if let Some(eta) = self.eta {
            if !pos(eta) {
                return Err(Error::arg(
                    "eta",
                    format!("must be a positive number, got {eta}"),
                ));
            }
        }
        if let Some(h) = self.smoothing_length {
            if !pos(h) {
                return Err(Error::arg(
                    "smoothing_length",
                    format!("must be a positive number, got {h}"),
                ));
            }
            if self.smoothing != SmoothingRule::Fixed {
                return Err(Error::arg(
                    "smoothing_length",
                    "a given h needs smoothing = \"fixed\"",
                ));
            }
        }
        let k = self.courant();
        if !(k.is_finite() && k > 0.0 && k <= 1.0) {
            return Err(Error::arg("courant", format!("must be in (0, 1], got {k}")));
        }
        let a = self.conductivity;
        if !(a.is_finite() && a >= 0.0) {
            return Err(Error::arg(
                "conductivity",
                format!("must be finite and >= 0, got {a}"),
            ));
        }
        if self.conductivity_signal != ConductivitySignal::Pressure && a == 0.0 {
            return Err(Error::arg(
                "conductivity_signal",
                "needs a conductivity (conductivity > 0)",
            ));
        }
        if self.conductivity_switch != ConductivitySwitch::None {
            if a == 0.0 {
                return Err(Error::arg(
                    "conductivity_switch",
                    "needs a conductivity (conductivity > 0 is α_u's maximum)",
                ));
            }
            if !pos(self.conductivity_sigma) {
                return Err(Error::arg(
                    "conductivity_sigma",
                    format!("must be a positive number, got {}", self.conductivity_sigma),
                ));
            }
        }
        let c = self.energy_limiter;
        if !(c.is_finite() && (0.0..1.0).contains(&c)) {
            return Err(Error::arg(
                "energy_limiter",
                format!("must be in [0, 1) (0: off), got {c}"),
            ));
        }
        if self.grad_h == Some(true)
            && (self.density != DensityMethod::Summation
                || self.smoothing != SmoothingRule::Adaptive)
        {
            return Err(Error::arg(
                "grad_h",
                "needs density = \"summation\" and smoothing = \"adaptive\"",
            ));
        }
        if self.formulation == Formulation::PressureEnergy {
            if self.energy != EnergyEquation::Asymmetric {
                return Err(Error::arg(
                    "energy",
                    "formulation = \"pressure_energy\" has its own energy equation, the own-pressure form: \
                     needs energy = \"asymmetric\"",
                ));
            }
            if self.grad_h == Some(true) {
                return Err(Error::arg(
                    "grad_h",
                    "the grad-h terms are not built for formulation = \"pressure_energy\"",
                ));
            }
            if self.density != DensityMethod::Summation {
                return Err(Error::arg(
                    "density",
                    "formulation = \"pressure_energy\" sums its pressure as it sums ρ: \
                     needs density = \"summation\"",
                ));
            }
        }
        if self.compatible_energy == Some(true) && self.integrator != Integrator::Kdk {
            return Err(Error::arg(
                "compatible_energy",
                "needs integrator = \"kdk\" (the update is made of the leapfrog's half kicks)",
            ));
        }
        let v = &self.viscosity;
        for (name, val) in [("viscosity.alpha", v.alpha), ("viscosity.beta", v.beta)] {
            if !(val.is_finite() && val >= 0.0) {
                return Err(Error::arg(
                    name,
                    format!("must be finite and >= 0, got {val}"),
                ));
            }
        }
        if !pos(v.epsilon) {
            return Err(Error::arg(
                "viscosity.epsilon",
                format!("must be a positive number, got {}", v.epsilon),
            ));
        }
        let evolves_alpha = matches!(
            v.switch,
            ViscositySwitch::MorrisMonaghan | ViscositySwitch::CullenDehnen
        );
        if v.balsara && !evolves_alpha {
            return Err(Error::arg(
                "viscosity.balsara",
                "needs a switch that evolves α (switch = \"morris_monaghan\" or \"cullen_dehnen\"; \
                 switch = \"balsara\" is the limiter alone)",
            ));
        }
        if v.switch != ViscositySwitch::None && !pos(v.alpha) {
            return Err(Error::arg(
                "viscosity.alpha",
                format!(
                    "must be positive with a switch (it is α_max, or the α the limiter scales), got {}",
                    v.alpha
                ),
            ));
        }
        if evolves_alpha {
            if !(v.alpha_min.is_finite() && v.alpha_min >= 0.0 && v.alpha_min <= v.alpha) {
                return Err(Error::arg(
                    "viscosity.alpha_min",
                    format!("must be in [0, alpha = {}], got {}", v.alpha, v.alpha_min),
                ));
            }
            if !pos(v.sigma) {
                return Err(Error::arg(
                    "viscosity.sigma",
                    format!("must be a positive number, got {}", v.sigma),
                ));
            }
        }
        Ok(())
    }
}

/// How the viscosity's α varies per particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscositySwitch {
    /// The seed's constant α and β everywhere (the default).
    #[default]
    None,
    /// Morris & Monaghan (1997): α_i in an extra column `alpha`, evolved by
    /// dα_i/dt = −(α_i − α_min)/τ_i + S_i (α_max − α_i) with
    /// τ_i = h_i/(σ c_i) and S_i = max(−∇·v_i, 0) (times the Balsara factor
    /// with `balsara = true`); α_max is `alpha`. A pair uses
    /// α_ij = ½(α_i + α_j) and β_ij = β α_ij/α_max. α starts at α_max.
    MorrisMonaghan,
    /// After Cullen & Dehnen (2010), as in Phantom (Price et al. 2018):
    /// α_loc,i = α_max h_i² A_i/(h_i² A_i + c_i²) from the shock indicator
    /// A_i = max(−d(∇·v_i)/dt, 0) (times the Balsara factor with
    /// `balsara = true`; d/dt by the change of ∇·v over the last step, kept
    /// in a column `div_v`); α_i jumps up to α_loc when it is larger, else
    /// decays towards it (never below α_min) over τ = h/(σ c). Pairs as above.
    CullenDehnen,
    /// Balsara (1995), as in GADGET-2: α_i = α f_i with the shear limiter
    /// f_i = |∇·v_i|/(|∇·v_i| + |∇×v_i| + 10⁻⁴ c_i/h_i) from the velocity
    /// gradient at the start of the step, so a pair's Π_ij is scaled by
    /// ½(f_i + f_j): full viscosity where the flow compresses or expands
    /// without shear (f = 1 in 1D wherever ∇·v ≠ 0), little in shear.
    /// Pairs as above; α starts at α. In 2D it lets the seeded
    /// Kelvin–Helmholtz mode grow 5.0× by t = 1.5 (1.35× with α = 1) and
    /// halves the Gresho vortex's L1(v_φ), with the seed strip's L1(ρ) as
    /// before, but it is not the default: the galactic disk's profile moves
    /// 0.023 in two turns (0.0084 with α = 1: the rarefaction from the edge
    /// runs in less damped; docs/validation.md, "The viscosity in 2D").
    Balsara,
}

/// Monaghan artificial viscosity parameters (eqs. 11–12), and the optional
/// switch that lowers α away from shocks.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Viscosity {
    /// α (with a switch: α_max, the value in shocks).
    pub alpha: f64,
    /// β (with a switch: β at α = α_max, scaled with α).
    pub beta: f64,
    pub epsilon: f64,
    /// The switch (default `none`: α and β constant, the seed's).
    pub switch: ViscositySwitch,
    /// With a switch: the floor α relaxes to away from compression (default 0.1).
    pub alpha_min: f64,
    /// With a switch: σ of the decay time τ = h/(σ c) (default 0.1).
    pub sigma: f64,
    /// With a switch: multiply the source by Balsara's (1995) shear limiter
    /// f_i = |∇·v|/(|∇·v| + |∇×v| + 10⁻⁴ c_i/h_i), so that shear does not
    /// raise α (default false).
    pub balsara: bool,
}

impl Default for Viscosity {
    fn default() -> Self {
        Viscosity {
            alpha: 1.0,
            beta: 2.0,
            epsilon: 0.1,
            switch: ViscositySwitch::None,
            alpha_min: 0.1,
            sigma: 0.1,
            balsara: false,
        }
    }
}
