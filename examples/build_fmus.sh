#!/usr/bin/env bash
# Builds the FMU library, packages fmu/*.fmu, and makes the local Python venv (.venv) with FMPy,
# pytest, numpy and matplotlib. Safe to rerun.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --lib
cargo run --release --quiet --bin package_fmus
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
if ! .venv/bin/python -c "import fmpy, pytest, numpy, matplotlib" 2>/dev/null; then
  .venv/bin/pip install --quiet --upgrade pip
  .venv/bin/pip install --quiet -r tests/fmpy/requirements.txt
fi
