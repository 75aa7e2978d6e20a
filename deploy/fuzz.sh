#!/usr/bin/env bash
# Fuzzes the scene JSON parser and the validation + planning path with
# libFuzzer (Debian's clang): builds build-fuzz (clang, ASan + UBSan +
# coverage), replays every input in tests/fuzz/regressions/ (each once a
# finding), then fuzzes from the committed seed corpus (the example scenes).
#   deploy/fuzz.sh                 CI: a short deterministic run (20000 inputs, seed 1)
#   deploy/fuzz.sh --seconds 600   a longer run; new findings land in build-fuzz/findings/
set -euo pipefail
cd "$(dirname "$0")/.."
runs=20000
seconds=0
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --seconds) seconds="$2"; runs=-1; shift 2 ;;
    *) echo "usage: deploy/fuzz.sh [--runs N | --seconds S]" >&2; exit 2 ;;
  esac
done
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
[ -f build-fuzz/CMakeCache.txt ] || CC=clang CXX=clang++ cmake -S . -B build-fuzz "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFRINGE_FUZZ=ON -DFRINGE_BUILD_TESTS=OFF \
  -DFRINGE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-fuzz -j "$(nproc)" --target fringe_scene_fuzz >/dev/null
fuzz=build-fuzz/bin/fringe_scene_fuzz
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The suite's LeakSanitizer suppressions: uninstrumented system libraries
# (OpenImageIO loses a message string when libpng longjmps out of a bad PNG).
export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0
shopt -s nullglob
regressions=(tests/fuzz/regressions/*)
if [ ${#regressions[@]} -gt 0 ]; then
  "$fuzz" -runs=1 "${regressions[@]}" >build-fuzz/regressions.log 2>&1 ||
    { tail -40 build-fuzz/regressions.log >&2; echo "fuzz: a regression input fails again" >&2; exit 1; }
fi
work=build-fuzz/corpus
rm -rf "$work"
mkdir -p "$work" build-fuzz/findings
cp tests/fuzz/corpus/* "$work/"
limit=(-runs="$runs")
[ "$seconds" -gt 0 ] && limit=(-max_total_time="$seconds")
if ! "$fuzz" "${limit[@]}" -seed=1 -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix=build-fuzz/findings/ "$work" >build-fuzz/fuzz.log 2>&1; then
  tail -60 build-fuzz/fuzz.log >&2
  echo "fuzz: a finding is in build-fuzz/findings/: fix it and add it to tests/fuzz/regressions/" >&2
  exit 1
fi
echo "fuzz: $(grep -c . <<<"${regressions[*]:-}") regression input(s) replayed; $(tail -1 build-fuzz/fuzz.log)"
