#!/usr/bin/env bash
# Fresh machine → FMUs built and a demo scene run from FMPy, writing examples/out/kinetic_demo.png.
set -euo pipefail
cd "$(dirname "$0")/.."
./examples/build_fmus.sh
.venv/bin/python examples/kinetic_demo.py "$@"
