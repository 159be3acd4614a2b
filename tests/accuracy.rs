//! The long accuracy runs against exact and published references, one test
//! binary (so that the engine is compiled for tests once, not once a file):
//! the seed's shock tubes, walls, flow-through boundaries, the galactic
//! disk, the scheme options and the hard cases. Each file of `tests/` is a
//! module here; run one with `cargo test --release --test accuracy NAME::`.
//! The quick tests are the other binary, `tests/engine.rs`.

mod common;

mod flow_boundaries;
mod galactic_disk;
mod hard_cases;
mod scheme_options;
mod shock_tube;
mod walls;
