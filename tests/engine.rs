//! The engine's quick integration tests, one test binary (so that the
//! engine is compiled for tests once, not once a file): scene files,
//! unstable steps, conservation, determinism, checkpoints, initial
//! conditions, memory limits and property tests. Each file of `tests/` is a
//! module here; run one with `cargo test --release --test engine NAME::`.
//! The long accuracy runs are the other binary, `tests/accuracy.rs`.

mod common;

mod checkpoint;
mod conservation;
mod determinism;
mod external_acceleration;
mod free_boundary;
mod initial_conditions;
mod leapfrog;
mod memory;
mod neighbours_prop;
mod pairs_prop;
mod parts;
mod scenes;
mod unstable;
