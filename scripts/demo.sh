#!/usr/bin/env bash
# The main job: installs what is missing, builds, and shows Cassie balancing on a 5 degree
# slope with a video (out/cassie_stand.mp4). Later this becomes the trained-policy report.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" "$root/build"
mkdir -p "$root/out"
"$root/build/apps/cascade/cascade" info --robot cassie
"$root/build/apps/cascade/cascade" stand --robot cassie --seconds 10 --slope 5 \
  --csv "$root/out/cassie_stand.csv" --video "$root/out/cassie_stand.mp4"
echo "demo: wrote $root/out/cassie_stand.mp4 and $root/out/cassie_stand.csv"
