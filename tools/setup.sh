#!/usr/bin/env bash
# Shared setup for ./viaface and tools/test.sh: install missing Debian packages, then
# configure and build the Release tree in build/ (ninja makes a no-op build cheap).
# Sourced, not run: defines viaface_setup.

viaface_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

viaface_missing_packages() {
  local pkg missing=()
  while read -r pkg; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done < "$viaface_root/tools/debian-packages.txt"
  echo "${missing[@]}"
}

viaface_install_packages() {
  local missing
  missing="$(viaface_missing_packages)"
  [[ -z "$missing" ]] && return 0
  echo "viaface: installing missing Debian packages: $missing" >&2
  local sudo=""
  [[ "$(id -u)" != 0 ]] && sudo="sudo"
  $sudo apt-get update -qq >&2
  # shellcheck disable=SC2086
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $missing >&2
}

# viaface_setup [extra cmake args...]
viaface_setup() {
  viaface_install_packages
  local build="$viaface_root/build"
  if [[ ! -f "$build/build.ninja" ]]; then
    echo "viaface: configuring a Release build in build/ (first run)" >&2
    cmake -S "$viaface_root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >&2
  fi
  local jobs
  jobs="$(nproc 2>/dev/null || echo 2)"
  if ! ninja -C "$build" -n 2>/dev/null | grep -q "no work to do"; then
    echo "viaface: building (this takes a few minutes the first time)" >&2
  fi
  cmake --build "$build" -j "$jobs" -- --quiet >&2 || cmake --build "$build" -j 1 >&2
}
