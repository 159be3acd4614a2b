//! Writing runs to files: snapshots as CSV ([`csv`]).

pub mod csv;

pub use csv::{write_csv, write_csv_file};
