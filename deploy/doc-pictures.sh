#!/usr/bin/env bash
# The pictures of the docs (docs/pictures/), made by the code that draws every picture
# (`ama-ground render`): flies the demo of each scenario (deploy/demo.sh, AMA_DEMO_MISSION=s3, s4)
# and draws its flight record over its mission file.
#
# usage: deploy/doc-pictures.sh   (builds incrementally first; AMA_BIN: use these binaries)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -z "${AMA_BIN:-}" ]; then
  "$root/deploy/build.sh" default ama-onboard ama-ground >/dev/null
  export AMA_BIN="$root/build/default/bin"
fi
mkdir -p "$root/docs/pictures"
declare -A mission=([s3]=s3_lookout [s4]=s4_search)
for s in s3 s4; do
  out="$(mktemp -d)"
  AMA_DEMO_MISSION="$s" AMA_DEMO_OUT="$out" bash "$root/deploy/demo.sh" > "$out/demo.log" 2>&1 ||
    { tail -n 30 "$out/demo.log"; exit 1; }
  "$AMA_BIN/ama-ground" render "$out/flight.json" --mission "$root/deploy/missions/${mission[$s]}.json" \
    -o "$root/docs/pictures/$s.png"
  rm -rf "$out"
done
