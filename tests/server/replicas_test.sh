#!/usr/bin/env bash
# Two fringe-server processes sharing one redis-server, all on loopback
# (ephemeral ports), driven by the fringe CLI: a WDF computed by one is a
# redis hit on the other; the CLI balances over both; with redis killed
# (SIGKILL) both keep answering correctly and /healthz says redis is DOWN;
# with tokens, a call without one is refused and health stays open.
# Usage: replicas_test.sh BIN_DIR EXAMPLES_DIR
set -uo pipefail
bin="$1"; examples="$2"
tmp="$(mktemp -d)"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; tail -5 "$tmp"/*.log >&2 2>/dev/null; exit 1; }
wait_file() { for _ in $(seq 200); do [ -s "$1" ] && return 0; sleep 0.05; done; return 1; }
py() { /usr/bin/python3 - "$@"; }

# A free loopback port for redis (which takes no port 0).
redis_port=$(py <<'PY'
import socket
s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()
PY
)
redis-server --port "$redis_port" --bind 127.0.0.1 --save "" --appendonly no \
  >"$tmp/redis.log" 2>&1 &
redis_pid=$!
pids+=("$redis_pid")
for _ in $(seq 100); do
  py "$redis_port" <<'PY' && break
import socket, sys
try:
    s = socket.create_connection(("127.0.0.1", int(sys.argv[1])), 0.2); s.sendall(b"PING\r\n")
    sys.exit(0 if s.recv(16).startswith(b"+PONG") else 1)
except OSError:
    sys.exit(1)
PY
  sleep 0.05
done

# Beyond loopback without TLS or tokens: refused before it listens.
"$bin/fringe-server" --listen 0.0.0.0:0 >/dev/null 2>"$tmp/refused"
[ $? -eq 2 ] && grep -q "not a loopback address" "$tmp/refused" ||
  fail "a non-loopback address without TLS or tokens was not refused: $(cat "$tmp/refused")"

printf 'replica-test-token-0123456789\n' >"$tmp/tokens"
start_server() {  # name
  "$bin/fringe-server" --listen 127.0.0.1:0 --port-file "$tmp/$1.port" \
    --http-listen 127.0.0.1:0 --http-port-file "$tmp/$1.http" \
    --cache-redis "redis://127.0.0.1:$redis_port" --cache-redis-timeout-ms 200 \
    --auth-token-file "$tmp/tokens" 2>"$tmp/$1.log" &
  pids+=("$!")
  wait_file "$tmp/$1.port" && wait_file "$tmp/$1.http" || fail "server $1 did not start"
}
start_server a
start_server b
a="127.0.0.1:$(cat "$tmp/a.port")"
b="127.0.0.1:$(cat "$tmp/b.port")"
export FRINGE_TOKEN=replica-test-token-0123456789

scene="$examples/talbot-binary-grating.json"
"$bin/fringe" --server "$a" --json render "$scene" -o "$tmp/a.f32" >"$tmp/a.json" 2>"$tmp/err" ||
  fail "render on a: $(cat "$tmp/err")"
"$bin/fringe" --server "$b" --json render "$scene" -o "$tmp/b.f32" >"$tmp/b.json" 2>"$tmp/err" ||
  fail "render on b: $(cat "$tmp/err")"
grep -q '"redis"' "$tmp/b.json" || fail "b did not take a's WDF from redis: $(grep -A4 '"cache"' "$tmp/b.json")"
cmp -s "$tmp/a.f32" "$tmp/b.f32" || fail "a and b rendered different images"

# Both replicas from one client.
"$bin/fringe" --server "$a,$b" render "$examples/slit.json" -o "$tmp/ab.f32" 2>"$tmp/err" ||
  fail "render over both replicas: $(cat "$tmp/err")"

# Tokens: refused without, health open.
FRINGE_TOKEN= "$bin/fringe" --server "$a" cache stats >/dev/null 2>"$tmp/err"
[ $? -ne 0 ] && grep -q UNAUTHENTICATED "$tmp/err" || fail "no token was not refused: $(cat "$tmp/err")"
FRINGE_TOKEN= "$bin/fringe" --server "$a" health >/dev/null 2>"$tmp/err" || fail "health needed a token"

# Redis killed mid-run: both keep answering, correctly, and say so.
kill -KILL "$redis_pid"
wait "$redis_pid" 2>/dev/null
other="$tmp/other.json"
py "$scene" "$other" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); s["distance"] = s["distance"] * 1.5
json.dump(s, open(sys.argv[2], "w"))
PY
for r in "$a" "$b"; do
  timeout 60 "$bin/fringe" --server "$r" render "$other" -o "$tmp/o.f32" 2>"$tmp/err" ||
    fail "render with redis down on $r: $(cat "$tmp/err")"
  timeout 60 "$bin/fringe" --server "$r" render "$scene" -o "$tmp/again.f32" 2>"$tmp/err" ||
    fail "render again with redis down on $r: $(cat "$tmp/err")"
  cmp -s "$tmp/a.f32" "$tmp/again.f32" || fail "$r rendered the scene differently with redis down"
done
for name in a b; do
  py "http://127.0.0.1:$(cat "$tmp/$name.http")/healthz" <<'PY' || fail "healthz of $name"
import json, sys, urllib.request
h = json.load(urllib.request.urlopen(sys.argv[1], timeout=10))
sys.exit(0 if h.get("status") == "SERVING" and h.get("redis") == "DOWN" else 1)
PY
done
grep -q "redis cache tier .* is down" "$tmp/a.log" || fail "a did not log redis going down"
echo "replicas: ok"
