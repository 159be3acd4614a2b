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
    /// the step is kept.
    #[error("unstable step at t = {time}: particle {particle} has {quantity} = {value}")]
    Unstable {
        time: f64,
        particle: u64,
        quantity: &'static str,
        value: f64,
    },
    /// The simulation cannot step (e.g. it has no particles).
    #[error("cannot step: {0}")]
    NotReady(String),
    #[error("i/o: {0}")]
    Io(String),
}

impl Error {
    pub(crate) fn scene(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Scene {
            key: key.into(),
            reason: reason.into(),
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
        match self {
            Error::InvalidArgument { name, reason } => Error::Scene {
                key: format!("{prefix}.{name}"),
                reason,
            },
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
