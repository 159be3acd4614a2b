//! The stable C ABI (`include/sphgas.h`, generated from this module by
//! cbindgen, and `include/sphgas.f90`). The only module of the crate with
//! `extern "C"` and `unsafe`; the engine behind it is safe Rust.
//!
//! - [`types`]: the ABI's plain data: status codes, enum-like constants
//!   (fixed-width integers, never Rust enums, so that any value a host passes
//!   can be checked), `repr(C)` structs, the callback type.
//! - [`status`]: the thread-local last error and the mapping of engine errors
//!   to status codes.
//! - [`guard`]: every entry point runs inside it: NULL checks, the handle's
//!   poisoning, `catch_unwind` so that no panic crosses into C.
//! - [`handle`]: `SphgasSim`, a pending configuration plus an engine
//!   simulation of dimension 1, 2 or 3 chosen at run time.
//! - [`api`]: the `extern "C"` functions.
//!
//! Version policy: [`types::SPHGAS_ABI_VERSION`] changes whenever an existing
//! function's signature, a struct's layout or a constant's value changes;
//! additions (new functions, new constants) keep it. The shared library's
//! soname is `libsphgas.so.<ABI version>` (set in `build.rs`).

pub mod api;
pub mod guard;
pub mod handle;
pub mod status;
pub mod types;

pub use handle::SphgasSim;
pub use types::*;

/// Make `sim` panic inside the entry-point guard, as a bug in the engine
/// would: the call returns [`SPHGAS_ERROR_INTERNAL`] and the handle is
/// poisoned. For the ffi tests only (a C caller has no way to make Rust
/// panic): compiled only with the `test-hooks` feature, which the ffi tests'
/// crate switches on; not part of the C ABI.
///
/// # Safety
/// `sim` is NULL or a live handle from `sphgas_create*`.
#[cfg(feature = "test-hooks")]
pub unsafe fn provoke_panic_for_tests(sim: *mut SphgasSim) -> SphgasStatus {
    guard::with_sim_mut(sim, |_| -> Result<(), status::Failure> {
        panic!("provoked by a test")
    })
}
