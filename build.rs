//! Gives the shared library (cdylib) its soname on Linux,
//! `libsphgas.so.<ABI version>`, read from `SPHGAS_ABI_VERSION` in
//! src/ffi/types.rs so that the number lives in one place.
fn main() {
    const SOURCE: &str = "src/ffi/types.rs";
    println!("cargo:rerun-if-changed={SOURCE}");
    println!("cargo:rerun-if-changed=build.rs");
    let text = std::fs::read_to_string(SOURCE).expect("src/ffi/types.rs is readable");
    let abi: u32 = text
        .lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("pub const SPHGAS_ABI_VERSION: u32 = ")
        })
        .and_then(|rest| rest.strip_suffix(';'))
        .and_then(|n| n.trim().parse().ok())
        .expect("src/ffi/types.rs defines `pub const SPHGAS_ABI_VERSION: u32 = N;`");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libsphgas.so.{abi}");
    }
}
