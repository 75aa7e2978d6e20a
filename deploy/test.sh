#!/usr/bin/env bash
# Every test: installs what is missing, builds with warnings as errors, and
# runs the whole suite (unit, integration, browser, build-isolation, demo,
# deployment and benchmark smoke tests), then the same unit and integration
# suites under AddressSanitizer + UndefinedBehaviorSanitizer, the server's
# concurrency suites under ThreadSanitizer (deploy/sanitize.sh), and a short
# deterministic libFuzzer run (deploy/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh
(cd build && ctest --output-on-failure -j "$(nproc)" --timeout 600)
deploy/sanitize.sh asan tsan
deploy/fuzz.sh --runs 200000
