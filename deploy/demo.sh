#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the demo.
# Outputs land in build/demo/ (override with FRINGE_DEMO_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh >/dev/null
out="${FRINGE_DEMO_OUT:-build/demo}"
build/bin/fringe-demo --out "$out"
