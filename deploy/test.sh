#!/usr/bin/env bash
# Every test: installs what is missing, builds with warnings as errors, and
# runs the whole suite (unit, build-isolation, demo and benchmark smoke tests).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh
cd build
ctest --output-on-failure -j "$(nproc)" --timeout 600
