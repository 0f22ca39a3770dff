#!/usr/bin/env bash
# Shared setup for ./viaface and tools/test.sh: install missing Debian packages, configure the
# Release tree in build/, and build what the caller needs (the CLI alone, or everything), showing
# one progress line instead of the compiler's output (which goes to build/logs/).
# Sourced by ./viaface and tools/test.sh: defines viaface_setup_cli and viaface_setup_tests (and
# viaface_setup_web, which both call; run as `tools/setup.sh web`, it does that part alone).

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
  # shellcheck disable=SC2046
  viaface_apt_install $(viaface_missing_packages "$@")
}

# viaface_apt_install PACKAGE...: apt-get installs them (none: nothing to do).
viaface_apt_install() {
  (($# == 0)) && return 0
  mkdir -p "$viaface_logs"
  local log="$viaface_logs/apt.log" sudo="" start=$SECONDS
  [[ "$(id -u)" != 0 ]] && sudo="sudo"
  viaface_say "installing $# missing Debian packages (log: build/logs/apt.log): $*"
  if ! { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq \
           --no-install-recommends "$@"; } > "$log" 2>&1; then
    viaface_show_log "$log"
    return 1
  fi
  viaface_say "packages installed in $((SECONDS - start)) s"
}

# viaface_install_node: Debian's nodejs and npm, each only when the machine has no such command:
# a Node.js from elsewhere (NodeSource's, on this project's machines) bundles npm, and Debian's
# npm package would conflict with it.
viaface_install_node() {
  local missing=()
  command -v node > /dev/null || missing+=(nodejs)
  command -v npm > /dev/null || missing+=(npm)
  viaface_apt_install "${missing[@]}"
}

# viaface_configure [CMAKE ARGS...]: the first time, a Release tree in build/; later only when
# arguments are given (e.g. -DVIAFACE_WERROR=ON), which cmake then adds to the cached ones.
viaface_configure() {
  [[ -f "$viaface_build/build.ninja" && $# -eq 0 && -z "${viaface_reconfigure:-}" ]] && return 0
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

# viaface_setup_web: what `--also web` needs — Node.js and npm, then the web_viewer target (npm ci
# of web/package-lock.json in build/web/, ~/.npm caching the packages; the bundle
# build/web/viewer.bundle.js). CMake looks for node and npm when it configures: if the tree was
# configured without them, it is configured again.
viaface_setup_web() {
  viaface_install_node || return 1
  viaface_configure || return 1
  if ! grep -q "^build web_viewer:" "$viaface_build/build.ninja"; then
    viaface_reconfigure=1 viaface_configure || return 1
  fi
  viaface_build_targets web_viewer
}

# viaface_setup_cli: what ./viaface needs — the run-time packages, the CLI, and the web viewer
# (a few seconds the first time; a failure there only warns, since only `--also web` needs it).
viaface_setup_cli() {
  viaface_install_packages debian-packages.txt
  # shellcheck disable=SC2086
  viaface_configure ${VIAFACE_CMAKE_ARGS:-}
  viaface_build_targets viaface
  viaface_setup_web || viaface_say "warning: the web viewer is not set up, so \`--also web\` will fail; \
\`tools/setup.sh web\` tries again"
}

# viaface_setup_tests: what tools/test.sh needs — every package, Node.js and npm, the tests
# configured (cmake runs again so that it finds GoogleTest and node if ./viaface configured the
# tree before they were installed), everything built (the web viewer too: it is in `all`).
# VIAFACE_CMAKE_ARGS (e.g. "-DVIAFACE_WERROR=ON", as .ci/run sets) goes to cmake.
viaface_setup_tests() {
  viaface_install_packages debian-packages.txt debian-packages-test.txt
  viaface_install_node
  # shellcheck disable=SC2086
  viaface_configure -DVIAFACE_BUILD_TESTS=ON ${VIAFACE_CMAKE_ARGS:-}
  viaface_build_targets
}

# Run rather than sourced: `tools/setup.sh web` sets up the web viewer alone.
if [[ "${BASH_SOURCE[0]}" == "$0" ]]; then
  set -euo pipefail
  case "${1:-}" in
    web) viaface_setup_web ;;
    *) echo "usage: tools/setup.sh web   (sets up the web viewer: Node.js, npm, its packages, its bundle)" >&2
       exit 2 ;;
  esac
fi
