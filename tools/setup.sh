#!/usr/bin/env bash
# Shared setup for ./viaface and tools/test.sh: install missing Debian packages, configure the
# Release tree in build/, and build what the caller needs (the CLI alone, or everything), showing
# one progress line instead of the compiler's output (which goes to build/logs/).
# Sourced, not run: defines viaface_setup_cli (for ./viaface) and viaface_setup_tests (for tools/test.sh).

viaface_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
viaface_build="$viaface_root/build"
viaface_logs="$viaface_build/logs"

viaface_say() { echo "viaface: $*" >&2; }

# viaface_missing_packages LIST...: the packages of the lists (tools/debian-packages*.txt) that
# are not installed.
viaface_missing_packages() {
  local list wanted=() installed
  for list in "$@"; do
    wanted+=($(grep -v '^[[:space:]]*\(#\|$\)' "$viaface_root/tools/$list"))
  done
  # One dpkg-query for all (a call per package costs a second on every run).
  installed=" $(dpkg-query -W -f='${db:Status-Abbrev} ${Package}\n' "${wanted[@]}" 2>/dev/null |
                awk '$1 == "ii" { sub(/:.*/, "", $2); print $2 }' | tr '\n' ' ') "
  local pkg missing=()
  for pkg in "${wanted[@]}"; do
    [[ "$installed" == *" $pkg "* ]] || missing+=("$pkg")
  done
  echo "${missing[@]}"
}

# Prints the last lines of a log after a failure, naming it.
viaface_show_log() {
  viaface_say "failed; the last lines of $1:"
  tail -n "${2:-40}" "$1" >&2
}

# viaface_install_packages LIST...: apt-get installs what the lists name and the machine lacks.
viaface_install_packages() {
  local missing
  missing="$(viaface_missing_packages "$@")"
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

# viaface_build_targets TARGET...: builds the targets (none: all). Says "building" only when there
# is work: one progress line on a terminal ("viaface: building [12/57] …"), the compiler's output
# in build/logs/build.log, and on failure the errors. (A dry run cannot tell: with
# CONFIGURE_DEPENDS globs it always predicts a CMake re-run.)
viaface_build_targets() {
  mkdir -p "$viaface_logs"
  local log="$viaface_logs/build.log" start=$SECONDS status
  : > "$log"
  set +e
  NINJA_STATUS="@@[%f/%t] " ninja -C "$viaface_build" -j "$(nproc 2>/dev/null || echo 2)" "$@" 2>&1 |
    viaface_show_progress "$log" "${*:-everything}"
  status=${PIPESTATUS[0]}
  set -e
  if ((status != 0)); then
    viaface_say "the build failed; its errors (all in build/logs/build.log):"
    grep -E "error|Error|FAILED" "$log" | head -n 30 >&2
    return 1
  fi
  if grep -q "^@@built" "$log"; then
    sed -i '/^@@built/d' "$log"
    viaface_say "built in $((SECONDS - start)) s"
  fi
}

# Reads ninja's output: status lines (NINJA_STATUS "@@[k/n] ") become one progress line on a
# terminal, the rest goes to the log. Marks the log "@@built" when a real step ran.
viaface_show_progress() {
  local log="$1" what="$2" line announced=0 terminal=0
  [[ -t 2 ]] && terminal=1
  while IFS= read -r line; do
    if [[ "$line" != @@\[* ]]; then
      printf '%s\n' "$line" >> "$log"
      continue
    fi
    line="${line#@@}"
    [[ "$line" == *"Re-checking globbed directories"* ]] && continue
    if ((!announced)); then
      viaface_say "building $what (log: build/logs/build.log)"
      echo "@@built" >> "$log"
      announced=1
    fi
    ((terminal)) && printf '\r\033[Kviaface: building %s' "${line:0:$(( ${COLUMNS:-100} - 20 ))}" >&2
  done
  ((terminal && announced)) && printf '\r\033[K' >&2
  return 0
}

# viaface_setup_cli: what ./viaface needs — the run-time packages and the CLI alone.
viaface_setup_cli() {
  viaface_install_packages debian-packages.txt
  # shellcheck disable=SC2086
  viaface_configure ${VIAFACE_CMAKE_ARGS:-}
  viaface_build_targets viaface
}

# viaface_setup_tests: what tools/test.sh needs — every package, the tests configured (cmake runs
# again so that it finds GoogleTest if ./viaface configured the tree before it was installed),
# everything built. VIAFACE_CMAKE_ARGS (e.g. "-DVIAFACE_WERROR=ON", as .ci/run sets) goes to cmake.
viaface_setup_tests() {
  viaface_install_packages debian-packages.txt debian-packages-test.txt
  # shellcheck disable=SC2086
  viaface_configure -DVIAFACE_BUILD_TESTS=ON ${VIAFACE_CMAKE_ARGS:-}
  viaface_build_targets
}
