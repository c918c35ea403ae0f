#!/usr/bin/env bash
# The whole test suite: formatting, lints, cargo tests, then the FMPy suite against freshly
# packaged FMUs. Installs what it needs into ./.venv. Used verbatim by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release
if [ -d tests/fmpy ] && ls tests/fmpy/test_*.py >/dev/null 2>&1; then
  ./examples/build_fmus.sh
  .venv/bin/python -m pytest -q tests/fmpy
fi
