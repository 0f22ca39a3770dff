#!/usr/bin/env bash
# Installs what is missing, builds everything (the CLI and every test executable), and runs the
# whole test suite with ctest. Data tests (label `data`) read VIAFACE_ASSETS (../shared/data);
# without it they skip, or fail when VIAFACE_REQUIRE_ASSETS=1 (as .ci/run sets).
#   tools/test.sh            all tests
#   tools/test.sh -L unit    only the unit tests (any ctest arguments pass through)
set -euo pipefail
# shellcheck source=setup.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/setup.sh"
viaface_setup_tests
if [[ -z "${VIAFACE_ASSETS:-}" && -d "$viaface_root/../shared/data" ]]; then
  export VIAFACE_ASSETS="$(cd "$viaface_root/../shared/data" && pwd)"
fi
if [[ -n "${VIAFACE_ASSETS:-}" ]]; then
  echo "viaface: third-party data from $VIAFACE_ASSETS" >&2
else
  echo "viaface: VIAFACE_ASSETS not set: tests that need ../shared/data will skip" >&2
fi
# Face models built from assets are cached; keep the test cache inside the build tree.
export VIAFACE_CACHE="$viaface_build/test-cache"
exec ctest --test-dir "$viaface_build" --output-on-failure -j "$(nproc 2>/dev/null || echo 2)" "$@"
