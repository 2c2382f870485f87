#!/usr/bin/env bash
# The main job: installs what is missing, builds, then shows Cassie (1) balancing on a
# 5 degree slope with the model-based standing controller and (2) stepping in place with
# the cascade controller and a hand-chosen coefficient set. Videos and time series go to
# out/. (Once a trained policy ships, this becomes the evaluation report.)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" "$root/build"
cascade="$root/build/apps/cascade/cascade"
mkdir -p "$root/out"
"$cascade" info --robot cassie
"$cascade" stand --robot cassie --seconds 10 --slope 5 \
  --csv "$root/out/cassie_stand.csv" --video "$root/out/cassie_stand.mp4"
"$cascade" run --policy "$root/policies/cassie_step_in_place.json" --seconds 10 \
  --csv "$root/out/cassie_step_in_place.csv" --video "$root/out/cassie_step_in_place.mp4"
echo "demo: wrote out/cassie_stand.mp4, out/cassie_step_in_place.mp4 and their .csv time series"
