//! Compile the C test programs (c/*.c) and a C++ compile check of the
//! header (c/*.cpp) against the committed include/sphgas.h. Their symbols
//! resolve to the `sphgas` dependency's `extern "C"` functions.
use std::path::Path;

fn sources(dir: &Path, ext: &str) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .expect("ffi-tests/c")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

fn main() {
    let dir = Path::new("c");
    let include = Path::new("../include");
    println!("cargo:rerun-if-changed=c");
    println!("cargo:rerun-if-changed=../include/sphgas.h");
    let c = sources(dir, "c");
    for f in &c {
        println!("cargo:rerun-if-changed={}", f.display());
    }
    cc::Build::new()
        .files(&c)
        .include(include)
        .include(dir)
        .std("c99")
        .define("_POSIX_C_SOURCE", "200809L")
        .flag("-Wall")
        .flag("-Wextra")
        .flag("-pedantic")
        .flag("-Werror")
        // The calls-versus-scene test builds the lattice the way the scene
        // code does, operation for operation: no fused multiply-adds.
        .flag_if_supported("-ffp-contract=off")
        .compile("sphgas_ctests");
    let cpp = sources(dir, "cpp");
    for f in &cpp {
        println!("cargo:rerun-if-changed={}", f.display());
    }
    cc::Build::new()
        .cpp(true)
        .cpp_link_stdlib(None)
        .files(&cpp)
        .include(include)
        .std("c++11")
        .flag("-Wall")
        .flag("-Wextra")
        .flag("-pedantic")
        .flag("-Werror")
        .flag("-fno-exceptions")
        .compile("sphgas_cpptests");
}
