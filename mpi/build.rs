//! Gives `libsphgas_mpi.so` its soname on Linux,
//! `libsphgas_mpi.so.<ABI version>`: the ABI of `libsphgas` it carries
//! whole (every `sphgas_*` function), plus `sphgas_mpi_create`, so the
//! same number (build/abi.rs). The library crate's own soname is off here
//! (its feature `soname`; see ../build.rs).
#[path = "../build/abi.rs"]
mod abi;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../build/abi.rs");
    abi::soname("sphgas_mpi", "../src/ffi/types.rs".as_ref());
}
