//! Errors of the engine and of scene files.
use thiserror::Error;

/// Everything that can go wrong, with enough context to act on it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A scene file or configuration value is unusable; `key` names it.
    #[error("scene: `{key}`: {reason}")]
    Scene { key: String, reason: String },
    /// A call with a bad argument (used by programmatic set-up).
    #[error("invalid argument `{name}`: {reason}")]
    InvalidArgument { name: String, reason: String },
    /// A step produced a non-finite or non-positive quantity; the state before
    /// the step is kept. `particle` is the id of the particle that has it
    /// (`None` for a quantity of the whole step, such as its Δt).
    #[error("unstable step at t = {time}: {}{quantity} = {value}", particle.map_or(String::new(), |p| format!("particle {p} has ")))]
    Unstable {
        time: f64,
        particle: Option<u64>,
        quantity: &'static str,
        value: f64,
    },
    /// The simulation cannot step (e.g. it has no particles).
    #[error("cannot step: {0}")]
    NotReady(String),
    #[error("i/o: {0}")]
    Io(String),
    /// A checkpoint file that cannot be used: not one, truncated,
    /// corrupted, of another format version or dimension (`reason` says which).
    #[error("checkpoint {file}: {reason}")]
    Checkpoint { file: String, reason: String },
    /// A large buffer could not be had: `what` (the particle columns, the
    /// pair lists, …) needs `bytes` for `particles` particles. Nothing was
    /// changed by the call that returns it (a step keeps the state before it).
    #[error(
        "out of memory: {what} need {} ({} particles × {} B)",
        crate::memory::format_bytes(*bytes),
        crate::memory::format_count(*particles),
        crate::memory::format_count(bytes.checked_div(*particles).unwrap_or(*bytes))
    )]
    OutOfMemory {
        what: String,
        bytes: u64,
        particles: u64,
    },
    /// Another part of a distributed run ([`crate::partition`]) failed:
    /// its number, its error's message and its error's kind, so that every
    /// part reports the same kind (and the C API the same status). Every
    /// part keeps the state before the step.
    #[error("part {part} of the run stopped: {message}")]
    Part {
        part: usize,
        message: String,
        kind: ErrorKind,
    },
}

/// The kind of an [`Error`] without its details: what a distributed run
/// sends to the parts that did not fail ([`Error::Part`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    Scene,
    InvalidArgument,
    Unstable,
    NotReady,
    Io,
    Checkpoint,
    OutOfMemory,
}

impl ErrorKind {
    const ALL: [ErrorKind; 7] = [
        ErrorKind::Scene,
        ErrorKind::InvalidArgument,
        ErrorKind::Unstable,
        ErrorKind::NotReady,
        ErrorKind::Io,
        ErrorKind::Checkpoint,
        ErrorKind::OutOfMemory,
    ];

    /// The kind as a small integer, to send between processes (its
    /// place in the declaration, which [`Self::ALL`] follows).
    pub fn code(self) -> u64 {
        self as u64
    }

    /// The kind a [`Self::code`] stands for (`None` for any other number).
    pub fn from_code(code: u64) -> Option<Self> {
        usize::try_from(code)
            .ok()
            .and_then(|c| Self::ALL.get(c).copied())
    }

    /// See [`Error::is_bad_input`].
    pub fn is_bad_input(self) -> bool {
        matches!(
            self,
            ErrorKind::Scene
                | ErrorKind::InvalidArgument
                | ErrorKind::Io
                | ErrorKind::Checkpoint
                | ErrorKind::OutOfMemory
        )
    }
}

impl Error {
    /// Whether the error is the input's (a scene, an argument, a file, a
    /// checkpoint, a size that does not fit in memory): the same call with
    /// other input works. Commands exit 2 for these, 1 for a failed run.
    pub fn is_bad_input(&self) -> bool {
        self.kind().is_bad_input()
    }

    /// The error's kind; for [`Error::Part`] the failed part's.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Scene { .. } => ErrorKind::Scene,
            Error::InvalidArgument { .. } => ErrorKind::InvalidArgument,
            Error::Unstable { .. } => ErrorKind::Unstable,
            Error::NotReady(_) => ErrorKind::NotReady,
            Error::Io(_) => ErrorKind::Io,
            Error::Checkpoint { .. } => ErrorKind::Checkpoint,
            Error::OutOfMemory { .. } => ErrorKind::OutOfMemory,
            Error::Part { kind, .. } => *kind,
        }
    }
    pub(crate) fn scene(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Scene {
            key: key.into(),
            reason: reason.into(),
        }
    }
    pub(crate) fn checkpoint(file: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Checkpoint {
            file: file.into(),
            reason: reason.into(),
        }
    }
    /// A checkpoint error as one of the file at `path` (other errors unchanged).
    pub fn in_checkpoint_file(self, path: &std::path::Path) -> Self {
        match self {
            Error::Checkpoint { reason, .. } => {
                Error::checkpoint(path.display().to_string(), reason)
            }
            e => e,
        }
    }
    pub(crate) fn out_of_memory(what: impl Into<String>, bytes: u64, particles: u64) -> Self {
        Error::OutOfMemory {
            what: what.into(),
            bytes,
            particles,
        }
    }
    pub(crate) fn arg(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidArgument {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// `value` if it is finite and > 0, else a scene error for `key`.
    pub(crate) fn positive(key: impl Into<String>, value: f64) -> Result<f64> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(Error::scene(key, format!("must be positive, got {value}")))
        }
    }

    /// A bad argument of a constructor as the scene key `prefix.name`
    /// (other errors unchanged).
    pub(crate) fn under(self, prefix: &str) -> Self {
        self.prefixed(prefix).in_scene()
    }

    /// A bad argument `name` of a part as the argument `prefix.name` of the
    /// whole (other errors unchanged).
    pub(crate) fn prefixed(self, prefix: &str) -> Self {
        match self {
            Error::InvalidArgument { name, reason } => Error::InvalidArgument {
                name: format!("{prefix}.{name}"),
                reason,
            },
            e => e,
        }
    }

    /// A bad argument as the scene key of the same path (`boundary.x`,
    /// `scheme.eta`: the engine's argument paths follow the scene's tables).
    pub(crate) fn in_scene(self) -> Self {
        match self {
            Error::InvalidArgument { name, reason } => Error::Scene { key: name, reason },
            e => e,
        }
    }

    /// A bad argument of a constructor as the scene key `key` itself
    /// (other errors unchanged).
    pub(crate) fn at_key(self, key: &str) -> Self {
        match self {
            Error::InvalidArgument { reason, .. } => Error::scene(key, reason),
            e => e,
        }
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e.to_string())
    }
}

pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parts_error_keeps_the_failed_parts_kind() {
        let failed = Error::Unstable {
            time: 0.5,
            particle: Some(7),
            quantity: "density",
            value: -1.0,
        };
        for kind in ErrorKind::ALL {
            assert_eq!(ErrorKind::from_code(kind.code()), Some(kind));
        }
        assert_eq!(ErrorKind::from_code(ErrorKind::ALL.len() as u64), None);
        assert_eq!(ErrorKind::from_code(u64::MAX), None);
        // What another part sends and rebuilds (mpi/src/partition.rs agree).
        let elsewhere = Error::Part {
            part: 1,
            message: failed.to_string(),
            kind: ErrorKind::from_code(failed.kind().code()).unwrap(),
        };
        assert_eq!(elsewhere.kind(), ErrorKind::Unstable);
        assert!(!elsewhere.is_bad_input());
        let refused = Error::Part {
            part: 0,
            message: "invalid argument `out`: is NULL".into(),
            kind: ErrorKind::InvalidArgument,
        };
        assert!(refused.is_bad_input());
        assert_eq!(
            refused.to_string(),
            "part 0 of the run stopped: invalid argument `out`: is NULL"
        );
    }
}
