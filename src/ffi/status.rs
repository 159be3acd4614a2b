//! Status codes for engine errors, and this thread's last error message.

use super::types::*;
use crate::{Error, ErrorKind};
use std::cell::RefCell;
use std::ffi::{c_char, CString};

/// A failed call: the status to return and the message to keep.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub status: SphgasStatus,
    pub message: String,
}

impl Failure {
    pub fn new(status: SphgasStatus, message: impl Into<String>) -> Self {
        Failure {
            status,
            message: message.into(),
        }
    }
    pub fn null(name: &str) -> Self {
        Failure::new(SPHGAS_ERROR_NULL_POINTER, format!("`{name}` is NULL"))
    }
    pub fn arg(message: impl Into<String>) -> Self {
        Failure::new(SPHGAS_ERROR_INVALID_ARGUMENT, message)
    }
    pub fn not_ready(message: impl Into<String>) -> Self {
        Failure::new(SPHGAS_ERROR_NOT_READY, message)
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        // By kind, so that another rank's failure (Error::Part, whose
        // message names that rank) returns the failed rank's status on
        // every rank of a distributed run.
        let status = match e.kind() {
            ErrorKind::Scene => SPHGAS_ERROR_INVALID_SCENE,
            ErrorKind::InvalidArgument => SPHGAS_ERROR_INVALID_ARGUMENT,
            ErrorKind::Unstable => SPHGAS_ERROR_UNSTABLE,
            ErrorKind::NotReady => SPHGAS_ERROR_NOT_READY,
            ErrorKind::OutOfMemory => SPHGAS_ERROR_OUT_OF_MEMORY,
            // A checkpoint the C API cannot use is a file problem until the
            // checkpoint calls get a status of their own.
            ErrorKind::Io | ErrorKind::Checkpoint => SPHGAS_ERROR_IO,
        };
        Failure {
            status,
            message: e.to_string(),
        }
    }
}

pub type FfiResult<T> = std::result::Result<T, Failure>;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Keep `message` as this thread's last error.
pub fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// This thread's last error; the pointer stays valid until the next failing
/// call on this thread replaces it (or the thread ends).
pub fn last_error_ptr() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// The static name of a status code.
pub fn status_str(status: SphgasStatus) -> &'static std::ffi::CStr {
    match status {
        SPHGAS_OK => c"ok",
        SPHGAS_ERROR_NULL_POINTER => c"null pointer",
        SPHGAS_ERROR_INVALID_ARGUMENT => c"invalid argument",
        SPHGAS_ERROR_INVALID_SCENE => c"invalid scene",
        SPHGAS_ERROR_UNSTABLE => c"unstable step",
        SPHGAS_ERROR_BUFFER_SIZE => c"buffer too small",
        SPHGAS_ERROR_INTERNAL => c"internal error (a caught panic)",
        SPHGAS_ERROR_IO => c"i/o error",
        SPHGAS_ERROR_NOT_READY => c"not ready",
        SPHGAS_ERROR_OUT_OF_MEMORY => c"out of memory",
        _ => c"unknown status",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_parts_failure_has_the_failed_parts_status() {
        let part = |kind| {
            Failure::from(Error::Part {
                part: 2,
                message: "m".into(),
                kind,
            })
            .status
        };
        assert_eq!(part(ErrorKind::Unstable), SPHGAS_ERROR_UNSTABLE);
        assert_eq!(
            part(ErrorKind::InvalidArgument),
            SPHGAS_ERROR_INVALID_ARGUMENT
        );
        assert_eq!(part(ErrorKind::Checkpoint), SPHGAS_ERROR_IO);
        let own = Failure::from(Error::NotReady("no particles".into()));
        assert_eq!(own.status, SPHGAS_ERROR_NOT_READY);
        assert_eq!(part(ErrorKind::NotReady), own.status);
    }
}
