#!/bin/sh
# A real export for the web tests: `viaface say` of one sentence with FACE, writing OUT.mp4 with
# its glb, web page and TextGrid. The person face needs the third-party data (VIAFACE_ASSETS):
# without it this skips (77), or fails when VIAFACE_REQUIRE_ASSETS is set, as in CI.
#   say_export.sh VIAFACE_BINARY FACE OUT.mp4
set -eu
viaface="$1" face="$2" out="$3"
if [ "$face" != builtin ] && [ -z "${VIAFACE_ASSETS:-}" ]; then
  why="VIAFACE_ASSETS is not set: the $face face needs ../shared/data"
  if [ -n "${VIAFACE_REQUIRE_ASSETS:-}" ] && [ "$VIAFACE_REQUIRE_ASSETS" != 0 ]; then
    echo "FAILED: $why (VIAFACE_REQUIRE_ASSETS is set, so this is not skipped)"; exit 1
  fi
  echo "SKIPPED: $why"; exit 77
fi
mkdir -p "$(dirname "$out")"
rm -f "${out%.mp4}".*
exec "$viaface" --quiet say "Bob bought a big bag of apples." --face "$face" --head fixed \
  --also glb,web,textgrid -o "$out"
