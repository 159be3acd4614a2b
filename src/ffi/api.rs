//! The `extern "C"` functions of `include/sphgas.h`. Each one runs inside
//! [`super::guard`]: arguments are checked (NULL, lengths, values, enum-like
//! integers) before anything changes, and no panic escapes.
//!
//! The doc comments here are the header's documentation (cbindgen copies
//! them), written for a C reader.

// The safety contract of every function is the header's (valid pointers of
// the stated lengths, one thread per handle), stated once at its top.
#![allow(clippy::missing_safety_doc)]

use super::guard::{query, run, with_sim, with_sim_mut};
use super::handle::{dispatch, AnySim, External, HostAcceleration, NewGas, SphgasSim};
use super::status::{last_error_ptr, status_str, Failure, FfiResult};
use super::types::*;
use crate::Scene;
use std::ffi::{c_char, c_void, CStr};

/// A slice of `len` values at `ptr`, refusing NULL (named `name`).
unsafe fn slice<'a, T>(ptr: *const T, len: usize, name: &str) -> FfiResult<&'a [T]> {
    if ptr.is_null() {
        return Err(Failure::null(name));
    }
    if !matches!(len.checked_mul(std::mem::size_of::<T>()), Some(b) if b <= isize::MAX as usize) {
        return Err(Failure::arg(format!("`{name}`: length {len} is too large")));
    }
    // SAFETY: non-NULL; the caller promises `len` readable values.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

unsafe fn slice_mut<'a, T>(ptr: *mut T, len: usize, name: &str) -> FfiResult<&'a mut [T]> {
    if ptr.is_null() {
        return Err(Failure::null(name));
    }
    if !matches!(len.checked_mul(std::mem::size_of::<T>()), Some(b) if b <= isize::MAX as usize) {
        return Err(Failure::arg(format!("`{name}`: length {len} is too large")));
    }
    // SAFETY: non-NULL; the caller promises `len` writable values.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// `value` into `*out` (checked for NULL).
unsafe fn write<T>(out: *mut T, value: T, name: &str) -> FfiResult<()> {
    if out.is_null() {
        return Err(Failure::null(name));
    }
    // SAFETY: non-NULL; the caller promises a writable `T`.
    unsafe { out.write(value) };
    Ok(())
}

/// The ABI version this library implements (::SPHGAS_ABI_VERSION of its
/// header). A host compiled against another header must not use it.
#[no_mangle]
pub extern "C" fn sphgas_abi_version() -> u32 {
    SPHGAS_ABI_VERSION
}

/// The library's version, e.g. "0.1.0": a static string, never freed.
#[no_mangle]
pub extern "C" fn sphgas_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The message of the last failed call on this thread ("" if none failed
/// yet). Successful calls leave it as it is. Owned by the library: valid
/// until the next sphgas_ call on this thread; copy it to keep it.
#[no_mangle]
pub extern "C" fn sphgas_last_error_message() -> *const c_char {
    last_error_ptr()
}

/// A static name for a status code ("ok", "invalid argument", ...;
/// "unknown status" for a value that is none). Never freed.
#[no_mangle]
pub extern "C" fn sphgas_status_string(status: SphgasStatus) -> *const c_char {
    status_str(status).as_ptr()
}

/// Create an empty simulation of `dimension` 1, 2 or 3 and store it in
/// `*out` (written only on success; free it with sphgas_destroy()).
///
/// Defaults: γ = 1.4, free boundaries on every side, the library's default
/// scheme (the quintic spline in 1D and 2D, the cubic spline in 3D;
/// summation density, adaptive h with the dimension's default η, the
/// own-pressure energy equation, viscosity α = 1, β = 2, ε = 0.1, the
/// leapfrog with the compatible energy update at Courant number 0.6; in
/// 1D also the grad-h terms), all cores. The seed paper's scheme as
/// written comes from a scene (sphgas_create_from_scene(), keys as in
/// examples/scenes/sod_seed_1d_paper.toml). The domain has no default: set it with sphgas_set_domain() before
/// the first step. Configure, add particles, then step: the first step (or
/// sphgas_prepare()) builds the simulation and freezes the configuration.
#[no_mangle]
pub unsafe extern "C" fn sphgas_create(dimension: u32, out: *mut *mut SphgasSim) -> SphgasStatus {
    run(|| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        let sim = Box::new(SphgasSim::new(dimension)?);
        // SAFETY: checked non-NULL above.
        unsafe { write(out, Box::into_raw(sim), "out") }
    })
}

/// Create a simulation from the text of a scene file (TOML, NUL-terminated
/// UTF-8; see examples/scenes/) and store it in `*out` (written only on
/// success). The result is the same as configuring it by calls: before its
/// first step it can still be changed with the sphgas_set_ functions, and
/// the scene's particles have ids 0, 1, ... in the scene's order. The
/// scene's `t_end` and output times are not used (the host drives time).
/// An unusable scene gives ::SPHGAS_ERROR_INVALID_SCENE with the key named;
/// one with more particles than the memory holds, ::SPHGAS_ERROR_OUT_OF_MEMORY
/// with the bytes needed (`*out` untouched).
#[no_mangle]
pub unsafe extern "C" fn sphgas_create_from_scene(
    scene_toml: *const c_char,
    out: *mut *mut SphgasSim,
) -> SphgasStatus {
    run(|| {
        if scene_toml.is_null() {
            return Err(Failure::null("scene_toml"));
        }
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: non-NULL, and the caller promises a NUL-terminated string.
        let text = unsafe { CStr::from_ptr(scene_toml) }
            .to_str()
            .map_err(|e| Failure::arg(format!("scene_toml is not UTF-8: {e}")))?;
        let scene = Scene::from_toml(text)?;
        let sim = Box::new(SphgasSim::from_scene(&scene)?);
        // SAFETY: checked non-NULL above.
        unsafe { write(out, Box::into_raw(sim), "out") }
    })
}

/// As sphgas_create_from_scene(), reading the scene from the file at `path`
/// (NUL-terminated). A file that cannot be read gives ::SPHGAS_ERROR_IO.
#[no_mangle]
pub unsafe extern "C" fn sphgas_create_from_scene_file(
    path: *const c_char,
    out: *mut *mut SphgasSim,
) -> SphgasStatus {
    run(|| {
        if path.is_null() {
            return Err(Failure::null("path"));
        }
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: non-NULL, and the caller promises a NUL-terminated string.
        let path = unsafe { CStr::from_ptr(path) }
            .to_str()
            .map_err(|e| Failure::arg(format!("path is not UTF-8: {e}")))?;
        let scene = Scene::from_file(path.as_ref())?;
        let sim = Box::new(SphgasSim::from_scene(&scene)?);
        // SAFETY: checked non-NULL above.
        unsafe { write(out, Box::into_raw(sim), "out") }
    })
}

/// Write everything the simulation needs to continue to a checkpoint file
/// at `path` (NUL-terminated UTF-8), preparing it first if needed: the
/// configuration, every particle, the time, the step count and the
/// integrator's state. The file is written atomically (a temporary file
/// beside it, synced, then renamed): if the call fails or the process dies
/// during it, a checkpoint already at `path` is left intact. The external
/// acceleration (sphgas_set_external_acceleration(), sphgas_set_halo(), a
/// scene's potential) is not stored, only that there was one. Fails with
/// ::SPHGAS_ERROR_IO when the file cannot be written. On a simulation of
/// sphgas_mpi_create() it is collective: each rank writes its own part to
/// its own `path` (put the rank in the name), restored on as many ranks by
/// sphgas_mpi_checkpoint_restore().
#[no_mangle]
pub unsafe extern "C" fn sphgas_checkpoint_save(
    sim: *mut SphgasSim,
    path: *const c_char,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let path = unsafe { c_path(path, "path")? };
        dispatch!(&mut s.inner, i => i.save_checkpoint(path.as_ref()))
    })
}

/// Write the gas particles as they are now to `path` (NUL-terminated
/// UTF-8) in `format`: ::SPHGAS_FORMAT_CSV, ::SPHGAS_FORMAT_VTK or
/// ::SPHGAS_FORMAT_HDF5 (the layouts are those of `sphgas run --format`; see
/// the README). Prepares the simulation first if needed. The file is
/// written atomically (a temporary file beside it, synced, renamed): a file
/// at `path` is always complete, and a failure (a full disk, say) leaves
/// what was there and the simulation as they were. Fails with
/// ::SPHGAS_ERROR_INVALID_ARGUMENT for an unknown format and
/// ::SPHGAS_ERROR_IO when the file cannot be written.
#[no_mangle]
pub unsafe extern "C" fn sphgas_write_snapshot(
    sim: *mut SphgasSim,
    path: *const c_char,
    format: SphgasFormat,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let path = unsafe { c_path(path, "path")? };
        let format = i32::try_from(format)
            .ok()
            .and_then(crate::io::Format::from_code)
            .ok_or_else(|| {
                Failure::arg(format!(
                    "format must be SPHGAS_FORMAT_CSV (0), SPHGAS_FORMAT_VTK (1) or \
                     SPHGAS_FORMAT_HDF5 (2), got {format}"
                ))
            })?;
        dispatch!(&mut s.inner, i => i.write_snapshot(path.as_ref(), format))
    })
}

/// Create a simulation from the checkpoint file at `path` (written by
/// sphgas_checkpoint_save() or `sphgas run --checkpoint-every`) and store it
/// in `*out` (written only on success). It continues bit for bit as the
/// saved one would have, whatever the number of threads. It is prepared:
/// its configuration is frozen. If the saved simulation had an external
/// acceleration, set the same one again (sphgas_set_external_acceleration()
/// or sphgas_set_halo()) before stepping: until then a step fails with
/// ::SPHGAS_ERROR_NOT_READY. A file that cannot be read, is not a
/// checkpoint, is truncated or corrupted (CRC-32), or was written by another
/// format version gives ::SPHGAS_ERROR_IO with the reason in the message.
#[no_mangle]
pub unsafe extern "C" fn sphgas_checkpoint_restore(
    path: *const c_char,
    out: *mut *mut SphgasSim,
) -> SphgasStatus {
    run(|| {
        let path = unsafe { c_path(path, "path")? };
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        let sim = Box::new(SphgasSim::restore(path.as_ref())?);
        // SAFETY: checked non-NULL above.
        unsafe { write(out, Box::into_raw(sim), "out") }
    })
}

/// A NUL-terminated UTF-8 path argument called `name`.
///
/// # Safety
/// `path` is NULL or points to a NUL-terminated string that outlives the result.
unsafe fn c_path<'a>(path: *const c_char, name: &str) -> FfiResult<&'a str> {
    if path.is_null() {
        return Err(Failure::null(name));
    }
    // SAFETY: non-NULL, and the caller promises a NUL-terminated string.
    unsafe { CStr::from_ptr(path) }
        .to_str()
        .map_err(|e| Failure::arg(format!("{name} is not UTF-8: {e}")))
}

/// Free a simulation and everything it owns (its thread pool, its buffers;
/// views into it become invalid). NULL is a no-op. Do not use `sim` after.
#[no_mangle]
pub unsafe extern "C" fn sphgas_destroy(sim: *mut SphgasSim) {
    if sim.is_null() {
        return;
    }
    // SAFETY: the caller gives back a pointer from sphgas_create*, once.
    let sim = unsafe { Box::from_raw(sim) };
    // Dropping runs engine code: keep a panic in it from unwinding into C.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || drop(sim)));
}

/// Set the box [lo, hi]: `lo` and `hi` hold `dimension` values each, with
/// lo < hi on every axis. Positions are in the same (any consistent) length
/// unit as everything else. Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_domain(
    sim: *mut SphgasSim,
    lo: *const f64,
    hi: *const f64,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let d = s.dimension();
        // SAFETY: the caller promises `dimension` values at each pointer.
        let (lo, hi) = unsafe { (slice(lo, d, "lo")?, slice(hi, d, "hi")?) };
        dispatch!(&mut s.inner, i => i.set_domain(lo, hi))
    })
}

/// Copy the box into `lo` and `hi` (`dimension` values each). Fails with
/// ::SPHGAS_ERROR_NOT_READY while no domain is set.
#[no_mangle]
pub unsafe extern "C" fn sphgas_get_domain(
    sim: *const SphgasSim,
    lo: *mut f64,
    hi: *mut f64,
) -> SphgasStatus {
    with_sim(sim, |s| {
        let d = s.dimension();
        // SAFETY: the caller promises room for `dimension` values at each pointer.
        let (lo, hi) = unsafe { (slice_mut(lo, d, "lo")?, slice_mut(hi, d, "hi")?) };
        let domain = dispatch!(&s.inner, i => i.domain().map(|b| {
            (b.lo.as_slice().to_vec(), b.hi.as_slice().to_vec())
        }));
        let (l, h) = domain.ok_or_else(|| Failure::not_ready("the domain is not set"))?;
        lo.copy_from_slice(&l);
        hi.copy_from_slice(&h);
        Ok(())
    })
}

/// Set the adiabatic index γ (> 1) of the ideal gas p = (γ − 1) ρ E.
/// Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_gamma(sim: *mut SphgasSim, gamma: f64) -> SphgasStatus {
    with_sim_mut(sim, |s| dispatch!(&mut s.inner, i => i.set_gamma(gamma)))
}

/// Set Monaghan's artificial viscosity: α ≥ 0, β ≥ 0 and ε > 0 (the
/// softening of μ_ij, in units of h²). Configuration: before the first step.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_viscosity(
    sim: *mut SphgasSim,
    alpha: f64,
    beta: f64,
    epsilon: f64,
) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_viscosity(alpha, beta, epsilon)),
    )
}

/// Set the Courant number K in (0, 1] of Δt = K min(Δt1, Δt2).
/// Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_courant(sim: *mut SphgasSim, k: f64) -> SphgasStatus {
    with_sim_mut(sim, |s| dispatch!(&mut s.inner, i => i.set_courant(k)))
}

/// Use a fixed smoothing length `h` (> 0, length units) for every particle,
/// for the whole run. Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_smoothing_length(sim: *mut SphgasSim, h: f64) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_smoothing_length(h)),
    )
}

/// Use adaptive smoothing lengths h_i = η (m_i/ρ_i)^(1/dimension), solved
/// with the density at every evaluation (the default, with η = 1.0 in 1D
/// and 1.2 in 2D for their default quintic spline, 2.0 in 1D and 1.3 in
/// 2D for another kernel, 1.2 in 3D). Configuration: before the first
/// step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_adaptive_smoothing(
    sim: *mut SphgasSim,
    eta: f64,
) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_adaptive_smoothing(eta)),
    )
}

/// Choose how density is obtained: ::SPHGAS_DENSITY_SUMMATION (default) or
/// ::SPHGAS_DENSITY_CONTINUITY. Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_density_method(
    sim: *mut SphgasSim,
    method: SphgasDensityMethod,
) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_density_method(method)),
    )
}

/// Choose the energy equation: ::SPHGAS_ENERGY_ASYMMETRIC (default; the
/// strong shocks need it) or ::SPHGAS_ENERGY_SYMMETRIC (the seed's eq. 8).
/// Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_energy_equation(
    sim: *mut SphgasSim,
    form: SphgasEnergyEquation,
) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_energy_equation(form)),
    )
}

/// Choose the integrator: ::SPHGAS_INTEGRATOR_KDK (default; kick–drift–kick
/// leapfrog, one force evaluation a step, total energy kept to round-off by
/// its compatible energy update) or ::SPHGAS_INTEGRATOR_RK2 (the seed's
/// two-stage Runge–Kutta, two force evaluations a step). Configuration:
/// before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_integrator(
    sim: *mut SphgasSim,
    integrator: SphgasIntegrator,
) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_integrator(integrator)),
    )
}

/// Choose the viscosity switch: ::SPHGAS_VISCOSITY_SWITCH_NONE (default:
/// the α and β of sphgas_set_viscosity() everywhere),
/// ::SPHGAS_VISCOSITY_SWITCH_BALSARA (that α times Balsara's shear limiter
/// per particle), ::SPHGAS_VISCOSITY_SWITCH_MORRIS_MONAGHAN
/// or ::SPHGAS_VISCOSITY_SWITCH_CULLEN_DEHNEN. With the last two each
/// particle has its own α between `alpha_min` (0 ≤ alpha_min ≤ α; usual
/// 0.1) and the α of sphgas_set_viscosity() (then α_max, > 0), relaxing
/// over h/(σ c) with `sigma` > 0 (usual 0.1); `balsara` 1 multiplies the
/// source by Balsara's shear limiter, 0 does not (1 needs one of those two).
/// `alpha_min` and `sigma` are kept but unused with NONE and BALSARA.
/// Configuration: before the first step.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_viscosity_switch(
    sim: *mut SphgasSim,
    switch: SphgasViscositySwitch,
    alpha_min: f64,
    sigma: f64,
    balsara: u32,
) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_viscosity_switch(switch, alpha_min, sigma, balsara)),
    )
}

/// Set Price's (2008) artificial conductivity: α_u ≥ 0 (0, the default: off)
/// and its signal speed, ::SPHGAS_CONDUCTIVITY_PRESSURE or
/// ::SPHGAS_CONDUCTIVITY_VELOCITY (the velocity signal needs α_u > 0).
/// Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_conductivity(
    sim: *mut SphgasSim,
    alpha_u: f64,
    signal: SphgasConductivitySignal,
) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_conductivity(alpha_u, signal)),
    )
}

/// Set any scheme options by name, in the words of a scene's `[scheme]`
/// table: `options` is NUL-terminated UTF-8 TOML, one `key = value` a line
/// (dotted keys for the sub-table: `viscosity.alpha = 0.5`), for example
/// "compatible_energy = false\nkernel = \"wendland_c4\"\ngrad_h = true".
/// Every key of the scene format's `[scheme]` is accepted (README, "The
/// scheme and its defaults"); keys not given keep their values. The result
/// is checked as a whole: an unknown key, a bad value or a bad combination
/// (`compatible_energy = true` with `integrator = "rk2"`) gives
/// ::SPHGAS_ERROR_INVALID_ARGUMENT, names the key (`scheme.kernel`) and
/// changes nothing. Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_scheme_options(
    sim: *mut SphgasSim,
    options: *const c_char,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        if options.is_null() {
            return Err(Failure::null("options"));
        }
        // SAFETY: non-NULL, and the caller promises a NUL-terminated string.
        let lines = unsafe { CStr::from_ptr(options) }
            .to_str()
            .map_err(|e| Failure::arg(format!("options is not UTF-8: {e}")))?;
        dispatch!(&mut s.inner, i => i.set_scheme_options(lines))
    })
}

/// Replace every scheme setting by the seed paper's scheme as written:
/// continuity density, h fixed at 2 (m/ρ)^(1/D) from the initial state,
/// the symmetric energy equation (eq. 8), α = 1, β = 2, ε = 0.1, RK2 at
/// Courant number 0.3 (what examples/scenes/sod_seed_1d_paper.toml runs). Settings
/// made after this call apply on top. Configuration: before the first step.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_seed_scheme(sim: *mut SphgasSim) -> SphgasStatus {
    with_sim_mut(sim, |s| dispatch!(&mut s.inner, i => i.set_seed_scheme()))
}

/// Set the boundary on one side of `axis` (0 = x, 1 = y, 2 = z; below the
/// dimension). `params` may be NULL: the axis's inflow state and repulsion
/// stay as they are (at first: none, and derived from the gas). Non-NULL
/// `params` set them for the axis (both sides share them); see
/// ::SphgasBoundaryParams for the meaning of 0. Periodic and recycle must be
/// set on both sides of an axis and recycle needs an inflow state: checked
/// when the simulation is built (::SPHGAS_ERROR_INVALID_SCENE).
/// Configuration: before the first step only.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_boundary(
    sim: *mut SphgasSim,
    axis: u32,
    side: SphgasSide,
    kind: SphgasBoundaryKind,
    params: *const SphgasBoundaryParams,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        // SAFETY: NULL or a readable struct, as the caller promises.
        let params = unsafe { params.as_ref() };
        dispatch!(&mut s.inner, i => i.set_boundary(axis, side, kind, params))
    })
}

/// Add `n` gas particles. `position` holds `n * dimension` doubles,
/// interleaved (`[n][dimension]` in C, `x(dimension, n)` in Fortran);
/// `velocity` the same, or NULL for particles at rest; `mass`, `density` and
/// `internal_energy` (specific: per unit mass) `n` values each, all finite
/// and > 0. Every particle is checked before any is added: a refused call
/// adds none. Ids are given in the order added, from 0 (see
/// sphgas_read_ids()). Works before and after the first step (particles
/// added later get no Morris-wall mirror particles of their own). After the
/// first step, room for them in every buffer of the running simulation
/// (columns, pair lists, the step's buffers) is taken here: if the memory
/// is not there, ::SPHGAS_ERROR_OUT_OF_MEMORY with the bytes needed, and
/// none is added (before the first step, sphgas_prepare() or the first
/// step takes that memory).
#[no_mangle]
pub unsafe extern "C" fn sphgas_add_particles(
    sim: *mut SphgasSim,
    n: usize,
    position: *const f64,
    velocity: *const f64,
    mass: *const f64,
    density: *const f64,
    internal_energy: *const f64,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let d = s.dimension();
        let nd = n
            .checked_mul(d)
            .ok_or_else(|| Failure::arg(format!("n = {n} particles is too many")))?;
        // SAFETY: the caller promises the documented lengths at each pointer.
        let gas = unsafe {
            NewGas {
                n,
                position: slice(position, nd, "position")?,
                velocity: if velocity.is_null() {
                    None
                } else {
                    Some(slice(velocity, nd, "velocity")?)
                },
                mass: slice(mass, n, "mass")?,
                density: slice(density, n, "density")?,
                internal_energy: slice(internal_energy, n, "internal_energy")?,
            }
        };
        dispatch!(&mut s.inner, i => i.add_particles(&gas))
    })
}

/// Add a body force on the gas: `callback` is called in batches with the gas
/// positions and writes their accelerations (see ::SphgasAccelerationFn);
/// `user_data` is passed back to it untouched (the library never reads or
/// frees it; it must stay valid while the simulation uses `callback`). A NULL
/// `callback` removes the force. May be called at any time.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_external_acceleration(
    sim: *mut SphgasSim,
    callback: SphgasAccelerationFn,
    user_data: *mut c_void,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let host = HostAcceleration::new(callback, user_data);
        dispatch!(&mut s.inner, i => i.set_external(host.map(External::Host)));
        Ok(())
    })
}

/// Relax the gas particles before the run towards a glass whose SPH density
/// is `target` (see ::SphgasDensityFn; `user_data` is passed back to it
/// untouched): `iterations` damped steps in which every particle has the
/// pressure ρ/ρ_target, so that the gas moves from where its summed density
/// is above the target to where it is below. Only positions change: each
/// particle keeps its velocity and specific internal energy, and the time
/// and step count stay. A lattice of equal masses relaxes this way to a
/// density that varies smoothly, or to a glass at a jump between two
/// lattices. Periodic sides and walls hold the gas (through a free side it
/// spreads); inflow, outflow and recycle sides are refused
/// (::SPHGAS_ERROR_INVALID_ARGUMENT). If
/// `misfit_out` is not NULL it receives two doubles: the root mean square
/// of ρ/ρ_target − 1 over the gas before and after. Builds the simulation
/// as the first step does (the configuration is then fixed).
#[no_mangle]
pub unsafe extern "C" fn sphgas_relax(
    sim: *mut SphgasSim,
    iterations: u32,
    target: SphgasDensityFn,
    user_data: *mut c_void,
    misfit_out: *mut f64,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let f = target.ok_or_else(|| Failure::arg("target must not be NULL"))?;
        let d = s.dimension() as u32;
        // SAFETY: the host promises a callback of this signature that reads
        // `d` doubles at the position and does not unwind.
        let density = |x: &[f64]| unsafe { f(user_data, x.as_ptr(), d) };
        let r = dispatch!(&mut s.inner, i => i.relax(&density, iterations as usize))?;
        if !misfit_out.is_null() {
            // SAFETY: the caller promises room for two doubles.
            let out = unsafe { slice_mut(misfit_out, 2, "misfit_out")? };
            out.copy_from_slice(&[r.misfit_before, r.misfit_after]);
        }
        Ok(())
    })
}

/// Switch on the seed's quasi-isothermal halo as the body force on the gas:
/// ρ(ξ) = `central_density` / (1 + ξ²/`core_radius`²)^`exponent`, pulling
/// with g = G M(<r)/r² towards `centre` (`dimension` values; the distance r
/// is taken in the simulation's own dimensions, so a 2D disk lies in a plane
/// through the halo's centre). `gravitational_constant` is G in the
/// simulation's units. Closed form for `exponent` = 1; otherwise the
/// enclosed mass is tabulated once here, out to four box diagonals. All four
/// parameters must be finite and positive; the domain must be set first.
/// Replaces a callback set by sphgas_set_external_acceleration() (and is
/// replaced by one). May be called at any time.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_halo(
    sim: *mut SphgasSim,
    gravitational_constant: f64,
    central_density: f64,
    core_radius: f64,
    exponent: f64,
    centre: *const f64,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let d = s.dimension();
        // SAFETY: the caller promises `dimension` values at `centre`.
        let centre = unsafe { slice(centre, d, "centre")? };
        let params = [
            gravitational_constant,
            central_density,
            core_radius,
            exponent,
        ];
        dispatch!(&mut s.inner, i => i.set_halo(params, centre))
    })
}

/// Use `threads` worker threads for this simulation (0 = one per core, the
/// default; at most 1024). Each simulation owns its own pool; results do
/// not depend on the number of threads. May be called at any time.
#[no_mangle]
pub unsafe extern "C" fn sphgas_set_threads(sim: *mut SphgasSim, threads: u32) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.set_threads(threads)),
    )
}

/// Build the simulation from its configuration if that was not done yet
/// (freezing the configuration), create wall particles, and compute the
/// derived fields of the current particles (summation density, smoothing
/// length, pressure, sound speed). The first step does this by itself; call
/// it to read a consistent initial state, or after adding particles to a
/// running simulation. Fails with ::SPHGAS_ERROR_NOT_READY without a domain
/// or gas particles, with ::SPHGAS_ERROR_INVALID_SCENE for a contradictory
/// configuration, and with ::SPHGAS_ERROR_OUT_OF_MEMORY when the memory for
/// the particles cannot be had; a failed call leaves the handle as it was.
#[no_mangle]
pub unsafe extern "C" fn sphgas_prepare(sim: *mut SphgasSim) -> SphgasStatus {
    with_sim_mut(
        sim,
        |s| dispatch!(&mut s.inner, i => i.prepare().map(|_| ())),
    )
}

/// Take one step of the scheme (prepares first if needed). On success
/// `*info` (may be NULL) describes it. A step that meets a non-finite or
/// non-positive density, energy or time step, or a non-finite position or
/// external acceleration, returns ::SPHGAS_ERROR_UNSTABLE: the state before
/// the step is kept (readable as before), and the message names the
/// particle id and the quantity. A step that cannot get the memory it
/// needs (wider pair lists, particles an inflow creates) returns
/// ::SPHGAS_ERROR_OUT_OF_MEMORY and likewise keeps the state before it.
#[no_mangle]
pub unsafe extern "C" fn sphgas_step(
    sim: *mut SphgasSim,
    info: *mut SphgasStepInfo,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let result = dispatch!(&mut s.inner, i => i.step())?;
        if !info.is_null() {
            // SAFETY: non-NULL: the caller promises a writable struct.
            unsafe { write(info, result, "info")? };
        }
        Ok(())
    })
}

/// Step until the time is exactly `t_end` (finite; the last step is
/// shortened). If the time is already `t_end` or later, no step is taken and
/// `info->dt` is 0 with `info->limiter` ::SPHGAS_LIMITER_NONE. On success
/// `*info` (may be NULL) describes the last step, with `created` and
/// `removed` counted over the whole call. On an error the state is the one
/// after the last good step.
#[no_mangle]
pub unsafe extern "C" fn sphgas_advance_to(
    sim: *mut SphgasSim,
    t_end: f64,
    info: *mut SphgasStepInfo,
) -> SphgasStatus {
    with_sim_mut(sim, |s| {
        let result = dispatch!(&mut s.inner, i => i.advance_to(t_end))?;
        if !info.is_null() {
            // SAFETY: non-NULL: the caller promises a writable struct.
            unsafe { write(info, result, "info")? };
        }
        Ok(())
    })
}

/// The number of gas particles n (the rows of every field; wall particles
/// are not counted). 0 for NULL.
#[no_mangle]
pub unsafe extern "C" fn sphgas_particle_count(sim: *const SphgasSim) -> usize {
    query(sim, 0, |s| dispatch!(&s.inner, i => i.particle_count()))
}

/// The dimension, 1, 2 or 3 (0 for NULL).
#[no_mangle]
pub unsafe extern "C" fn sphgas_dimension(sim: *const SphgasSim) -> u32 {
    query(sim, 0, |s| s.dimension() as u32)
}

/// The simulation time (0 before the first step; NaN for NULL).
#[no_mangle]
pub unsafe extern "C" fn sphgas_time(sim: *const SphgasSim) -> f64 {
    query(sim, f64::NAN, |s| dispatch!(&s.inner, i => i.time()))
}

/// The number of steps taken (0 for NULL).
#[no_mangle]
pub unsafe extern "C" fn sphgas_step_count(sim: *const SphgasSim) -> u64 {
    query(sim, 0, |s| dispatch!(&s.inner, i => i.steps()))
}

/// The number of doubles a field has: n * dimension for position and
/// velocity, n for the others (0 for NULL or an unknown field).
#[no_mangle]
pub unsafe extern "C" fn sphgas_field_length(sim: *const SphgasSim, field: SphgasField) -> usize {
    query(sim, 0, |s| {
        let n = dispatch!(&s.inner, i => i.particle_count());
        match field {
            SPHGAS_FIELD_POSITION | SPHGAS_FIELD_VELOCITY => n * s.dimension(),
            f if f <= SPHGAS_FIELD_SOUND_SPEED => n,
            _ => 0,
        }
    })
}

/// Copy a field of the gas particles into `out`, which has room for `len`
/// doubles: at least sphgas_field_length() (else ::SPHGAS_ERROR_BUFFER_SIZE
/// and nothing is written); that many are written. Rows are in the engine's
/// current order, the same for every field and for sphgas_read_ids() until
/// the next call that changes the simulation (steps reorder rows; ids are
/// stable). Pressure, smoothing length and sound speed need a prepared
/// simulation (::SPHGAS_ERROR_NOT_READY before).
#[no_mangle]
pub unsafe extern "C" fn sphgas_read_field(
    sim: *const SphgasSim,
    field: SphgasField,
    out: *mut f64,
    len: usize,
) -> SphgasStatus {
    with_sim(sim, |s| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        let data = dispatch!(&s.inner, i => i.field(field))?;
        if len < data.len() {
            return Err(Failure::new(
                SPHGAS_ERROR_BUFFER_SIZE,
                format!(
                    "`out` has room for {len} values, the field has {}",
                    data.len()
                ),
            ));
        }
        // SAFETY: non-NULL, room for `len` >= data.len() doubles promised.
        let out = unsafe { slice_mut(out, data.len(), "out")? };
        out.copy_from_slice(data);
        Ok(())
    })
}

/// Borrow a field of the gas particles without copying: returns a pointer
/// to sphgas_field_length() doubles (layout as for sphgas_read_field()) and
/// stores that length in `*len`. The memory belongs to the simulation: do
/// not free or write it; it is valid until the next call that changes the
/// simulation (any sphgas_set_, sphgas_add_particles(), sphgas_prepare(),
/// sphgas_step(), sphgas_advance_to(), sphgas_destroy()). Returns NULL on
/// an error (then `*len` is 0 if `len` is not NULL).
#[no_mangle]
pub unsafe extern "C" fn sphgas_field_view(
    sim: *const SphgasSim,
    field: SphgasField,
    len: *mut usize,
) -> *const f64 {
    let mut view: *const f64 = std::ptr::null();
    let mut n = 0usize;
    let status = with_sim(sim, |s| {
        if len.is_null() {
            return Err(Failure::null("len"));
        }
        let data = dispatch!(&s.inner, i => i.field(field))?;
        view = data.as_ptr();
        n = data.len();
        Ok(())
    });
    if !len.is_null() {
        // SAFETY: non-NULL: the caller promises a writable size_t.
        unsafe { len.write(if status == SPHGAS_OK { n } else { 0 }) };
    }
    if status == SPHGAS_OK {
        view
    } else {
        std::ptr::null()
    }
}

/// Copy the ids of the gas particles into `out` (room for `len` >= n
/// values, else ::SPHGAS_ERROR_BUFFER_SIZE), in the row order of the fields.
/// Ids are stable across steps; particles created by boundaries get new ones.
#[no_mangle]
pub unsafe extern "C" fn sphgas_read_ids(
    sim: *const SphgasSim,
    out: *mut u64,
    len: usize,
) -> SphgasStatus {
    with_sim(sim, |s| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        let n = dispatch!(&s.inner, i => i.particle_count());
        if len < n {
            return Err(Failure::new(
                SPHGAS_ERROR_BUFFER_SIZE,
                format!("`out` has room for {len} ids, there are {n} gas particles"),
            ));
        }
        // SAFETY: non-NULL, room for `len` >= n values promised.
        let out = unsafe { slice_mut(out, n, "out")? };
        dispatch!(&s.inner, i => i.ids(out));
        Ok(())
    })
}

/// Write the conserved totals (mass, momentum, energies) into `*out`.
#[no_mangle]
pub unsafe extern "C" fn sphgas_totals(
    sim: *const SphgasSim,
    out: *mut SphgasTotals,
) -> SphgasStatus {
    with_sim(sim, |s| {
        let totals = dispatch!(&s.inner, i => i.totals());
        // SAFETY: checked for NULL by `write`; the caller promises a writable struct.
        unsafe { write(out, totals, "out") }
    })
}
