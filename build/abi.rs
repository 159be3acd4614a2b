//! The C ABI version, `SPHGAS_ABI_VERSION` of src/ffi/types.rs, for the
//! build scripts that give the shared libraries their sonames (build.rs,
//! `libsphgas.so.N`; mpi/build.rs, `libsphgas_mpi.so.N`), so that the
//! number lives in one place.

use std::path::Path;

/// The version in `types.rs` (src/ffi/types.rs of the library crate);
/// tells Cargo to rerun the build script when it changes.
pub fn abi_version(types: &Path) -> u32 {
    println!("cargo:rerun-if-changed={}", types.display());
    let text = std::fs::read_to_string(types)
        .unwrap_or_else(|e| panic!("{} is readable: {e}", types.display()));
    text.lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("pub const SPHGAS_ABI_VERSION: u32 = ")
        })
        .and_then(|rest| rest.strip_suffix(';'))
        .and_then(|n| n.trim().parse().ok())
        .expect("src/ffi/types.rs defines `pub const SPHGAS_ABI_VERSION: u32 = N;`")
}

/// Give this package's cdylib the soname `lib<name>.so.<ABI version>` on
/// Linux.
pub fn soname(name: &str, types: &Path) {
    let abi = abi_version(types);
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,lib{name}.so.{abi}");
    }
}
