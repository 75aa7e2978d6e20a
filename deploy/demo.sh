#!/usr/bin/env bash
# The main job: installs what is missing, builds, starts fringe-server on
# loopback (ephemeral gRPC and HTTP ports, its WDF cache in the output
# folder), renders every example scene through the client, fetches the
# dashboard, /healthz and /metrics over HTTP, and stops the server.
# FRINGE_DEMO_KEEP=1 keeps the server running for the dashboard until Ctrl-C.
# Outputs land in build/demo/ (override with FRINGE_DEMO_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh >/dev/null
out="$(realpath -m "${FRINGE_DEMO_OUT:-build/demo}")"
mkdir -p "$out/scenes"

# The core's own pictures (phase space, 4D tiles, profiles).
build/bin/fringe-demo --out "$out/core" >/dev/null

port_file="$out/server.port"
http_port_file="$out/http.port"
rm -f "$port_file" "$http_port_file"
build/bin/fringe-server --listen 127.0.0.1:0 --port-file "$port_file" \
  --http-listen 127.0.0.1:0 --http-port-file "$http_port_file" \
  --cache-dir "$out/cache" 2>"$out/server.log" &
server=$!
trap 'kill -TERM $server 2>/dev/null; wait $server 2>/dev/null || true' EXIT
for _ in $(seq 100); do [ -s "$port_file" ] && break; sleep 0.1; done
[ -s "$port_file" ] || { echo "demo: fringe-server did not start (see $out/server.log)" >&2; exit 1; }
export FRINGE_SERVER="127.0.0.1:$(cat "$port_file")"
build/bin/fringe health >/dev/null

for scene in examples/*.json; do
  name="$(basename "$scene" .json)"
  build/bin/fringe render "$scene" -o "$out/scenes/$name.exr" --json >"$out/scenes/$name.json" 2>/dev/null
  build/bin/fringe render "$scene" -o "$out/scenes/$name.png" 2>/dev/null
  method=$(sed -n 's/^ "method": "\(.*\)",/\1/p' "$out/scenes/$name.json")
  dimension=$(sed -n 's/^ "dimension": "\(.*\)",/\1/p' "$out/scenes/$name.json")
  printf '  %-34s %-18s %s\n' "$name" "${method:-AUTO}" "$dimension"
done
build/bin/fringe wdf examples/talbot-binary-grating.json -o "$out/scenes/talbot-wdf.png" 2>/dev/null
build/bin/fringe rays examples/slit.json -o "$out/scenes/slit-rays.csv" --count 20000 2>/dev/null
# A sweep (issue 19): the Talbot carpet, 256 planes from one angular spectrum.
for sweep in examples/sweeps/*.json; do
  name="$(basename "$sweep" .json)"
  build/bin/fringe sweep "$sweep" -o "$out/scenes/$name.exr" 2>/dev/null
  build/bin/fringe sweep "$sweep" -o "$out/scenes/$name.png" 2>/dev/null
  printf '  %-34s %s\n' "$name" "sweep"
done
# The Python client as installed (import fringe): Figure 8's three depths
# side by side, and a slit against its closed form.
mkdir -p "$out/python"
/usr/bin/python3 examples/python/figure8.py -o "$out/python/figure8.png" >/dev/null
/usr/bin/python3 examples/python/slit_closed_form.py -o "$out/python/slit.png" --check |
  sed 's/^/  python: /'
build/bin/fringe cache stats >"$out/cache-stats.json"
http="http://127.0.0.1:$(cat "$http_port_file")"
/usr/bin/python3 - "$http" "$out" <<'PY'
import sys, urllib.request
base, out = sys.argv[1], sys.argv[2]
for path, name in (("/", "dashboard.html"), ("/healthz", "healthz.json"), ("/metrics", "metrics.txt")):
    with urllib.request.urlopen(base + path, timeout=30) as r:
        open(f"{out}/{name}", "wb").write(r.read())
PY
grep -q '"SERVING"' "$out/healthz.json" || { echo "demo: /healthz is not SERVING" >&2; exit 1; }
echo "demo: rendered $(ls examples/*.json | wc -l) scenes through fringe-server at $FRINGE_SERVER"
echo "demo: dashboard at $http/ ($(grep -c '^fringe_' "$out/metrics.txt") metric samples at $http/metrics)"
echo "demo: outputs in $out (scenes/*.png|exr|json, python/, core/, cache-stats.json, metrics.txt)"
if [ "${FRINGE_DEMO_KEEP:-0}" = 1 ]; then
  echo "demo: serving until Ctrl-C"
  wait $server
fi
