#!/usr/bin/env bash
# The suites under sanitizers (part of deploy/test.sh):
#   build-asan  AddressSanitizer + UndefinedBehaviorSanitizer: every unit and
#               integration test (benchmarks, the browser and the load test aside)
#   build-tsan  ThreadSanitizer: the server's concurrency suites (concurrent
#               renders, single flight, cancellation, replicas, the redis tier
#               and its lease). Not the HTTP gateway's suite: protobuf's inlined
#               Map code, instrumented, crashes on maps the uninstrumented
#               library built (google.protobuf.Struct in its checks).
# Usage: deploy/sanitize.sh [asan|tsan]...   (default: both)
set -euo pipefail
cd "$(dirname "$0")/.."
kinds=("$@")
[ ${#kinds[@]} -gt 0 ] || kinds=(asan tsan)
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
configure() {  # dir sanitizers
  # -O1: the sanitizers' advice, and a third less compile time than -O2.
  [ -f "$1/CMakeCache.txt" ] || cmake -S . -B "$1" "${generator[@]}" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g" \
    -DFRINGE_WERROR=ON -DFRINGE_SANITIZE="$2" -DFRINGE_BUILD_BENCHMARKS=OFF >/dev/null
}
for kind in "${kinds[@]}"; do
  case "$kind" in
    asan)
      configure build-asan address,undefined
      cmake --build build-asan -j "$(nproc)" >/dev/null
      export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1
      export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
      # LSan cannot trace through the uninstrumented gRPC/protobuf singletons it finds at exit.
      export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0
      # (Not the browser test, nor the load test, whose RSS and time bounds
      # are for release builds: ASan's shadow memory alone would break them.)
      (cd build-asan && ctest --output-on-failure -j "$(nproc)" --timeout 900 \
        -E '^(web\.|server\.load_and_faults$)')
      ;;
    tsan)
      configure build-tsan thread
      cmake --build build-tsan -j "$(nproc)" --target fringe_service_tests \
        fringe_access_tests fringe_redis_tests >/dev/null
      export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp
      # The server-encoded files' test is left out: OpenEXR's thread pool,
      # uninstrumented, reports races in zlib and IlmThread's own locks that
      # TSan cannot see; the test has no concurrency of its own (ASan runs it).
      for t in fringe_service_tests fringe_access_tests fringe_redis_tests; do
        echo "tsan: $t"
        build-tsan/bin/$t --gtest_brief=1 --gtest_filter=-Service.TheServerEncodesTheClisFilesAfterTheFloats \
          >"build-tsan/$t.log" 2>&1 ||
          { tail -80 "build-tsan/$t.log" >&2; echo "sanitize: $t failed under ThreadSanitizer" >&2; exit 1; }
      done
      ;;
    *) echo "usage: deploy/sanitize.sh [asan|tsan]..." >&2; exit 2 ;;
  esac
done
echo "sanitize: ${kinds[*]} passed"
