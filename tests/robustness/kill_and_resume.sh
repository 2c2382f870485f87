#!/usr/bin/env bash
# kill -9 at many moments of a training run, then --resume: every interrupted run must end
# with the same progress rows (wall time aside) and the same final policy as an
# uninterrupted one, with no temporary file left behind. The moments are named crash
# points (CASCADE_CRASH_AT, see io::CrashPoint): the pool built but not saved, torn and
# whole-but-unrenamed atomic writes (config, pool, checkpoints, policies), the end of an
# update's rollouts, and just after a progress row.
# Usage: bash kill_and_resume.sh <path to cascade>
set -u
cascade="$1"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

cat >"$scratch/tiny.toml" <<'TOML'
robot = "rabbit"
updates = 6
threads = 2
checkpoint_every = 2
eval_every = 1
eval_episodes = 2
[es]
population = 4
[episode]
steps = 400
[pool]
count = 2
settle_seconds = 0.5
TOML

# progress.csv without its wall_seconds column (5th), and the final policy's numbers.
fingerprint() {
  cut -d, -f1-4,6- "$1/progress.csv"
  grep -o '"parameters": *\[[^]]*\]' "$1/latest.json" 2>/dev/null || sed -n '/"layers"/,/"metadata"/p' "$1/latest.json"
}

"$cascade" train --config "$scratch/tiny.toml" --out "$scratch/reference" >"$scratch/reference.log" 2>&1 ||
  { cat "$scratch/reference.log"; echo "FAIL: the reference run"; exit 1; }
fingerprint "$scratch/reference" >"$scratch/reference.txt"
[ "$(grep -c '"weights"' "$scratch/reference.txt")" -ge 2 ] || { echo "FAIL: no policy weights in the fingerprint"; exit 1; }
[ "$(wc -l <"$scratch/reference/progress.csv")" -eq 7 ] || { echo "FAIL: the reference has no 6 rows"; exit 1; }

# continue_run <label> <folder>: takes an interrupted run to its end the way a user would,
# then compares it with the uninterrupted one. A start that left nothing behind, or was
# stopped before its first files were written (nothing trained), is started again with the
# same command; anything else is resumed.
continue_run() {
  local label="$1" run="$2" restart=1
  if [ -d "$run" ]; then
    restart=0
    if ! "$cascade" train --resume "$run" >"$run.resume.log" 2>&1; then
      if ! grep -q 'stopped before its start was written.*run the same `cascade train` command' "$run.resume.log"; then
        fail "$label: --resume failed: $(tail -1 "$run.resume.log")"
        return
      fi
      restart=1
    fi
  fi
  if [ "$restart" -eq 1 ]; then
    "$cascade" train --config "$scratch/tiny.toml" --out "$run" >"$run.restart.log" 2>&1 ||
      { fail "$label: the new start failed: $(tail -1 "$run.restart.log")"; return; }
  fi
  fingerprint "$run" >"$run.txt"
  cmp -s "$run.txt" "$scratch/reference.txt" || fail "$label: the resumed run differs from the uninterrupted one"
  local left
  left=$(find "$run" -name '*.tmp.*' -o -name '*.part')
  [ -z "$left" ] || fail "$label: temporary files left: $left"
}

for plan in pool-built atomic-write:1 atomic-write:2 atomic-write:3 atomic-write:4 atomic-write:6 atomic-write:9 \
            atomic-write-half:1 atomic-write-half:2 atomic-write-half:3 atomic-write-half:5 atomic-write-half:8 \
            rollouts-done:1 rollouts-done:4 progress-row:1 progress-row:2 progress-row:5; do
  run="$scratch/run-${plan//:/-}"
  { CASCADE_CRASH_AT="$plan" "$cascade" train --config "$scratch/tiny.toml" --out "$run" >"$run.log" 2>&1; } 2>/dev/null
  code=$?
  if [ "$code" -ne 137 ]; then
    fail "$plan: the crash point was not reached (exit $code)"
    continue
  fi
  continue_run "$plan" "$run"
done
# A full disk (a file size limit stands in for it, SIGXFSZ ignored by cascade) at two sizes:
# the run stops with one line naming the file it could not write, keeps its last
# checkpoint, and resumes to the uninterrupted result.
for blocks in 40 200; do
  run="$scratch/full-$blocks"
  (ulimit -f "$blocks"; exec "$cascade" train --config "$scratch/tiny.toml" --out "$run") >"$run.log" 2>&1
  code=$?
  if [ "$code" -ne 1 ] || ! grep -q '^cascade: error: .*: write failed (File too large)' "$run.log"; then
    cat "$run.log"
    fail "full disk ($blocks KiB): exit $code: $(tail -1 "$run.log")"
    continue
  fi
  continue_run "full disk ($blocks KiB)" "$run"
done
[ "$failures" -eq 0 ] || exit 1
echo "all interrupted runs resumed to the uninterrupted result"
