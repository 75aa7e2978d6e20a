#!/usr/bin/env bash
# Configures and builds Fringe into build/ (binaries in build/bin/).
# Usage: deploy/build.sh [extra cmake -D options]
set -euo pipefail
cd "$(dirname "$0")/.."
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DFRINGE_WERROR=ON "$@" >/dev/null
else
  cmake -S . -B build -DFRINGE_WERROR=ON "$@" >/dev/null
fi
cmake --build build -j "$(nproc)"
# The Python client into Debian's python3 (silent when it is current).
deploy/install-python-client.sh build
