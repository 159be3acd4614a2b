//! Gives the shared library (cdylib) its soname on Linux,
//! `libsphgas.so.<ABI version>` (build/abi.rs). Without the default feature
//! `soname` it gives none: Cargo passes a dependency's cdylib link
//! arguments on to the dependent's cdylib, so the crate `sphgas-mpi`, whose
//! `libsphgas_mpi.so` links this crate in, turns the feature off and names
//! its own library.
#[path = "build/abi.rs"]
mod abi;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=build/abi.rs");
    if std::env::var_os("CARGO_FEATURE_SONAME").is_some() {
        abi::soname("sphgas", "src/ffi/types.rs".as_ref());
    }
}
