#!/usr/bin/env bash
# Crash safety: starts viaface commands and kills them (SIGKILL, the whole process group) at
# seeded random moments, then checks that nothing partial is visible under the output's name
# (the output is either absent or byte for byte the reference run's), that the next run succeeds
# and gives the reference bytes, and that no stale temporary is left beside the output after it.
#
#   tools/kill_harness.sh [TRIALS] [SEED]     default 20 trials per command, seed 1
#   env: VIAFACE_BIN (default build/tools/viaface), VIAFACE_KILL_DIR (scratch, default a mktemp)
# Prints a line per command (trials, killed mid-run, survived) and exits 1 on any failure.
set -uo pipefail

trials=${1:-20}
seed=${2:-1}
root=$(cd "$(dirname "$0")/.." && pwd)
viaface=${VIAFACE_BIN:-$root/build/tools/viaface}
work=${VIAFACE_KILL_DIR:-$(mktemp -d /tmp/viaface-kill.XXXXXX)}
mkdir -p "$work"
export VIAFACE_CACHE="$work/cache"
RANDOM=$seed
failures=0

# A listing of what is under PATH (a file or a folder), by content.
digest() {
  if [ -d "$1" ]; then (cd "$1" && find . -type f ! -path '*/.*' -print0 | sort -z | xargs -0 -r sha256sum) | sha256sum | cut -c1-16
  elif [ -f "$1" ]; then sha256sum "$1" | cut -c1-16
  else echo absent; fi
}

# Stale temporaries beside PATH: .NAME.tmp-* in its folder.
stale() {
  local dir name
  dir=$(dirname "$1"); name=$(basename "$1")
  find "$dir" -maxdepth 1 -name ".$name.tmp-*" | wc -l
}

# Files under folder $1 (not hidden, not under hidden folders) that differ from, or are missing
# in, folder $2: what a resumable output must never show (a half-written file).
partial_files() {
  (cd "$1" && find . -type f ! -path '*/.*' -print) | while read -r f; do
    cmp -s "$1/$f" "$2/$f" || echo "$f"
  done
}

# run_trials NAME MODE OUTPUT COMMAND...: the reference run, then the trials. MODE atomic: after
# a kill the output is absent or whole; resumable (a batch folder): every file in it is whole.
run_trials() {
  local name=$1 mode=$2 output=$3
  shift 3
  rm -rf "$output"
  local start end
  start=$(date +%s%N)
  if ! "$@" > "$work/$name.ref.log" 2>&1; then
    echo "kill: $name: the reference run failed (log $work/$name.ref.log)" >&2
    failures=$((failures + 1)); return
  fi
  end=$(date +%s%N)
  local full_ms=$(( (end - start) / 1000000 ))
  local reference
  reference=$(digest "$output")
  rm -rf "$work/reference"
  cp -a "$output" "$work/reference"
  local killed=0 survived=0
  for ((t = 1; t <= trials; ++t)); do
    rm -rf "$output"
    local at_ms=$(( RANDOM % (full_ms + 1) ))
    setsid "$@" > "$work/$name.trial.log" 2>&1 &
    local pid=$!
    sleep "$(printf '%d.%03d' $((at_ms / 1000)) $((at_ms % 1000)))"
    if kill -0 "$pid" 2> /dev/null; then
      kill -KILL -- "-$pid" 2> /dev/null
      killed=$((killed + 1))
    fi
    wait "$pid" 2> /dev/null
    # Let the killed group go (children may still be exiting).
    for _ in $(seq 100); do kill -0 -- "-$pid" 2> /dev/null || break; sleep 0.02; done
    local after ok=1
    after=$(digest "$output")
    if [ "$mode" = atomic ] && [ "$after" != absent ] && [ "$after" != "$reference" ]; then
      echo "kill: $name: trial $t (killed at $at_ms ms): a partial output is visible under $output" >&2
      ok=0
    elif [ "$mode" = resumable ] && [ -d "$output" ] && [ -n "$(partial_files "$output" "$work/reference")" ]; then
      echo "kill: $name: trial $t (killed at $at_ms ms): partial files under $output: $(partial_files "$output" "$work/reference" | tr '\n' ' ')" >&2
      ok=0
    fi
    # An all-or-nothing output that was complete before the kill is in place: the next run of a
    # command that never overwrites a folder would refuse it, as it should; start it afresh.
    [ "$mode" = atomic ] && [ "$after" = "$reference" ] && [ -d "$output" ] && rm -rf "$output"
    if ! "$@" > "$work/$name.rerun.log" 2>&1; then
      echo "kill: $name: trial $t: the run after the kill failed (log $work/$name.rerun.log)" >&2
      ok=0
    elif [ "$(digest "$output")" != "$reference" ]; then
      echo "kill: $name: trial $t: the run after the kill differs from the reference" >&2
      ok=0
    fi
    if [ "$(stale "$output")" != 0 ]; then
      echo "kill: $name: trial $t: stale temporaries beside $output after the next run" >&2
      ok=0
    fi
    survived=$((survived + ok))
  done
  [ "$survived" = "$trials" ] || failures=$((failures + 1))
  printf 'kill: %-16s %2d trials, %2d killed mid-run (full run %d ms), %2d survived\n' "$name" "$trials" "$killed" "$full_ms" "$survived"
}

script=$work/script_en.txt
printf 'The birch canoe slid on the smooth planks.\nPlease bring me my blue umbrella.\nA big map of the world hung by the window.\n' > "$script"
"$viaface" --quiet corpus simulate --face builtin --script "$script" --out "$work/corpus" --seed 5 > /dev/null 2>&1 ||
  { echo "kill: cannot simulate the input corpus" >&2; exit 1; }
"$viaface" --quiet codex build "$work/corpus" -o "$work/input.codex" > /dev/null 2>&1 ||
  { echo "kill: cannot build the input codex" >&2; exit 1; }
printf 'id,text,face,size,condition,snr_db,noise\na,The birch canoe slid on the smooth planks.,builtin,160x120,av,-3,white\nb,Please bring me my blue umbrella.,builtin,160x120,audio,,\nc,A big map of the world hung by the window.,builtin,160x120,video,,\n' > "$work/plan.csv"

run_trials "corpus simulate" atomic "$work/sim" "$viaface" --quiet corpus simulate --face builtin --script "$script" --out "$work/sim" --seed 5
run_trials "corpus import" atomic "$work/imported" "$viaface" --quiet corpus import "$work/corpus" -o "$work/imported"
run_trials "codex build" atomic "$work/out.codex" "$viaface" --quiet codex build "$work/corpus" -o "$work/out.codex"
run_trials "say" atomic "$work/say.mp4" "$viaface" --quiet say "The birch canoe slid on the smooth planks." --face builtin \
  --size 160x120 --codex "$work/input.codex" -o "$work/say.mp4"
# A batch folder is resumable, not all-or-nothing: after a kill it holds whole stimuli only
# (checked against the reference below), and the rerun must give the reference folder.
run_trials "batch" resumable "$work/stimuli" "$viaface" --quiet batch "$work/plan.csv" -o "$work/stimuli" \
  --codex "$work/input.codex" --preset ultrafast
[ -n "${VIAFACE_KILL_DIR:-}" ] || rm -rf "$work"
exit $((failures > 0))
