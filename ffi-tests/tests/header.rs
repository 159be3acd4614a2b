//! include/sphgas.h is cbindgen's output for src/ffi/ with cbindgen.toml:
//! this test regenerates it and fails if the committed file differs.
//! Regenerate with `SPHGAS_BLESS=1 cargo test --release -p sphgas-ffi-tests --test header`.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn generate() -> String {
    let config = cbindgen::Config::from_file(root().join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root().join("src/ffi/mod.rs"))
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("UTF-8 header")
}

#[test]
fn committed_header_is_up_to_date() {
    let fresh = generate();
    let path = root().join("include/sphgas.h");
    if std::env::var_os("SPHGAS_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &fresh).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != fresh {
        let line = committed
            .lines()
            .zip(fresh.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| committed.lines().count().min(fresh.lines().count()))
            + 1;
        panic!(
            "include/sphgas.h differs from a fresh generation (first at line {line}); \
             regenerate it with `SPHGAS_BLESS=1 cargo test --release -p sphgas-ffi-tests --test header` \
             and commit it"
        );
    }
}

/// Every function of the header has a Fortran interface, and every constant
/// a Fortran named constant.
#[test]
fn fortran_module_covers_the_header() {
    let header = std::fs::read_to_string(root().join("include/sphgas.h")).unwrap();
    let fortran = std::fs::read_to_string(root().join("include/sphgas.f90"))
        .unwrap()
        .to_lowercase();
    let mut missing = Vec::new();
    for line in header.lines() {
        let l = line.trim();
        if let Some(rest) = l.strip_prefix("#define SPHGAS_") {
            let mut name =
                format!("sphgas_{}", rest.split_whitespace().next().unwrap()).to_lowercase();
            if name == "sphgas_abi_version" {
                // Fortran names are case-insensitive: the function takes this one.
                name = "sphgas_header_abi_version".into();
            }
            if name != "sphgas_h" && !fortran.contains(&format!("{name} =")) {
                missing.push(name);
            }
        }
        if let Some(p) = l.find("sphgas_") {
            if l.contains('(') && !l.starts_with('*') && !l.starts_with("/*") && !l.starts_with("#")
            {
                let name: String = l[p..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if l[p + name.len()..].starts_with('(')
                    && !fortran.contains(&format!("bind(c, name=\"{name}\")"))
                {
                    missing.push(name);
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "missing from include/sphgas.f90: {missing:?}"
    );
}
