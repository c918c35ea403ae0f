#!/usr/bin/env bash
# The whole test suite: formatting, lints, cargo tests, then the FMPy suite against freshly
# packaged FMUs (portable library, examples/build_fmus.sh). Installs what it needs into ./.venv
# and, if missing, cargo-zigbuild into ~/.cargo/bin. Used verbatim by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release
if [ -d tests/fmpy ] && ls tests/fmpy/test_*.py >/dev/null 2>&1; then
  ./examples/build_fmus.sh
  .venv/bin/python -m pytest -q tests/fmpy
fi
