#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/*_fuzz.cpp) with clang into build-fuzz and runs each for a
# bounded time on a seed corpus generated into the build tree. Exit 1 on any crash, hang, leak
# or round-trip mismatch (the artifact is kept in BUILD/fuzz-artifacts); 77 if clang is missing.
#
#   tools/fuzz.sh [SECONDS_PER_TARGET]      default 20
#   env: VIAFACE_FUZZ_BUILD (build folder, default build-fuzz), VIAFACE_FUZZ_JOBS (default 2)
set -euo pipefail

seconds=${1:-20}
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VIAFACE_FUZZ_BUILD:-$root/build-fuzz}
jobs=${VIAFACE_FUZZ_JOBS:-2}

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: clang++ not found (Debian: clang libclang-rt-14-dev); skipping" >&2
  exit 77
fi

# -O1: libFuzzer's usual level, and Eigen-heavy sources compile several times faster than at -O3
# under ASan. No -DNDEBUG, so the library's checks stay on.
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g" \
  -DVIAFACE_FUZZ=ON -DVIAFACE_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" --target fuzz_targets -j"$jobs"

seeds=$build/fuzz-seeds
rm -rf "$seeds"
"$build/fuzz/make_fuzz_seeds" "$seeds"
mkdir -p "$build/fuzz-artifacts"

status=0
for exe in "$build"/fuzz/*_fuzz; do
  name=$(basename "$exe" _fuzz)
  work=$build/fuzz-corpus/$name  # grows across runs; seeds stay apart
  log=$build/fuzz-$name.log
  mkdir -p "$work"
  seed_args=()
  [[ -d $seeds/$name ]] && seed_args=("$seeds/$name")
  if "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$build/fuzz-artifacts/$name-" "$work" "${seed_args[@]}" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz: $name: ok, $runs inputs in ${seconds} s"
  else
    echo "fuzz: $name: FAILED — log $log, artifacts in $build/fuzz-artifacts:" >&2
    grep -E 'ERROR|SUMMARY|Test unit written|deadly signal' "$log" | head -20 >&2 || true
    status=1
  fi
done
exit $status
