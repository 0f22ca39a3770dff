#!/usr/bin/env bash
# Runs two viaface binaries on the same inputs and compares what they write, file by file: the
# check that a refactoring keeps every behaviour. For a fixed seed: corpus simulate (English and
# Japanese), codex build and its JSON dump, viapoint encode (marker and coefficient bases), and
# say --also wav,csv,textgrid,vpt (English and Japanese). Logs are compared with paths and
# timings masked. Exit 0 when everything is the same, 1 otherwise.
#
#   tools/compare_outputs.sh OLD_VIAFACE NEW_VIAFACE [WORK_DIR]
set -eu
old_bin="$1" new_bin="$2"
work="${3:-$(mktemp -d)}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

run() {  # run BIN OUT
  local bin="$1" out="$2"
  rm -rf "$out" && mkdir -p "$out"
  export VIAFACE_CACHE="$out/cache" VIAFACE_ASSETS=/nonexistent
  grep -v '^#' "$root/data/corpus/script_en.txt" | sed -n 1,40p > "$out/script_en.txt"
  grep -v '^#' "$root/data/corpus/script_ja.txt" | sed -n 1,20p > "$out/script_ja.txt"
  "$bin" --quiet corpus simulate --face builtin --script "$out/script_en.txt" --out "$out/sim-en" --seed 7 > "$out/simulate-en.log"
  "$bin" --quiet corpus simulate --face builtin --script "$out/script_ja.txt" --language ja --out "$out/sim-ja" --seed 7 > "$out/simulate-ja.log"
  "$bin" --quiet codex build "$out/sim-en" -o "$out/sim-en.codex" > "$out/codex-build.log"
  "$bin" --quiet codex dump --json "$out/sim-en.codex" > "$out/sim-en.codex.json"
  local take
  take=$(find "$out/sim-en/markers" -name '*.c3d' | sort | sed -n 1p)
  "$bin" --quiet viapoint encode "$take" -o "$out/take.vpt" --error 1.0 --face builtin > "$out/encode.log"
  "$bin" --quiet viapoint encode "$take" -o "$out/take-coefficients.vpt" --error 0.5 --basis coefficients \
    --face builtin > "$out/encode-coefficients.log"
  "$bin" --quiet say "The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background." \
    --face builtin -o "$out/say.mp4" --also wav,csv,textgrid,vpt > "$out/say.log" 2>&1
  "$bin" --quiet say "むかしむかし、あるところに、おじいさんとおばあさんがすんでいました。" \
    --face builtin -o "$out/say-ja.mp4" --also wav,csv,textgrid,vpt > "$out/say-ja.log" 2>&1
}

echo "compare_outputs: $old_bin -> $work/old, $new_bin -> $work/new" >&2
run "$old_bin" "$work/old"
run "$new_bin" "$work/new"

same=0 differ=0
while IFS= read -r f; do
  if [[ "$f" == *.log ]]; then
    # Paths name the run's own folder; "0.4 s to build" and the like vary from run to run.
    mask() { sed -e "s#$work/\(old\|new\)#DIR#g" -e 's/[0-9.]* s to build/N s to build/' "$1"; }
    if cmp -s <(mask "$work/old/$f") <(mask "$work/new/$f"); then same=$((same + 1)); continue; fi
  elif cmp -s "$work/old/$f" "$work/new/$f"; then
    same=$((same + 1)); continue
  fi
  differ=$((differ + 1))
  echo "differs: $f"
done < <(cd "$work/old" && find . -type f -not -path './cache/*' | sed 's#^\./##' | sort)
echo "compare_outputs: $same files the same, $differ differ (outputs in $work)"
((differ == 0))
