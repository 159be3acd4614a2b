#!/usr/bin/env bash
# Install sphgas for C, C++ and Fortran hosts under PREFIX:
#   PREFIX/lib/libsphgas.so.ABI.MINOR.PATCH  shared library, soname libsphgas.so.ABI
#   PREFIX/lib/libsphgas.so.ABI, libsphgas.so  symlinks
#   PREFIX/lib/libsphgas.a                   static library
#   PREFIX/include/sphgas.h, sphgas.f90      header, Fortran module source
#   PREFIX/include/sphgas.mod                compiled module   } if gfortran
#   PREFIX/lib/libsphgas_fortran.a           its helper code   } is there
#   PREFIX/lib/pkgconfig/sphgas.pc           for pkg-config --cflags --libs sphgas
#   PREFIX/lib/pkgconfig/sphgas-fortran.pc   for pkg-config --cflags --libs sphgas-fortran
# (.mod files are specific to a compiler and its version: with another
# Fortran compiler, compile include/sphgas.f90 together with your code.)
# ABI is SPHGAS_ABI_VERSION (src/ffi/types.rs); MINOR.PATCH from the crate version.
#
# Usage: scripts/install.sh PREFIX
#   Builds with `cargo build --release -p sphgas` (CARGO_TARGET_DIR honoured).
#   SPHGAS_LIB_DIR=DIR: take libsphgas.so and libsphgas.a from DIR, no build.
#   LIBDIR=lib64: the library directory under PREFIX (default lib).
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: $0 PREFIX" >&2
  exit 2
fi
mkdir -p "$1"
prefix=$(cd "$1" && pwd)
root=$(cd "$(dirname "$0")/.." && pwd)
libdir_name=${LIBDIR:-lib}

if [ -n "${SPHGAS_LIB_DIR:-}" ]; then
  built=$SPHGAS_LIB_DIR
else
  cargo build --release -p sphgas --manifest-path "$root/Cargo.toml"
  built=${CARGO_TARGET_DIR:-$root/target}/release
fi

version=$(sed -n 's/^version = "\(.*\)"$/\1/p' "$root/Cargo.toml" | head -n 1)
abi=$(sed -n 's/^pub const SPHGAS_ABI_VERSION: u32 = \([0-9]*\);$/\1/p' "$root/src/ffi/types.rs")
minor_patch=${version#*.}
[ -n "$abi" ] && [ -n "$version" ] || { echo "install: cannot read the versions" >&2; exit 1; }

lib=$prefix/$libdir_name
inc=$prefix/include
mkdir -p "$lib/pkgconfig" "$inc"
real=libsphgas.so.$abi.$minor_patch
install -m 755 "$built/libsphgas.so" "$lib/$real"
ln -sf "$real" "$lib/libsphgas.so.$abi"
ln -sf "libsphgas.so.$abi" "$lib/libsphgas.so"
install -m 644 "$built/libsphgas.a" "$lib/libsphgas.a"
install -m 644 "$root/include/sphgas.h" "$root/include/sphgas.f90" "$inc/"
fortran=
if command -v gfortran >/dev/null 2>&1; then
  tmp=$(mktemp -d)
  (cd "$tmp" && gfortran -O2 -fPIC -c "$root/include/sphgas.f90" \
    && ar rcs libsphgas_fortran.a sphgas.o \
    && install -m 644 sphgas.mod "$inc/" && install -m 644 libsphgas_fortran.a "$lib/")
  rm -rf "$tmp"
  fortran=yes
fi

cat > "$lib/pkgconfig/sphgas.pc" <<PC
prefix=$prefix
exec_prefix=\${prefix}
libdir=\${exec_prefix}/$libdir_name
includedir=\${prefix}/include

Name: sphgas
Description: Compressible-gas SPH engine (C ABI version $abi)
Version: $version
Libs: -L\${libdir} -lsphgas
Libs.private: -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc
Cflags: -I\${includedir}
PC
if [ -n "$fortran" ]; then
  cat > "$lib/pkgconfig/sphgas-fortran.pc" <<PC
prefix=$prefix
exec_prefix=\${prefix}
libdir=\${exec_prefix}/$libdir_name
includedir=\${prefix}/include

Name: sphgas-fortran
Description: Fortran 2003 module of sphgas (gfortran $(gfortran -dumpversion))
Version: $version
Requires: sphgas = $version
Libs: -L\${libdir} -lsphgas_fortran
Cflags: -I\${includedir}
PC
fi
echo "installed sphgas $version (ABI $abi) under $prefix"
