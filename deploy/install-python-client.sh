#!/usr/bin/env bash
# Installs the Python client (import fringe) that deploy/build.sh assembled
# in build/python/, into Debian's python3, offline: pip and setuptools from
# Debian, no package index, no build isolation, no dependencies fetched
# (python3-grpcio, python3-protobuf and python3-numpy are Debian's).
# As root it goes to /usr/local (every user's python3); otherwise to the
# user's site-packages. Silent when the installed one is already this build's.
# Usage: deploy/install-python-client.sh [BUILD_DIR]
set -euo pipefail
build="$(realpath -m "${1:-$(dirname "$0")/../build}")"  # relative to the caller
cd "$(dirname "$0")/.."
pkg="$build/python"
py=/usr/bin/python3
[ -f "$pkg/pyproject.toml" ] && [ -f "$pkg/fringe/v1/fringe_pb2.py" ] ||
  { echo "install-python-client: $pkg is not built: run deploy/build.sh" >&2; exit 1; }
where=()
[ "$(id -u)" -eq 0 ] || where=(--user)
# The installed copy is current when its files equal the build's (a change
# to pyproject.toml alone is not seen: its dependencies are Debian's).
installed="$(cd / && "$py" -c 'import fringe, os; print(os.path.dirname(fringe.__file__))' 2>/dev/null || true)"
if [ -n "$installed" ] && [ "$installed" != "$(cd "$pkg/fringe" && pwd)" ] &&
   diff -rq -x __pycache__ "$pkg/fringe" "$installed" >/dev/null 2>&1; then
  exit 0
fi
# setuptools builds in the source tree: a copy keeps build/python clean.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp -r "$pkg/pyproject.toml" "$pkg/fringe" "$work/"
find "$work" -name __pycache__ -prune -exec rm -rf {} +
"$py" -m pip install --quiet --no-index --no-deps --no-build-isolation --no-cache-dir \
  --break-system-packages --upgrade "${where[@]}" "$work" 2>"$work/pip.log" ||
  { cat "$work/pip.log" >&2; echo "install-python-client: pip failed" >&2; exit 1; }
# Check it from outside the tree, as a notebook would import it.
(cd / && "$py" -c 'import fringe, sys; sys.exit(0 if fringe.__version__ else 1)') ||
  { echo "install-python-client: the installed package does not import" >&2; exit 1; }
echo "install-python-client: fringe $(cd / && "$py" -c 'import fringe; print(fringe.__version__, "in", fringe.__file__.rsplit("/", 2)[0])')" >&2
