#!/usr/bin/env bash
# Builds the FMU library and packages fmu/*.fmu; makes the local Python venv (.venv) with what
# tests/fmpy/requirements.txt lists (FMPy, pytest, numpy, matplotlib, psutil, dask distributed)
# and Zig (the `ziglang` package). Safe to rerun: installs again whenever requirements.txt
# changed since the last install (a stamp in .venv) or one of its packages does not import.
#
# On x86_64 Linux the library is the portable one (docs/fmi.md, "Portable binary"): built with
# cargo-zigbuild (installed into ~/.cargo/bin if missing) against glibc 2.17, profile `fmu`
# (release without debug info, symbols stripped). If Zig or cargo-zigbuild cannot be installed
# the script stops with an error: it never ships a non-portable binary silently.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGET=x86_64-unknown-linux-gnu
GLIBC=2.17
ZIGBUILD_VERSION=0.25.0
ZIGLANG_VERSION=0.17.1

if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
req=tests/fmpy/requirements.txt
stamp=.venv/.requirements.sha256
want=$(sha256sum "$req" | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] ||
   ! .venv/bin/python -c "import fmpy, pytest, numpy, matplotlib, psutil, distributed" 2>/dev/null; then
  .venv/bin/pip install --quiet --upgrade pip
  .venv/bin/pip install --quiet -r "$req"
  echo "$want" >"$stamp"
fi

portability_error() {
  cat >&2 <<EOF
build_fmus.sh: $1
The FMUs ship a library built against glibc $GLIBC with Zig (PyPI package ziglang, in .venv) and
cargo-zigbuild (crates.io), so that they load on older Linux systems. To package the native,
non-portable library of this machine instead (its glibc and larger):
  cargo build --release --lib && cargo run --release --bin package_fmus
EOF
  exit 1
}

if [ "$(uname -s)-$(uname -m)" = "Linux-x86_64" ]; then
  if ! .venv/bin/python -c "import ziglang" 2>/dev/null; then
    .venv/bin/pip install --quiet "ziglang==$ZIGLANG_VERSION" \
      || portability_error "pip could not install ziglang==$ZIGLANG_VERSION into .venv"
  fi
  .venv/bin/python -m ziglang version >/dev/null 2>&1 \
    || portability_error "Zig from the ziglang package does not run (.venv/bin/python -m ziglang)"
  if ! command -v cargo-zigbuild >/dev/null 2>&1; then
    echo "build_fmus.sh: installing cargo-zigbuild $ZIGBUILD_VERSION into ~/.cargo/bin" >&2
    cargo install --quiet --locked cargo-zigbuild --version "$ZIGBUILD_VERSION" \
      || portability_error "cargo install cargo-zigbuild failed"
  fi
  CARGO_ZIGBUILD_PYTHON_PATH="$PWD/.venv/bin/python" \
    cargo zigbuild --quiet --profile fmu --lib --target "$TARGET.$GLIBC"
  lib="${CARGO_TARGET_DIR:-target}/$TARGET/fmu/libchargedgas.so"
else
  # Other hosts: the native library (glibc versions are a Linux matter; the packager refuses
  # platforms FMI 2.0 has no name for).
  cargo build --release --lib
  lib=""
fi
cargo run --release --quiet --bin package_fmus -- ${lib:+--lib "$lib"}
