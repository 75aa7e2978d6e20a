#!/usr/bin/env bash
# Installs everything Fringe needs to build, test and run: Debian's packages,
# then the browser test's npm package (playwright-core, which drives Debian's
# chromium; it downloads no browser).
# Idempotent: prints nothing and touches nothing when all are present.
# Usage: deploy/install-deps.sh            (needs root, or sudo, for packages)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # core
  libfftw3-dev libeigen3-dev
  # images
  libopenimageio-dev openimageio-tools
  # the figures' text (carpet PNGs: axes, labels, colour bar)
  fonts-dejavu-core
  # service: gRPC, the HTTP gateway, metrics, TLS and tokens, the redis tier
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libspdlog-dev libcli11-dev zlib1g-dev libcpp-httplib-dev prometheus-cpp-dev libssl-dev
  libhiredis-dev redis-server openssl
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev clang libclang-rt-14-dev
  python3 python3-numpy python3-matplotlib python3-grpcio python3-protobuf
  # the Python client: installed offline with Debian's pip and setuptools; its tests
  python3-pip python3-setuptools python3-pytest
  # the dashboard's browser test; the deployment files' offline checks
  chromium python3-yaml
)
# Node.js and npm: Debian's, unless a Node.js (with its npm) is already here.
command -v node >/dev/null && command -v npm >/dev/null || packages+=(nodejs npm)
# kubectl (for `kubectl kustomize`): Debian's kubernetes-client, unless one is here.
command -v kubectl >/dev/null || packages+=(kubernetes-client)
# systemd-analyze (to verify the unit): Debian's systemd, unless it is here.
command -v systemd-analyze >/dev/null || packages+=(systemd)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo=sudo
  fi
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The browser test's npm packages, exactly as locked.
if [ ! -f tests/web/node_modules/playwright-core/package.json ]; then
  echo "install-deps: npm ci in tests/web (playwright-core)" >&2
  npm ci --prefix tests/web --no-audit --no-fund --loglevel=error >/dev/null
fi
