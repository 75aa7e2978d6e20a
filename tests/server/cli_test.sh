#!/usr/bin/env bash
# The binaries end to end: fringe-server on an ephemeral loopback port and the
# fringe CLI against it - every subcommand, each documented exit code, and a
# clean drain on SIGTERM (the Python client's own tests: client/python/tests).
# Usage: cli_test.sh BIN_DIR EXAMPLES_DIR
set -uo pipefail
bin="$1"; examples="$2"
tmp="$(mktemp -d)"
server_pid=""; nodisk_pid=""
cleanup() {
  for p in $server_pid $nodisk_pid; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; [ -f "$tmp/server.log" ] && tail -20 "$tmp/server.log" >&2; exit 1; }
expect_rc() {  # expected rc, then the command
  local want="$1"; shift
  "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  [ "$rc" -eq "$want" ] || fail "$* exited $rc, want $want: $(cat "$tmp/err")"
}

"$bin/fringe-server" --listen 127.0.0.1:0 --port-file "$tmp/port" --cache-dir "$tmp/cache" \
  --http-listen 0 --http-port-file "$tmp/http-port" --max-pixels 100000 2>"$tmp/server.log" &
server_pid=$!
for _ in $(seq 100); do [ -s "$tmp/port" ] && [ -s "$tmp/http-port" ] && break; sleep 0.1; done
[ -s "$tmp/port" ] && [ -s "$tmp/http-port" ] || fail "server did not start"
export FRINGE_SERVER="127.0.0.1:$(cat "$tmp/port")"
http_port=$(cat "$tmp/http-port")

# A second server on ports in use fails at start with the reason, gRPC and
# HTTP alike, and announces nothing; malformed addresses fail before that.
second() {  # expected rc, expected words, then the flags
  local want="$1" words="$2"; shift 2
  timeout 20 "$bin/fringe-server" "$@" --port-file "$tmp/second-port" >"$tmp/second.log" 2>&1
  local rc=$?
  [ "$rc" -eq "$want" ] || fail "fringe-server $* exited $rc, want $want: $(cat "$tmp/second.log")"
  grep -q -- "$words" "$tmp/second.log" || fail "fringe-server $*: no '$words' in $(cat "$tmp/second.log")"
  ! grep -q "listening" "$tmp/second.log" || fail "fringe-server $* announced it was listening"
  [ ! -s "$tmp/second-port" ] || fail "fringe-server $* wrote a port file"
}
second 1 "fringe-server: --listen $FRINGE_SERVER: Address already in use" --listen "$FRINGE_SERVER"
second 1 "fringe-server: --http-listen 127.0.0.1:$http_port: Address already in use" \
  --listen 127.0.0.1:0 --http-listen "$http_port"
second 1 "Address already in use" --listen "$FRINGE_SERVER" --http-listen "$http_port"
second 2 "got '127.0.0.1:99999': the port is past 65535" --listen 127.0.0.1:99999
second 2 "--http-listen must be host:port.*got '8080x'" --listen 127.0.0.1:0 --http-listen 8080x
second 2 "got '127.0.0.1:': the port must be digits only" --listen 127.0.0.1:
# The limit refusals name (--max-window-samples had been named, not offered).
"$bin/fringe-server" --help | grep -q -- "--max-window-samples" || fail "no --max-window-samples flag"
# The first server still answers every request.
for _ in 1 2 3 4 5 6; do expect_rc 0 "$bin/fringe" health; done

expect_rc 0 "$bin/fringe" health
grep -q SERVING "$tmp/out" || fail "health did not say SERVING"
expect_rc 0 "$bin/fringe" render "$examples/slit.json" -o "$tmp/slit.exr" --json
grep -q '"method"' "$tmp/out" || fail "--json printed no metadata"
# (issue 20: the image's dimensions beside the metadata, as the README says)
grep -q '"width": 512, "height": 64, "channels": 1, "channelNames": \["Y"\]' "$tmp/out" \
  || fail "render --json: no width, height and channels: $(head -3 "$tmp/out")"
/usr/bin/python3 -c "import json, sys; m = json.load(open(sys.argv[1])); assert m['width'] == 512 and m['method']" "$tmp/out" \
  || fail "render --json is not one JSON object with width and method"
# The output is checked before the request (issue 20: a JPEG, a missing folder and a
# SPECTRAL PNG had been refused after the render, the PNG leaving a 0-byte file): no
# server is needed to be told.
expect_rc 9 "$bin/fringe" --server 127.0.0.1:1 render "$examples/slit.json" -o "$tmp/x.jpg"
grep -q "must be .exr, .tif, .tiff, .png or .f32, got .jpg" "$tmp/err" || fail "jpg: $(cat "$tmp/err")"
expect_rc 9 "$bin/fringe" --server 127.0.0.1:1 render "$examples/slit.json" -o "$tmp/missing/x.exr"
grep -q "does not exist" "$tmp/err" || fail "missing folder: $(cat "$tmp/err")"
expect_rc 9 "$bin/fringe" --server 127.0.0.1:1 rays "$examples/slit.json" -o "$tmp/rays.txt"
grep -q "must be .csv or .bin, got .txt" "$tmp/err" || fail "rays txt: $(cat "$tmp/err")"
sed 's/"output": "INTENSITY"/"output": "SPECTRAL"/' "$examples/slit.json" > "$tmp/spectral.json"
expect_rc 9 "$bin/fringe" --server 127.0.0.1:1 render "$tmp/spectral.json" -o "$tmp/spectral.png"
grep -q "SPECTRAL image has one channel per wavelength" "$tmp/err" || fail "spectral png: $(cat "$tmp/err")"
[ ! -e "$tmp/spectral.png" ] || fail "spectral png: a file was left"
expect_rc 0 "$bin/fringe" render "$tmp/spectral.json" -o "$tmp/spectral.exr"
ls -a "$tmp" | grep -q -- "^\.fringe-" && fail "a temporary image file was left"
# The render's EXR carries the sensor's axes (issue 20).
oiiotool --info -v "$tmp/slit.exr" > "$tmp/slit.info" 2>&1 || fail "render: unreadable EXR"
for attribute in sensorWidth sensorHeight xFirst xPitch yFirst yPitch; do
  grep -q "fringe:$attribute" "$tmp/slit.info" || fail "render EXR: no fringe:$attribute"
done
grep -Eq "fringe:xPitch: 7.8125e-0?6" "$tmp/slit.info" || fail "render EXR: xPitch is not 4 mm / 512: $(grep xPitch "$tmp/slit.info")"
# A mistyped command is named, with the nearest one (it had said "A subcommand is required").
expect_rc 2 "$bin/fringe" rendr "$examples/slit.json" -o "$tmp/x.exr"
grep -q 'unknown command "rendr"; did you mean "render"?' "$tmp/err" || fail "rendr: $(cat "$tmp/err")"
expect_rc 2 "$bin/fringe" --timeout 5 zzzzzz
grep -q 'unknown command "zzzzzz" (commands: render, sweep, plan' "$tmp/err" || fail "zzzzzz: $(cat "$tmp/err")"
expect_rc 0 "$bin/fringe" health --json
/usr/bin/python3 -c "import json, sys; h = json.load(open(sys.argv[1])); assert h['status'] == 'SERVING' and h['server']" "$tmp/out" \
  || fail "health --json: $(cat "$tmp/out")"
[ -s "$tmp/slit.exr" ] || fail "no EXR written"
# (issue 20) examples: the shipped scenes, compiled into the CLI (no server needed).
expect_rc 0 "$bin/fringe" --server 127.0.0.1:1 examples
[ "$(wc -l <"$tmp/out")" -eq "$(ls "$examples"/*.json | wc -l)" ] || fail "examples: $(cat "$tmp/out")"
grep -q "^slit  *A 0.1 mm slit" "$tmp/out" || fail "examples: no slit with its description"
expect_rc 0 "$bin/fringe" --server 127.0.0.1:1 examples slit
cmp -s "$tmp/out" "$examples/slit.json" || fail "examples slit is not examples/slit.json"
expect_rc 0 "$bin/fringe" examples talbot-binary-grating.json -o "$tmp/talbot.json"
cmp -s "$tmp/talbot.json" "$examples/talbot-binary-grating.json" || fail "examples -o"
expect_rc 2 "$bin/fringe" examples slitt
grep -q 'no example "slitt"; did you mean "slit"?' "$tmp/err" || fail "examples slitt: $(cat "$tmp/err")"
expect_rc 9 "$bin/fringe" examples slit -o "$tmp/slit.txt"
grep -q "must be .json, got .txt" "$tmp/err" || fail "examples -o .txt: $(cat "$tmp/err")"
# (issue 20) info: the limits in force, the methods, the tiers and access.
expect_rc 0 "$bin/fringe" info --json
/usr/bin/python3 - "$tmp/out" <<'PY' || fail "info --json: $(cat "$tmp/out")"
import json, sys
i = json.load(open(sys.argv[1]))
assert i["limits"]["maxPixels"] == "100000", i["limits"]
assert "RAYLEIGH_SOMMERFELD" in i["methods"] and i["methods"][0] == "AUTO", i["methods"]
assert [t["name"] for t in i["cacheTiers"]] == ["memory", "disk"], i["cacheTiers"]
assert all(t["available"] for t in i["cacheTiers"]), i["cacheTiers"]
assert i["authRequired"] is False and i["tls"] is False and i["http"] is True, i
PY
# (issue 20) A cache dir that cannot be written: the start-up line, gRPC health and
# /healthz say the disk tier is off and why; the server renders through.
"$bin/fringe-server" --listen 127.0.0.1:0 --port-file "$tmp/nodisk-port" --cache-dir /proc/nope \
  --http-listen 0 --http-port-file "$tmp/nodisk-http" 2>"$tmp/nodisk.log" &
nodisk_pid=$!
for _ in $(seq 100); do [ -s "$tmp/nodisk-port" ] && [ -s "$tmp/nodisk-http" ] && break; sleep 0.1; done
[ -s "$tmp/nodisk-http" ] || fail "server with --cache-dir /proc/nope did not start: $(cat "$tmp/nodisk.log")"
nodisk="127.0.0.1:$(cat "$tmp/nodisk-port")"
grep -q "disk OFF (--cache-dir /proc/nope: No such file or directory)" "$tmp/nodisk.log" \
  || fail "start-up line: $(grep listening "$tmp/nodisk.log")"
expect_rc 0 "$bin/fringe" --server "$nodisk" health
grep -q "SERVING $nodisk (disk tier NOT_SERVING)" "$tmp/out" || fail "health: $(cat "$tmp/out")"
expect_rc 0 "$bin/fringe" --server "$nodisk" health --json
grep -q '"disk": "NOT_SERVING"' "$tmp/out" || fail "health --json: $(cat "$tmp/out")"
/usr/bin/python3 - "http://127.0.0.1:$(cat "$tmp/nodisk-http")/healthz" <<'PY' || fail "/healthz without a disk tier"
import json, sys, urllib.request
h = json.load(urllib.request.urlopen(sys.argv[1], timeout=10))
assert h["status"] == "SERVING" and h["disk"] == "OFF" and "/proc/nope" in h["diskProblem"], h
PY
expect_rc 0 "$bin/fringe" --server "$nodisk" render "$examples/slit.json" -o "$tmp/nodisk.f32"
kill -TERM "$nodisk_pid"; wait "$nodisk_pid" 2>/dev/null
expect_rc 0 "$bin/fringe" render "$examples/slit.json" -o "$tmp/slit.png"
head -c 4 "$tmp/slit.png" | grep -q PNG || fail "not a PNG"
expect_rc 0 "$bin/fringe" rays "$examples/slit.json" -o "$tmp/rays.csv" --count 500
[ "$(head -1 "$tmp/rays.csv")" = "x,y,dirX,dirY,wavelength,weight" ] || fail "CSV header"
[ "$(wc -l <"$tmp/rays.csv")" -eq 501 ] || fail "--count 500 is exactly 500 rays (and a header)"
# A refused request (elements are not sampled) leaves the file as it was.
"$bin/fringe" rays "$examples/fig3-point-source-lens.json" -o "$tmp/rays.csv" >"$tmp/out" 2>"$tmp/err" \
  && fail "rays with elements should be refused"
grep -q UNIMPLEMENTED "$tmp/err" || fail "rays with elements: $(cat "$tmp/err")"
[ "$(wc -l <"$tmp/rays.csv")" -eq 501 ] || fail "a refused request clobbered the earlier rays"
[ ! -e "$tmp/rays.csv.part" ] || fail "a refused request left rays.csv.part"
# The binary form, streamed in batches of the server's choosing: the head,
# the count, then six whole columns of float64; the same rays as the CSV.
expect_rc 0 "$bin/fringe" rays "$examples/slit.json" -o "$tmp/rays.bin" --count 500 --json
[ "$(head -c 6 "$tmp/rays.bin")" = "FRAYS1" ] || fail "binary rays: no FRAYS1 head"
[ "$(stat -c %s "$tmp/rays.bin")" -eq $((16 + 6 * 8 * 500)) ] || fail "binary rays: wrong size"
grep -q '"binnedError"' "$tmp/out" || fail "rays --json: no binnedError"
# How many rays, how much, and why, before they are written (issue 20).
grep -q "fringe: 500 rays, about 0.024 MB of binary: as --count asked" "$tmp/err" \
  || fail "rays: the count was not announced: $(cat "$tmp/err")"
first_x=$(od -A n -t f8 -j 16 -N 8 "$tmp/rays.bin" | tr -d ' ')
csv_x=$(sed -n 2p "$tmp/rays.csv" | cut -d, -f1)
/usr/bin/python3 -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(abs(a - b) > 1e-12 + 1e-8 * abs(b))" "$first_x" "$csv_x" \
  || fail "binary rays: first x $first_x, CSV $csv_x"
# The dry run: the plan in words, and as JSON, without rendering.
expect_rc 0 "$bin/fringe" plan "$examples/fig8-rect-psf-near.json"
grep -q "^ANGULAR_SPECTRUM, 2D" "$tmp/out" || fail "plan: not the planned method: $(head -1 "$tmp/out")"
grep -q "pass: the 2D field by ANGULAR_SPECTRUM at samplingFactor 0.25" "$tmp/out" || fail "plan: the ladder's check pass is missing"
grep -q "error budget" "$tmp/out" || fail "plan: no error budget"
expect_rc 0 "$bin/fringe" plan "$examples/slit.json" --json
grep -q '"predictedSeconds"' "$tmp/out" || fail "plan --json: no predictedSeconds"
grep -q '"errorBudget"' "$tmp/out" || fail "plan --json: no errorBudget"
expect_rc 3 "$bin/fringe" plan "$tmp/missing.json"
expect_rc 0 "$bin/fringe" wdf "$examples/talbot-binary-grating.json" -o "$tmp/wdf.png"
head -c 4 "$tmp/wdf.png" | grep -q PNG || fail "wdf: not a PNG"
# The 4D WDF (issue 17): the paper's Figure 7 tiles as PNG; as EXR, the
# tiles' floats with the four axes as attributes.
expect_rc 0 "$bin/fringe" wdf "$examples/fig7-rotating-beam.json" --4d --samples 12 -o "$tmp/wdf4d.png"
head -c 4 "$tmp/wdf4d.png" | grep -q PNG || fail "wdf --4d: not a PNG"
expect_rc 0 "$bin/fringe" wdf "$examples/fig7-rotating-beam.json" --4d --samples 12 --samples-y 8 -o "$tmp/wdf4d.exr"
oiiotool --info -v "$tmp/wdf4d.exr" >"$tmp/wdf4d.info" 2>&1 || fail "wdf --4d: unreadable EXR"
grep -Eq "144 x +64," "$tmp/wdf4d.info" || fail "wdf --4d: the EXR is not 12 x 8 tiles of 12 x 8: $(head -1 "$tmp/wdf4d.info")"
for axis in xPitch yPitch uPitch vPitch samplesV; do
  grep -q "fringe:$axis" "$tmp/wdf4d.info" || fail "wdf --4d: the EXR lacks fringe:$axis"
done
# The WDF at the sensor (Figure 3b): its picture; its floats over the 3.5 MiB
# a reply carries are refused naming the limit.
expect_rc 0 "$bin/fringe" wdf "$examples/slit.json" --at-sensor -o "$tmp/wdf-sensor.png" --json
/usr/bin/python3 -c "import json, sys; w = json.load(open(sys.argv[1])); assert all(k in w for k in ('samplesX', 'xOrigin', 'xPitch', 'samplesU', 'uOrigin', 'uPitch', 'method'))" "$tmp/out" \
  || fail "wdf --json: not one JSON object with its axes: $(head -3 "$tmp/out")"
grep -q "at the sensor" "$tmp/out" || fail "wdf --at-sensor: the reason does not say so"
head -c 4 "$tmp/wdf-sensor.png" | grep -q PNG || fail "wdf --at-sensor: not a PNG"
# In 4D at the sensor: a far sensor's cells carry its directions; the
# shipped fig5 scene (10 mm at 0.5 m) needs more than 24 and is refused
# naming the samples.
cat > "$tmp/far-disk.json" <<'JSON'
{"grating": {"circularAperture": {"diameter": 1.2e-4}}, "distance": 0.5,
 "sensor": {"width": 1.2e-3, "height": 1.2e-3, "pixelsX": 16, "pixelsY": 16}}
JSON
expect_rc 0 "$bin/fringe" wdf "$tmp/far-disk.json" --4d --at-sensor --samples 16 -o "$tmp/wdf4d-sensor.png" --json
grep -q "at the sensor" "$tmp/out" || fail "wdf --4d --at-sensor: the reason does not say so"
head -c 4 "$tmp/wdf4d-sensor.png" | grep -q PNG || fail "wdf --4d --at-sensor: not a PNG"
expect_rc 5 "$bin/fringe" wdf "$examples/fig5-young-pinholes-paraxial.json" --4d --at-sensor -o "$tmp/x.png"
grep -qE "use at least|would need [0-9]+ samples" "$tmp/err" || fail "wdf --4d --at-sensor coarse: $(cat "$tmp/err")"
expect_rc 6 "$bin/fringe" wdf "$examples/slit.json" --at-sensor -o "$tmp/wdf-sensor.exr"
grep -q "3.5 MiB" "$tmp/err" || fail "wdf --at-sensor floats: $(cat "$tmp/err")"
expect_rc 5 "$bin/fringe" wdf "$examples/slit.json" --4d -o "$tmp/wdf4d-slit.png"
grep -q "bounded along x and y" "$tmp/err" || fail "wdf --4d of a slit: $(cat "$tmp/err")"
expect_rc 0 "$bin/fringe" cache stats
grep -q '"tiers"' "$tmp/out" || fail "cache stats"

# Image masks from PNG files (amplitudeFile / phaseFile, relative to the
# scene): each renders as its built-in twin, within the scene's tolerance.
mkdir -p "$tmp/masks"
cases=$("$bin/fringe_mask_fixtures" "$tmp/masks") || fail "mask fixtures"
[ "$cases" -ge 4 ] || fail "only $cases mask cases"
for k in $(seq 0 $((cases - 1))); do
  expect_rc 0 "$bin/fringe" render "$tmp/masks/mask-$k.json" -o "$tmp/masks/mask-$k.f32"
  expect_rc 0 "$bin/fringe" render "$tmp/masks/twin-$k.json" -o "$tmp/masks/twin-$k.f32"
  /usr/bin/python3 - "$tmp/masks/mask-$k.f32" "$tmp/masks/twin-$k.f32" <<'PY' || fail "mask case $k differs from its twin"
import sys, numpy as np
a, b = (np.fromfile(p, dtype=np.float32).astype(float) for p in sys.argv[1:3])
e = np.linalg.norm(a - b) / np.linalg.norm(b) if a.size == b.size and a.size == 64 * 64 else 1
print(f"mask case: relative L2 {e:.2e}")
sys.exit(0 if e < 0.01 else 1)
PY
done
sed 's/mask-0-amplitude.png/missing.png/' "$tmp/masks/mask-0.json" >"$tmp/masks/missing.json"
expect_rc 3 "$bin/fringe" render "$tmp/masks/missing.json" -o "$tmp/x.exr"
grep -q "cannot read grating.image.amplitudeFile .*missing.png" "$tmp/err" || fail "missing PNG: $(cat "$tmp/err")"
printf 'not a png' >"$tmp/masks/mask-0-amplitude.png"
expect_rc 5 "$bin/fringe" render "$tmp/masks/mask-0.json" -o "$tmp/x.exr"
grep -q "grating.image.amplitude must be PNG bytes" "$tmp/err" || fail "bad PNG: $(cat "$tmp/err")"

# A WDF asked for by name over --max-wdf-bytes is made in blocks of rows, not
# refused: the response says how many rows a block held and its bytes (at
# most a quarter of the limit), and the image equals the held band's.
cat >"$tmp/blocks.json" <<'EOF'
{ "grating": { "amplitudeGrating": { "period": 10e-6, "dutyCycle": 0.5, "width": 1e-3 } },
  "spectrum": { "wavelengths": [4.5e-7, 6.5e-7] }, "distance": 0.02,
  "sensor": { "width": 3.2e-3, "pixelsX": 400 }, "method": "WDF", "output": "INTENSITY" }
EOF
timeout 60 "$bin/fringe-server" --listen 127.0.0.1:0 --port-file "$tmp/small-port" \
  --max-wdf-bytes 240000000 2>"$tmp/small.log" &
small_pid=$!
for _ in $(seq 100); do [ -s "$tmp/small-port" ] && break; sleep 0.1; done
expect_rc 0 "$bin/fringe" --server "127.0.0.1:$(cat "$tmp/small-port")" --json render \
  "$tmp/blocks.json" -o "$tmp/blocks.f32"
kill -TERM "$small_pid"; wait "$small_pid"
cp "$tmp/out" "$tmp/blocks-meta.json"
expect_rc 0 "$bin/fringe" render "$tmp/blocks.json" -o "$tmp/held.f32"
/usr/bin/python3 - "$tmp/blocks-meta.json" "$tmp/blocks.f32" "$tmp/held.f32" <<'EOF' || fail "WDF in blocks"
import json, struct, sys
m = json.load(open(sys.argv[1]))["sampling"]
rows, size = m.get("wdfRowsPerBlock", 0), int(m.get("wdfBytes", 0))
assert 0 < rows < 1440 and 0 < size <= 240000000 // 4, m
a, b = (struct.unpack("<400f", open(p, "rb").read()) for p in sys.argv[2:])
num = sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5
assert num <= 1e-5 * sum(y * y for y in b) ** 0.5, num
EOF

# Exit codes.
expect_rc 2 "$bin/fringe"
expect_rc 2 "$bin/fringe" render
expect_rc 3 "$bin/fringe" render "$tmp/missing.json" -o "$tmp/x.exr"
echo '{"grating": ' >"$tmp/broken.json"
expect_rc 3 "$bin/fringe" render "$tmp/broken.json" -o "$tmp/x.exr"
grep -q "is not a valid scene: invalid JSON: " "$tmp/err" || fail "broken JSON: $(cat "$tmp/err")"
# (issue 20) Parse errors in the user's words: the values listed, the field as written.
echo '{"grating": {"slit": {"width": 1e-4}}, "method": "MAGIC"}' >"$tmp/magic.json"
expect_rc 3 "$bin/fringe" render "$tmp/magic.json" -o "$tmp/x.exr"
grep -q 'method must be "AUTO", "WDF", "FRESNEL", "ANGULAR_SPECTRUM", "RAYLEIGH_SOMMERFELD" or "FRAUNHOFER", got "MAGIC"' \
  "$tmp/err" || fail "MAGIC: $(cat "$tmp/err")"
echo '{"grating": {"hexAperture": {"width": 1e-4}}}' >"$tmp/hex.json"
expect_rc 3 "$bin/fringe" plan "$tmp/hex.json"
grep -q 'grating has no field "hexAperture" (the kinds of grating: rectAperture' "$tmp/err" \
  || fail "hexAperture: $(cat "$tmp/err")"
echo '{"grating": {"slit": {"width": 1e-4}}, "distance": 0.1, "sensor": {"width": 1e-3}}' >"$tmp/bad.json"
expect_rc 5 "$bin/fringe" render "$tmp/bad.json" -o "$tmp/x.exr"
grep -q "sensor.pixelsX must be 1..16384, got 0" "$tmp/err" || fail "message: $(cat "$tmp/err")"
echo '{"grating": {"slit": {"width": 1e-4}}, "distance": 0.1,
  "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 1000, "pixelsY": 1000}}' >"$tmp/big.json"
expect_rc 6 "$bin/fringe" render "$tmp/big.json" -o "$tmp/x.exr"
grep -q "max-pixels" "$tmp/err" || fail "limit not named: $(cat "$tmp/err")"
expect_rc 9 "$bin/fringe" render "$examples/slit.json" -o "$tmp/x.bmp"
expect_rc 4 "$bin/fringe" --server 127.0.0.1:1 --timeout 3 health

# (issue 19) sweep: the Talbot carpet example to EXR with its axes, and to
# PNG; a range from the command line; a 2D stack; bad ranges refused.
expect_rc 0 "$bin/fringe" sweep "$examples/sweeps/talbot-carpet.json" -o "$tmp/carpet.exr"
oiiotool --info -v "$tmp/carpet.exr" >"$tmp/carpet.txt"
grep -q "512 x  256" "$tmp/carpet.txt" || fail "carpet size: $(cat "$tmp/carpet.txt")"
grep -q 'fringe:sweepField: "distance"' "$tmp/carpet.txt" || fail "carpet axes: $(cat "$tmp/carpet.txt")"
grep -q 'fringe:sweepMethod: "ANGULAR_SPECTRUM"' "$tmp/carpet.txt" || fail "carpet method"
expect_rc 0 "$bin/fringe" sweep "$examples/talbot-binary-grating.json" --distance 1e-3:2e-3:4 -o "$tmp/wdf-carpet.png"
[ -s "$tmp/wdf-carpet.png" ] || fail "no WDF carpet PNG"
echo '{"grating": {"circularAperture": {"diameter": 2e-4}}, "distance": 0.05,
  "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 16, "pixelsY": 16}}' >"$tmp/disk.json"
expect_rc 0 "$bin/fringe" sweep "$tmp/disk.json" --distance 0.05:0.1:3 -o "$tmp/stack.exr"
oiiotool --info -v "$tmp/stack.exr" >"$tmp/stack.txt"
grep -q "oiio:subimages: 3" "$tmp/stack.txt" || fail "stack: $(cat "$tmp/stack.txt")"
expect_rc 0 "$bin/fringe" sweep "$tmp/disk.json" --distance 0.05:0.1:3 -o "$tmp/planes/"
[ -s "$tmp/planes/plane-0002.png" ] || fail "no PNG folder"
expect_rc 5 "$bin/fringe" sweep "$examples/slit.json" --distance 0.2:0.05:4 -o "$tmp/x.exr"
grep -q "axis.last must be >= axis.first" "$tmp/err" || fail "reversed: $(cat "$tmp/err")"
expect_rc 5 "$bin/fringe" sweep "$examples/slit.json" --distance 0.05:0.2:99999 -o "$tmp/x.exr"
grep -q "axis.count must be 1..4096, got 99999" "$tmp/err" || fail "count: $(cat "$tmp/err")"
expect_rc 2 "$bin/fringe" sweep "$examples/slit.json" --distance 0.05:nan -o "$tmp/x.exr"
expect_rc 2 "$bin/fringe" sweep "$examples/slit.json" -o "$tmp/x.exr"
expect_rc 2 "$bin/fringe" sweep "$examples/slit.json" --distance 0.05:0.2:4
expect_rc 0 "$bin/fringe" sweep "$examples/sweeps/talbot-carpet.json" --plan
grep -q "^method: ANGULAR_SPECTRUM" "$tmp/out" && grep -q "^shared: the grating's field and its angular spectrum" "$tmp/out" \
  || fail "sweep --plan: $(cat "$tmp/out")"

# SIGTERM drains and exits 0.
kill -TERM "$server_pid"
wait "$server_pid"; rc=$?
server_pid=""
[ "$rc" -eq 0 ] || fail "server exited $rc on SIGTERM"
grep -q "stopped" "$tmp/server.log" || fail "no clean stop in the log"
[ -s "$tmp/cache/fftw.wisdom" ] || fail "no FFTW wisdom saved beside the cache"
head -c 40 "$tmp/cache/fftw.wisdom" | grep -q fftw || fail "fftw.wisdom is not FFTW wisdom"
echo "cli_test: ok"
