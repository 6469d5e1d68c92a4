#!/usr/bin/env bash
# The README's pictures, made by `coopmanip run --record` through the cell's own framed cameras (sim/cameras.hpp):
# each a frame of the recorded run at a given sim time, as JPEG in docs/images. Usage: scripts/readme_images.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin/coopmanip}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# name scenario camera sim-time(s)
while read -r name scenario camera t; do
  "$bin" run --headless --duration "$t" "scenarios/$scenario.yaml" --out "$work/$name" \
    --record "$work/$name.mp4" --camera "$camera" --video-size 1280x720 </dev/null >/dev/null
  ffmpeg -nostdin -loglevel error -y -sseof -0.04 -i "$work/$name.mp4" -frames:v 1 -q:v 3 "docs/images/$name.jpg"
  echo "docs/images/$name.jpg: $scenario, camera $camera, t = $t s"
done <<'LIST'
eight_panda_table eight_panda_table three_quarter 4.5
four_arm_panel four_arm_panel three_quarter 2.5
LIST
