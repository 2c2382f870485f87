#!/usr/bin/env bash
# Time to walk: trains a robot's from-scratch recipe and reports the wall time, training
# episodes, simulation steps and policy queries to the first best.json that walks every
# command of the grid (20 s each, no fall, per-step RMS speed error <= 0.1 m/s on both axes
# after the first 2 s), next to the paper's Table 6 (Cassie: 3 h, 0.6e7 samples on a
# 12-core CPU; a sample there is a policy query).
#
# Usage: bench/time_to_walk.sh ROBOT [options]
#   --config FILE        training recipe (default: none, `cascade train --robot ROBOT`'s defaults;
#                        policies/ROBOT_train.toml is the shipped policy's recipe)
#   --out DIR            run folder (default: runs/ROBOT-time-to-walk); an existing one is resumed
#   --budget-minutes M   stop training after M minutes of this script (default 120)
#   --seed S             the run's seed (default: the recipe's, or 1)
#   --threads N          training threads (default: all cores)
#   --vx LIST            forward commands of the grid (default: -0.3,0,0.3,0.6; Digit -0.3,0,0.3,0.5;
#                        a planar robot 0.2,0.5,0.8)
#   --vy LIST            lateral commands (default -0.2,0,0.2; a planar robot 0)
#   --check-every S      seconds between looks at best.json (default 60)
#
# Every new best.json is copied to DIR/candidates/best_UPDATE.json and checked against the
# grid with `cascade run`; the result goes to DIR/time_to_walk.csv. The checks share the
# cores with training, so the wall times measured are upper bounds. Not a unit test: it
# runs for as long as the budget says.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cascade="$root/build/apps/cascade/cascade"

usage() { sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//'; }
[ $# -ge 1 ] || { usage; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
robot=$1; shift
config=""
out="$root/runs/${robot}-time-to-walk"
budget=120
threads=0
seed=""
check_every=60
vx=""; vy=""
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --budget-minutes) budget=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --vx) vx=$2; shift 2 ;;
    --vy) vy=$2; shift 2 ;;
    --check-every) check_every=$2; shift 2 ;;
    *) echo "time_to_walk.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$cascade" ] || { echo "time_to_walk.sh: $cascade not built (run scripts/setup.sh)" >&2; exit 1; }
[ -z "$config" ] || [ -f "$config" ] || { echo "time_to_walk.sh: $config: no such recipe" >&2; exit 1; }
planar=$("$cascade" info --robot "$robot" 2>/dev/null | grep -c "^DoF .*, planar$" || true)
if [ -z "$vx" ]; then
  if [ "$planar" != 0 ]; then vx="0.2,0.5,0.8"; elif [ "$robot" = digit ]; then vx="-0.3,0,0.3,0.5"; else vx="-0.3,0,0.3,0.6"; fi
fi
[ -n "$vy" ] || { if [ "$planar" != 0 ]; then vy="0"; else vy="-0.2,0,0.2"; fi; }

if [ -f "$out/checkpoint.json" ]; then
  train=("$cascade" train --resume "$out")
  [ -z "$seed" ] || echo "time_to_walk.sh: $out is resumed with the seed it began with; --seed is for a new run" >&2
else
  train=("$cascade" train --robot "$robot" ${config:+--config "$config"} ${seed:+--seed "$seed"} --out "$out")
fi
[ "$threads" = 0 ] || train+=(--threads "$threads")
mkdir -p "$(dirname "$out")"
nice -n 5 "${train[@]}" > "$out.train.out" 2>&1 &
trainer=$!
trap 'kill -INT $trainer 2>/dev/null || true' EXIT
start=$(date +%s)

# Prints "pass" when the policy walks every command within 0.1 m/s RMS, else "fail", and
# writes one line per command to stderr.
check_grid() {
  local policy=$1 ok=1 x y line rx ry
  for x in ${vx//,/ }; do
    for y in ${vy//,/ }; do
      line=$("$cascade" run --policy "$policy" --seconds 20 --vx "$x" --vy "$y" 2>&1 || true)
      rx=$(sed -n 's/.*rmse vx \([0-9.]*\) m\/s, vy \([0-9.]*\) m\/s.*/\1/p' <<<"$line")
      ry=$(sed -n 's/.*rmse vx \([0-9.]*\) m\/s, vy \([0-9.]*\) m\/s.*/\2/p' <<<"$line")
      if ! grep -q "^walked" <<<"$line" || [ -z "$rx" ] || awk -v a="$rx" -v b="$ry" 'BEGIN{exit !(a > 0.1 || b > 0.1)}'; then
        ok=0
      fi
      echo "  ($x, $y): $(grep -o '^walked[^:]*\|^FELL[^(]*' <<<"$line") rmse vx ${rx:--} vy ${ry:--}" >&2
    done
  done
  [ $ok = 1 ] && echo pass || echo fail
}

# progress.csv columns of update U: wall_seconds, episodes, sim_steps, policy_queries.
row_of() { awk -F, -v u="$1" 'NR > 1 && $1 == u { print $5, $2, $3, $4 }' "$out/progress.csv"; }

seen=""
result="not reached"
while kill -0 $trainer 2>/dev/null; do
  sleep "$check_every"
  elapsed=$(( $(date +%s) - start ))
  if [ -f "$out/best.json" ]; then
    update=$(sed -n 's/.*"update": *\([0-9]*\).*/\1/p' "$out/best.json" | tail -n 1)
    if [ -n "$update" ] && [ "$update" != "$seen" ]; then
      seen=$update
      mkdir -p "$out/candidates"
      cp "$out/best.json" "$out/candidates/best_$update.json"
      echo "best.json is now update $update ($(row_of "$update" | awk '{printf "%.0f s of training", $1}')); checking the grid"
      verdict=$(check_grid "$out/candidates/best_$update.json")
      [ -f "$out/time_to_walk.csv" ] || echo "update,wall_seconds,episodes,sim_steps,policy_queries,grid" > "$out/time_to_walk.csv"
      echo "$update,$(row_of "$update" | tr ' ' ','),$verdict" >> "$out/time_to_walk.csv"
      if [ "$verdict" = pass ]; then result="update $update"; break; fi
    fi
  fi
  [ "$elapsed" -lt $((budget * 60)) ] || break
done
kill -INT $trainer 2>/dev/null || true
wait $trainer 2>/dev/null || true
trap - EXIT

echo
echo "time to walk, $robot (grid v_x {$vx} x v_y {$vy}, 20 s each, RMS <= 0.1 m/s):"
if [ "$result" = "not reached" ]; then
  echo "  not reached within ${budget} min; last checked best.json: update ${seen:-none}"
else
  read -r wall episodes steps queries <<<"$(row_of "${result#update }")"
  printf '  first passing policy: %s\n  wall time     %8.0f s (%.2f h) on %s threads\n  episodes      %8d\n  sim steps     %8.3g\n  policy queries %7.3g\n' \
    "$result" "$wall" "$(awk -v w="$wall" 'BEGIN{print w/3600}')" "$( [ "$threads" = 0 ] && nproc || echo "$threads")" \
    "$episodes" "$steps" "$queries"
fi
echo "  paper (Table 6, Cassie): 3 h on one 12-core CPU, 0.6e7 samples (policy queries)"
echo "  per check: $out/time_to_walk.csv; candidates: $out/candidates/"
