#!/usr/bin/env bash
# Load and faults against a real fringe-server on loopback (issue 9):
# - load: `fringe bench` drives many concurrent clients with mixed scenes for
#   a bounded time against a server with 2 render slots: no errors but the
#   expected RESOURCE_EXHAUSTED, the server's memory stays bounded (its RSS
#   sampled throughout), throughput and latency percentiles reported;
# - a client that disconnects mid-stream and one that never reads its
#   stream: the slot comes back, memory stays bounded, others are served;
# - SIGKILL while the disk cache is being written, then a restart: no torn
#   entry is served, the results are the reference's;
# - a full disk (a file-size limit) and an unusable cache dir: renders go on.
# Usage: load_test.sh BIN_DIR EXAMPLES_DIR PYTHON_PACKAGE_DIR (build/python: fringe.v1's stubs)
set -uo pipefail
bin="$1"; examples="$2"; stubs="$3"
tmp="$(mktemp -d)"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; tail -5 "$tmp"/*.log >&2 2>/dev/null; exit 1; }
py() { PYTHONPATH="$stubs" /usr/bin/python3 - "$@"; }
rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }

start_server() {  # name, then extra flags; sets pid and addr
  local name="$1"; shift
  rm -f "$tmp/$name.port"
  "$bin/fringe-server" --listen 127.0.0.1:0 --port-file "$tmp/$name.port" "$@" 2>>"$tmp/$name.log" &
  pid=$!
  pids+=("$pid")
  for _ in $(seq 200); do [ -s "$tmp/$name.port" ] && break; sleep 0.05; done
  [ -s "$tmp/$name.port" ] || fail "server $name did not start"
  addr="127.0.0.1:$(cat "$tmp/$name.port")"
}

# --- load --------------------------------------------------------------------
start_server load --max-concurrent-renders 2 --cache-bytes $((64 << 20)) \
  --max-wdf-bytes $((256 << 20)) --threads 1
server=$pid
scenes=("$examples/slit.json" "$examples/talbot-binary-grating.json"
        "$examples/fig8-rect-psf-mid.json" "$examples/double-slit-extended-source.json")
peak=0
( while kill -0 "$server" 2>/dev/null; do rss_kb "$server"; sleep 0.2; done ) >"$tmp/rss" &
sampler=$!
"$bin/fringe" --server "$addr" bench "${scenes[@]}" --clients 12 --seconds 12 \
  >"$tmp/bench.json" 2>"$tmp/bench.err" || fail "bench: $(cat "$tmp/bench.err")"
peak=$(sort -n "$tmp/rss" | tail -1)
py "$tmp/bench.json" "$peak" <<'PY' || fail "load report: $(cat "$tmp/bench.json")"
import json, sys
r = json.load(open(sys.argv[1])); peak_mb = int(sys.argv[2]) / 1024
ok, busy = r["outcomes"].get("OK", 0), r["outcomes"].get("RESOURCE_EXHAUSTED", 0)
print(f"load: {r['calls']} calls in {r['seconds']:.1f} s, {r['rendersPerSecond']:.1f} renders/s, "
      f"p50 {r['latencyMs']['p50']:.0f} ms, p90 {r['latencyMs']['p90']:.0f} ms, "
      f"p99 {r['latencyMs']['p99']:.0f} ms; {busy} RESOURCE_EXHAUSTED; server peak RSS {peak_mb:.0f} MiB")
assert r["unexpected"] == 0, "unexpected errors"
assert ok > 0, "no render completed"
assert busy > 0, "12 clients on 2 slots never saw RESOURCE_EXHAUSTED"
assert peak_mb < 1536, f"server RSS {peak_mb:.0f} MiB over 1.5 GiB"
PY
"$bin/fringe" --server "$addr" health >/dev/null || fail "not healthy after the load"
kill -TERM "$server"; wait "$server" 2>/dev/null

# --- a client that goes away mid-stream, and one that never reads -------------
# (Four slots: a cancelled render holds its slot until its next stage.)
start_server streams --max-concurrent-renders 4 --threads 1
server=$pid
before=$(rss_kb "$server")
py "$addr" "$examples/fig8-rect-psf-mid.json" <<'PY' || fail "disconnect / slow-reader clients"
import json, sys, threading, time
import grpc
from fringe.v1 import fringe_pb2, fringe_pb2_grpc
from google.protobuf import json_format
addr, path = sys.argv[1], sys.argv[2]
scene = json_format.Parse(open(path).read(), fringe_pb2.Scene())
scene.sensor.pixels_x = scene.sensor.pixels_y = 2048   # 16 MiB of floats: 16 chunks
scene.method = fringe_pb2.FRESNEL
# Disconnects after the first message.
ch = grpc.insecure_channel(addr)
stream = fringe_pb2_grpc.RendererStub(ch).Render(fringe_pb2.RenderRequest(scene=scene))
next(stream)
stream.cancel(); ch.close()
# Never reads past the first message, for 5 s, while another client is served.
slow_ch = grpc.insecure_channel(addr)
slow = fringe_pb2_grpc.RendererStub(slow_ch).Render(fringe_pb2.RenderRequest(scene=scene))
next(slow)
small = json_format.Parse(open(path).read(), fringe_pb2.Scene())
t0 = time.time()
served = list(fringe_pb2_grpc.RendererStub(grpc.insecure_channel(addr)).Render(
    fringe_pb2.RenderRequest(scene=small), timeout=60))
assert any(r.HasField("result") for r in served), "another client was not served"
time.sleep(5)
slow.cancel(); slow_ch.close()
print(f"faults: a disconnecting and a stalled reader; another client served in {time.time() - t0:.1f} s")
PY
sleep 1
after=$(rss_kb "$server")
[ $(( (after - before) / 1024 )) -lt 300 ] || fail "RSS grew by $(( (after - before) / 1024 )) MiB around the stalled reader"
"$bin/fringe" --server "$addr" render "$examples/slit.json" -o "$tmp/after.f32" 2>"$tmp/err" ||
  fail "slots did not come back: $(cat "$tmp/err")"
kill -TERM "$server"; wait "$server" 2>/dev/null

# --- soak: RSS reaches a plateau ---------------------------------------------
# (issue 20) Hundreds of mixed renders (1D, separable, 2D FRESNEL and
# ANGULAR_SPECTRUM, WDF, colour), four at a time, in windows: after the
# second the server's RSS no longer grows. Per-thread scratch windows and
# glibc's raised mmap threshold had taken it 519 -> 749 -> 813 MiB here.
# The pools small (their idle windows would otherwise be whichever the last
# renders gave back: up to 256 MiB of noise in an RSS read between windows).
start_server soak --cache-bytes $((64 << 20)) --max-concurrent-renders 4 --scratch-bytes $((32 << 20))
# A 2D FRESNEL render with a 130 MB window beside the examples (the phase
# mask's 800 MB pass takes 16 s: left out).
cat >"$tmp/wide-window.json" <<'EOF'
{"grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.005, "method": "FRESNEL",
 "sensor": {"width": 3e-3, "height": 3e-3, "pixelsX": 128, "pixelsY": 128}}
EOF
mix=("$tmp/wide-window.json")
for f in "$examples"/*.json; do
  case "$(basename "$f")" in fig10-phase-mask-colour.json) ;; *) mix+=("$f") ;; esac
done
soak=()
for window in 1 2 3 4 5; do
  "$bin/fringe" --server "$addr" bench "${mix[@]}" --clients 4 --seconds 6 \
    >"$tmp/soak$window.json" 2>"$tmp/soak.err" || fail "soak bench: $(cat "$tmp/soak.err")"
  soak+=("$(rss_kb "$pid")")  # between windows: what the idle server holds
done
py "${soak[@]}" "$tmp"/soak?.json <<'PY' || fail "soak: RSS did not reach a plateau"
import json, sys
rss = [int(v) / 1024 for v in sys.argv[1:6]]
reports = [json.load(open(f)) for f in sys.argv[6:]]
calls = sum(r["outcomes"].get("OK", 0) for r in reports)
print(f"soak: {calls} renders; RSS after each window {', '.join(f'{r:.0f}' for r in rss)} MiB")
assert all(r["unexpected"] == 0 for r in reports), "unexpected errors in the soak"
assert calls >= 100, f"only {calls} renders"
settled = max(rss[:2])  # (the first windows meet every size)
growth = max(rss[2:]) - settled
# (The old per-thread windows grew it 106 MiB here; a loaded machine's
# extra malloc arenas have added up to 32 MiB to the pooled code's.)
assert growth < 64, f"RSS grew {growth:.0f} MiB past the first two windows"
PY
kill -TERM "$pid"; wait "$pid" 2>/dev/null

# --- SIGKILL while the disk cache is written, then a restart -----------------
scene="$examples/talbot-binary-grating.json"
start_server ref
"$bin/fringe" --server "$addr" render "$scene" -o "$tmp/ref.f32" 2>/dev/null || fail "reference render"
kill -TERM "$pid"; wait "$pid" 2>/dev/null
for delay in 0.05 0.1 0.2 0.3 0.5; do
  rm -rf "$tmp/cache"
  start_server killed --cache-dir "$tmp/cache"
  "$bin/fringe" --server "$addr" render "$scene" -o "$tmp/x.f32" >/dev/null 2>&1 &
  client=$!
  sleep "$delay"
  kill -KILL "$pid"; wait "$pid" 2>/dev/null; wait "$client" 2>/dev/null
  start_server restarted --cache-dir "$tmp/cache"
  "$bin/fringe" --server "$addr" render "$scene" -o "$tmp/y.f32" 2>"$tmp/err" ||
    fail "render after SIGKILL at $delay s: $(cat "$tmp/err")"
  cmp -s "$tmp/ref.f32" "$tmp/y.f32" || fail "after SIGKILL at $delay s the result differs from the reference"
  "$bin/fringe" --server "$addr" render "$scene" -o "$tmp/z.f32" 2>/dev/null && cmp -s "$tmp/ref.f32" "$tmp/z.f32" ||
    fail "the cached result after SIGKILL at $delay s differs"
  kill -TERM "$pid"; wait "$pid" 2>/dev/null
done
echo "faults: SIGKILL at 5 points while caching: every later result is the reference's"

# --- a full disk, an unusable cache dir ---------------------------------------
rm -rf "$tmp/cache"
( ulimit -f 64; exec "$bin/fringe-server" --listen 127.0.0.1:0 --port-file "$tmp/full.port" \
    --cache-dir "$tmp/cache" 2>>"$tmp/full.log" ) &
pid=$!; pids+=("$pid")
for _ in $(seq 200); do [ -s "$tmp/full.port" ] && break; sleep 0.05; done
"$bin/fringe" --server "127.0.0.1:$(cat "$tmp/full.port")" render "$scene" -o "$tmp/full.f32" 2>"$tmp/err" ||
  fail "render with a full disk: $(cat "$tmp/err")"
cmp -s "$tmp/ref.f32" "$tmp/full.f32" || fail "a full disk changed the result"
kill -0 "$pid" 2>/dev/null || fail "the server died on a full disk"
grep -q "cannot write cache file" "$tmp/full.log" || fail "a full disk was not logged"
kill -TERM "$pid"; wait "$pid" 2>/dev/null
touch "$tmp/not-a-dir"
start_server baddir --cache-dir "$tmp/not-a-dir/cache"
"$bin/fringe" --server "$addr" render "$scene" -o "$tmp/bad.f32" 2>"$tmp/err" ||
  fail "render with an unusable cache dir: $(cat "$tmp/err")"
cmp -s "$tmp/ref.f32" "$tmp/bad.f32" || fail "an unusable cache dir changed the result"
kill -TERM "$pid"; wait "$pid" 2>/dev/null
echo "faults: a full disk and an unusable cache dir are logged and rendered through"
echo "load: ok"
