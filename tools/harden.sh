#!/usr/bin/env bash
# The hardening stage, apart from tools/test.sh so that everyday runs stay fast: the unit tests
# built with clang under AddressSanitizer and UndefinedBehaviorSanitizer (build-asan), the
# libFuzzer targets for a bounded time each (tools/fuzz.sh), and the crash-safety harness
# (tools/kill_harness.sh) on the ordinary build. Prints each stage's time; exit 1 on any failure.
#
#   tools/harden.sh [FUZZ_SECONDS] [KILL_TRIALS]     defaults 30 and 20
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
fuzz_seconds=${1:-30}
kill_trials=${2:-20}
asan=${VIAFACE_ASAN_BUILD:-$root/build-asan}
status=0
stage() { printf 'harden: %s: %s in %d s\n' "$1" "$2" "$3"; }

if ! command -v clang++ > /dev/null; then
  echo "harden: clang++ not found (tools/debian-packages-test.txt: clang libclang-rt-14-dev)" >&2
  exit 1
fi
start=$SECONDS
flags="-O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
if CC=clang CXX=clang++ cmake -S "$root" -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=Release \
     -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "-DCMAKE_CXX_FLAGS_RELEASE=$flags" \
     "-DCMAKE_C_FLAGS_RELEASE=$flags" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" \
     > "$root/build/logs/asan-configure.log" 2>&1 &&
   ninja -C "$asan" > "$root/build/logs/asan-build.log" 2>&1; then
  stage "sanitizer build" ok $((SECONDS - start))
else
  stage "sanitizer build" "FAILED (build/logs/asan-build.log)" $((SECONDS - start)); exit 1
fi

start=$SECONDS
# Leak checking off: Mesa's llvmpipe and FFmpeg keep process-lifetime allocations.
if ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
   VIAFACE_ASSETS="${VIAFACE_ASSETS:-}" ctest --test-dir "$asan" -L unit -j "$(nproc)" --output-on-failure \
   > "$root/build/logs/asan-unit.log" 2>&1; then
  stage "unit tests under ASan + UBSan" "$(grep -o '[0-9]*% tests passed.*' "$root/build/logs/asan-unit.log" | tail -1 || echo ok)" $((SECONDS - start))
else
  stage "unit tests under ASan + UBSan" "FAILED (build/logs/asan-unit.log)" $((SECONDS - start)); status=1
fi

start=$SECONDS
if "$root/tools/fuzz.sh" "$fuzz_seconds"; then stage "fuzz targets" ok $((SECONDS - start))
else stage "fuzz targets" FAILED $((SECONDS - start)); status=1; fi

start=$SECONDS
if VIAFACE_BIN="$root/build/tools/viaface" "$root/tools/kill_harness.sh" "$kill_trials"; then stage "kill harness" ok $((SECONDS - start))
else stage "kill harness" FAILED $((SECONDS - start)); status=1; fi
exit $status
