#!/usr/bin/env bash
# Shared setup for ./viaface and tools/test.sh: install missing Debian packages, configure the
# Release tree in build/, and build what the caller needs (the CLI alone, or everything), showing
# one progress line instead of the compiler's output (which goes to build/logs/).
# Sourced, not run: defines viaface_setup.

viaface_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
viaface_build="$viaface_root/build"
viaface_logs="$viaface_build/logs"

viaface_say() { echo "viaface: $*" >&2; }

viaface_missing_packages() {
  local pkg missing=()
  while read -r pkg; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done < "$viaface_root/tools/debian-packages.txt"
  echo "${missing[@]}"
}

# Prints the last lines of a log after a failure, naming it.
viaface_show_log() {
  viaface_say "failed; the last lines of $1:"
  tail -n "${2:-40}" "$1" >&2
}

viaface_install_packages() {
  local missing
  missing="$(viaface_missing_packages)"
  [[ -z "$missing" ]] && return 0
  mkdir -p "$viaface_logs"
  local log="$viaface_logs/apt.log" sudo="" start=$SECONDS
  [[ "$(id -u)" != 0 ]] && sudo="sudo"
  viaface_say "installing $(wc -w <<< "$missing") missing Debian packages (log: build/logs/apt.log): $missing"
  # shellcheck disable=SC2086
  if ! { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq \
           --no-install-recommends $missing; } > "$log" 2>&1; then
    viaface_show_log "$log"
    return 1
  fi
  viaface_say "packages installed in $((SECONDS - start)) s"
}

# viaface_configure [CMAKE ARGS...]: the first time, a Release tree in build/; later only when
# arguments are given (e.g. -DVIAFACE_WERROR=ON), which cmake then adds to the cached ones.
viaface_configure() {
  [[ -f "$viaface_build/build.ninja" && $# -eq 0 ]] && return 0
  mkdir -p "$viaface_logs"
  [[ -f "$viaface_build/build.ninja" ]] || viaface_say "configuring a Release build in build/ (log: build/logs/configure.log)"
  if ! cmake -S "$viaface_root" -B "$viaface_build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" \
       > "$viaface_logs/configure.log" 2>&1; then
    viaface_show_log "$viaface_logs/configure.log"
    return 1
  fi
}

# viaface_build TARGET...: builds the targets (none: all) when there is work, with one progress
# line on a terminal ("viaface: building [12/57] codex/src/codex_file.cpp") and the compiler's
# output in build/logs/build.log; on failure the errors are shown.
viaface_build_targets() {
  if ninja -C "$viaface_build" -n "$@" 2>/dev/null | grep -q "^ninja: no work to do"; then
    return 0
  fi
  mkdir -p "$viaface_logs"
  local log="$viaface_logs/build.log" start=$SECONDS status line terminal=0
  [[ -t 2 ]] && terminal=1
  viaface_say "building ${*:-everything} (log: build/logs/build.log)"
  : > "$log"
  # NINJA_STATUS marks ninja's own progress lines; everything else is compiler output.
  set +e
  NINJA_STATUS="@@[%f/%t] " ninja -C "$viaface_build" -j "$(nproc 2>/dev/null || echo 2)" "$@" 2>&1 |
    while IFS= read -r line; do
      if [[ "$line" == @@\[* ]]; then
        if ((terminal)); then
          line="${line#@@}"
          printf '\r\033[Kviaface: building %s' "${line:0:$(( ${COLUMNS:-100} - 20 ))}" >&2
        fi
      else
        printf '%s\n' "$line" >> "$log"
      fi
    done
  status=${PIPESTATUS[0]}
  set -e
  ((terminal)) && printf '\r\033[K' >&2
  if ((status != 0)); then
    viaface_say "the build failed; its errors (all in build/logs/build.log):"
    grep -E "error|Error|FAILED" "$log" | head -n 30 >&2
    return 1
  fi
  viaface_say "built in $((SECONDS - start)) s"
}

# viaface_setup [TARGET...]: packages, configuration, then the targets (none: everything).
# VIAFACE_CMAKE_ARGS (e.g. "-DVIAFACE_WERROR=ON", as .ci/run sets) is passed to cmake.
viaface_setup() {
  viaface_install_packages
  # shellcheck disable=SC2086
  viaface_configure ${VIAFACE_CMAKE_ARGS:-}
  viaface_build_targets "$@"
}
