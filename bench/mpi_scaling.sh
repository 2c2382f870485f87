#!/usr/bin/env bash
# MPI scaling on one machine: the same training run as K ranks x T threads for each given
# layout, each from scratch in a fresh folder, timed over the same updates, interleaved
# (every layout once per round) so a busy machine weighs on all of them alike. Prints the
# median seconds per update of each layout, its ratio to the first, and what the leader
# exchanged per update (cascade train's "MPI ranks" line). Not a unit test.
#
# Usage: bench/mpi_scaling.sh [--robot R] [--updates N] [--rounds K] [LAYOUT ...]
#   LAYOUT is RANKSxTHREADS (default: 1x2 2x1); --robot cassie, --updates 10, --rounds 3.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cascade="$root/build/apps/cascade/cascade"
robot=cassie
updates=10
rounds=3
layouts=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --robot) robot="$2"; shift 2 ;;
    --updates) updates="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *x*) layouts+=("$1"); shift ;;
    *) echo "mpi_scaling.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ ${#layouts[@]} -gt 0 ]] || layouts=(1x2 2x1)
command -v mpirun >/dev/null || { echo "mpi_scaling.sh: no mpirun (install openmpi-bin)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

declare -A times traffic
for round in $(seq "$rounds"); do
  for layout in "${layouts[@]}"; do
    ranks=${layout%x*}
    threads=${layout#*x}
    out="$work/$layout-$round"
    # The whole network's updates, as docs/training.md's figures: no gait search.
    run=("$cascade" train --robot "$robot" --updates "$updates" --threads "$threads" --set gait_search.updates=0
         --out "$out")
    if [[ $ranks -gt 1 ]]; then
      run=(mpirun --oversubscribe --allow-run-as-root -n "$ranks" "${run[@]}")
    fi
    "${run[@]}" >"$out.log" 2>&1 || { tail -3 "$out.log"; exit 1; }
    # Seconds per update from progress.csv's wall_seconds (pool building excluded).
    per=$(awk -F, -v n="$updates" 'NR == 2 { first = $5 } NR == n + 1 { print ($5 - first) / (n - 1) }' \
          "$out/progress.csv")
    times[$layout]+="$per "
    traffic[$layout]=$(grep '^MPI ranks' "$out.log" || echo "one process")
    echo "round $round $layout: $per s/update" >&2
  done
done
median() { tr ' ' '\n' | grep . | sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
base=$(echo "${times[${layouts[0]}]}" | median)
printf '%-8s %14s %8s  %s\n' layout "s/update" ratio exchanged
for layout in "${layouts[@]}"; do
  m=$(echo "${times[$layout]}" | median)
  printf '%-8s %14.3f %8.3f  %s\n' "$layout" "$m" "$(echo "$m / $base" | bc -l)" "${traffic[$layout]}"
done
