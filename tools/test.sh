#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite with ctest.
# Data-dependent tests (label `data`) read VIAFACE_ASSETS (../shared/data); without it they skip.
#   tools/test.sh            all tests
#   tools/test.sh -L unit    only the unit tests (any ctest arguments pass through)
set -euo pipefail
# shellcheck source=setup.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/setup.sh"
viaface_setup
if [[ -z "${VIAFACE_ASSETS:-}" && -d "$viaface_root/../shared/data" ]]; then
  export VIAFACE_ASSETS="$(cd "$viaface_root/../shared/data" && pwd)"
fi
if [[ -n "${VIAFACE_ASSETS:-}" ]]; then
  echo "viaface: third-party data from $VIAFACE_ASSETS" >&2
else
  echo "viaface: VIAFACE_ASSETS not set: tests that need ../shared/data will skip" >&2
fi
# Face models built from assets are cached; keep the test cache inside the build tree.
export VIAFACE_CACHE="$viaface_root/build/test-cache"
exec ctest --test-dir "$viaface_root/build" --output-on-failure -j 2 "$@"
