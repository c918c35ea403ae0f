#!/usr/bin/env bash
# The whole test suite: formatting; the FMUs packaged (portable library, examples/build_fmus.sh,
# which also makes ./.venv); lints and cargo tests of the workspace — the library and
# importer-tests/, which loads the packaged FMUs with a second importer, rust-fmi —; then the
# FMPy suite against the same FMUs. Installs what it needs into ./.venv (libclang for rust-fmi's
# bindgen included, from PyPI) and, if missing, cargo-zigbuild into ~/.cargo/bin. Used verbatim
# by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
./examples/build_fmus.sh
if ! .venv/bin/python -c "import clang.native" 2>/dev/null; then
  .venv/bin/python -m pip install --quiet -r importer-tests/requirements.txt
fi
LIBCLANG_PATH="$(.venv/bin/python -c 'import os, clang.native as n; print(os.path.dirname(n.__file__))')"
# The wheel has libclang but not clang's own headers (stddef.h …): gcc's stand in.
BINDGEN_EXTRA_CLANG_ARGS="-I$(gcc -print-file-name=include)"
export LIBCLANG_PATH BINDGEN_EXTRA_CLANG_ARGS
cargo clippy --workspace --all-targets --release -- -D warnings
cargo test --workspace --release
.venv/bin/python -m pytest -q tests/fmpy
