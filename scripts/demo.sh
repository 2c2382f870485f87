#!/usr/bin/env bash
# The main job: installs what is missing, builds, then runs the shipped, trained Cassie
# policy through the paper's Section VI evaluation (speed tracking, limit cycles, push
# recovery, slopes 0-11 degrees up and down, rough terrain, the learning curve) and writes
# one self-contained report (out/report/report.html) with its plots, numbers and a video.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" "$root/build"
cascade="$root/build/apps/cascade/cascade"
mkdir -p "$root/out"
"$cascade" report --policy "$root/policies/cassie.json" --out "$root/out/report" --force "$@"
echo "demo: open out/report/report.html (numbers in out/report/report.json, video out/report/walk.mp4)"
