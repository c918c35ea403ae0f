#!/usr/bin/env bash
# Builds the FMU library, packages fmu/*.fmu, and makes the local Python venv (.venv) with what
# tests/fmpy/requirements.txt lists (FMPy, pytest, numpy, matplotlib, psutil, dask distributed).
# Safe to rerun: installs again whenever requirements.txt changed since the last install (a stamp
# in .venv) or one of its packages does not import.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --lib
cargo run --release --quiet --bin package_fmus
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
