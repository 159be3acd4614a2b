//! The frame every entry point runs in: NULL checks, poisoning, and
//! `catch_unwind`, so that no panic crosses into C (unwinding out of an
//! `extern "C"` function aborts the host). After rustls-ffi's panic guard,
//! with the handle's poisoning added.

use super::handle::SphgasSim;
use super::status::{set_last_error, Failure, FfiResult};
use super::types::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

fn report(result: FfiResult<()>) -> SphgasStatus {
    match result {
        Ok(()) => SPHGAS_OK,
        Err(f) => {
            set_last_error(&f.message);
            f.status
        }
    }
}

/// Run `f`, turning an error into its status (and this thread's last error)
/// and a panic into ::SPHGAS_ERROR_INTERNAL.
pub fn run(f: impl FnOnce() -> FfiResult<()>) -> SphgasStatus {
    let result = catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        Err(Failure::new(
            SPHGAS_ERROR_INTERNAL,
            format!(
                "internal error (a bug in sphgas): {}",
                panic_message(&*payload)
            ),
        ))
    });
    report(result)
}

/// Run `f` on the simulation behind `sim` for a call that changes it:
/// refused with ::SPHGAS_ERROR_NULL_POINTER for NULL and with
/// ::SPHGAS_ERROR_INTERNAL for a poisoned handle; a panic poisons it.
///
/// # Safety
/// `sim` is NULL or a live handle not used by another thread meanwhile.
pub unsafe fn with_sim_mut(
    sim: *mut SphgasSim,
    f: impl FnOnce(&mut SphgasSim) -> FfiResult<()>,
) -> SphgasStatus {
    // SAFETY: the caller's contract (a live handle, used by one thread at a time).
    let Some(handle) = (unsafe { sim.as_mut() }) else {
        return report(Err(Failure::null("sim")));
    };
    if let Some(why) = &handle.poisoned {
        return report(Err(Failure::new(
            SPHGAS_ERROR_INTERNAL,
            format!("the simulation is unusable after an internal error ({why}); destroy it"),
        )));
    }
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *handle)));
    let result = result.unwrap_or_else(|payload| {
        let why = panic_message(&*payload);
        handle.poisoned = Some(why.clone());
        Err(Failure::new(
            SPHGAS_ERROR_INTERNAL,
            format!(
                "internal error (a bug in sphgas): {why}; the simulation is poisoned: \
                 it refuses further changes, destroy it"
            ),
        ))
    });
    report(result)
}

/// Run `f` on the simulation behind `sim` for a call that only reads it
/// (allowed on a poisoned handle: the data are what the failed call left).
///
/// # Safety
/// `sim` is NULL or a live handle not changed by another thread meanwhile.
pub unsafe fn with_sim(
    sim: *const SphgasSim,
    f: impl FnOnce(&SphgasSim) -> FfiResult<()>,
) -> SphgasStatus {
    // SAFETY: the caller's contract.
    let Some(handle) = (unsafe { sim.as_ref() }) else {
        return report(Err(Failure::null("sim")));
    };
    run(|| f(handle))
}

/// For the functions that return a value instead of a status: `f`'s value,
/// or `fallback` for NULL (with the error kept) or a panic.
///
/// # Safety
/// As for [`with_sim`].
pub unsafe fn query<T>(sim: *const SphgasSim, fallback: T, f: impl FnOnce(&SphgasSim) -> T) -> T {
    // SAFETY: the caller's contract.
    let Some(handle) = (unsafe { sim.as_ref() }) else {
        set_last_error("`sim` is NULL");
        return fallback;
    };
    match catch_unwind(AssertUnwindSafe(|| f(handle))) {
        Ok(v) => v,
        Err(payload) => {
            set_last_error(&format!(
                "internal error (a bug in sphgas): {}",
                panic_message(&*payload)
            ));
            fallback
        }
    }
}
