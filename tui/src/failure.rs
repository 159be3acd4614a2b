//! The error of a command and its exit code: bad input exits 2, a run that
//! fails exits 1 (`main` prints the message as `sphgas: error: …`). A scene
//! too large for the memory there is ([`sphgas::Error::OutOfMemory`]) is
//! bad input: the same run with fewer particles (or more memory) works.

/// A failed command: bad input (exit 2) or a failed run (exit 1).
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub bad_input: bool,
}

impl Failure {
    pub fn exit_code(&self) -> u8 {
        if self.bad_input {
            2
        } else {
            1
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<sphgas::Error> for Failure {
    fn from(e: sphgas::Error) -> Self {
        Failure {
            message: e.to_string(),
            bad_input: e.is_bad_input(),
        }
    }
}
