#!/usr/bin/env bash
# Training across the ranks of an MPI job: bash mpi_train_test.sh <cascade> <mpiexec> <case>.
#   same_bits  mpirun -n 3 cascade train gives the single-process run's progress rows
#              (wall time aside), policies and checkpoint, with a population (10) and an
#              evaluation (3) that 3 ranks do not divide evenly.
#   search_guard  the same with a gait search under its own guard (gait_search.min_phase).
#   resume     a run started on 3 ranks continues alone, and one started alone continues on
#              3 ranks, to the same bits as the run never stopped.
#   report     mpirun -n 3 cascade report --quick writes the single-process report, byte for
#              byte (its runs spread over the ranks).
#   report_robot_set  the same for a policy trained with a robot_set, out of its run folder.
#   other_commands  a command other than train and report refuses to run under mpirun, in one line.
#   rank_dies  a serving rank killed with SIGKILL ends the whole job within seconds, with a
#              message naming the rank; the last checkpoint resumes.
set -u
cascade="$1"
mpiexec="$2"
case_name="$3"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
fail() { echo "FAIL ($case_name): $*"; exit 1; }

# A small Rabbit run: short episodes, one thread per rank.
args=(--robot rabbit --threads 1 --set episode.steps=600 --set es.population=10 --set eval_episodes=3
      --set pool.count=4 --set checkpoint_every=1)
mpi() { "$mpiexec" --oversubscribe --allow-run-as-root -n 3 "$cascade" "$@"; }
rows() { cut -d, -f1-4,6- "$1"; }  # Every column but wall_seconds.
# The checkpoint without its wall time and the checksums that cover it; a policy without
# the command line that started the run (a resumed run keeps its first one).
checkpoint() { sed -E 's/"(progress_)?checksum": *"[0-9a-f]+"//g; s/"wall_seconds": *[0-9.e+-]+//g; s/"command": *"[^"]*"//g' "$1"; }
policy() { grep -v '^ *"command": ' "$1"; }
same_run() {  # same_run <reference folder> <folder>
  cmp -s <(rows "$1/progress.csv") <(rows "$2/progress.csv") || {
    diff <(rows "$1/progress.csv") <(rows "$2/progress.csv") | head -6; fail "$2: progress rows differ"; }
  for f in best.json latest.json; do cmp -s <(policy "$1/$f") <(policy "$2/$f") || fail "$2/$f differs from $1/$f"; done
  cmp -s "$1/pool.json" "$2/pool.json" || fail "$2/pool.json differs"
  cmp -s <(checkpoint "$1/checkpoint.json") <(checkpoint "$2/checkpoint.json") || fail "$2: checkpoint differs"
}

case "$case_name" in
  same_bits)
    # The same --out path for both, so the policies' metadata (the command line) agree.
    "$cascade" train "${args[@]}" --updates 4 --out "$scratch/run" >"$scratch/one.log" 2>&1 || fail "single run failed"
    mv "$scratch/run" "$scratch/one"
    mpi train "${args[@]}" --updates 4 --out "$scratch/run" >"$scratch/mpi.log" 2>&1 || {
      cat "$scratch/mpi.log"; fail "mpirun run failed"; }
    [ "$(wc -l <"$scratch/run/progress.csv")" -eq 5 ] || fail "expected 4 progress rows"
    same_run "$scratch/one" "$scratch/run"
    ;;
  search_guard)
    # A gait search under a guard of its own (Cassie: Rabbit is planar and has no search):
    # every rank steps the search's episodes under it, so the job is the single run's bits.
    # 1500 steps (0.75 s) hold two steps, so the guard (0.32 s) changes the rows.
    guard=(--robot cassie --threads 1 --set episode.steps=1500 --set es.population=10 --set eval_episodes=3
           --set pool.count=4 --set checkpoint_every=1 --set gait_search.updates=2 --set gait_search.tries=1
           --set gait_search.min_phase=0.8 --updates 3)
    "$cascade" train "${guard[@]}" --out "$scratch/run" >"$scratch/one.log" 2>&1 || { cat "$scratch/one.log"; fail "single run failed"; }
    mv "$scratch/run" "$scratch/one"
    mpi train "${guard[@]}" --out "$scratch/run" >"$scratch/mpi.log" 2>&1 || { cat "$scratch/mpi.log"; fail "mpirun run failed"; }
    grep -q ',gait$' "$scratch/run/progress.csv" || fail "no gait search rows"
    same_run "$scratch/one" "$scratch/run"
    "$cascade" train "${guard[@]}" --set gait_search.min_phase=0 --out "$scratch/robot_guard" >/dev/null 2>&1 ||
      fail "single run under the robot's guard failed"
    cmp -s <(rows "$scratch/one/progress.csv") <(rows "$scratch/robot_guard/progress.csv") &&
      fail "the search's guard does not change the rows: the check cannot fail"
    ;;
  resume)
    "$cascade" train "${args[@]}" --updates 4 --out "$scratch/run" >/dev/null 2>&1 || fail "single run failed"
    mv "$scratch/run" "$scratch/one"
    mpi train "${args[@]}" --updates 2 --out "$scratch/run" >/dev/null 2>&1 || fail "mpirun start failed"
    "$cascade" train --resume "$scratch/run" --updates 4 >/dev/null 2>&1 || fail "single resume failed"
    same_run "$scratch/one" "$scratch/run"
    rm -rf "$scratch/run"
    "$cascade" train "${args[@]}" --updates 2 --out "$scratch/run" >/dev/null 2>&1 || fail "single start failed"
    mpi train --resume "$scratch/run" --updates 4 >"$scratch/mpi.log" 2>&1 || { cat "$scratch/mpi.log"; fail "mpirun resume failed"; }
    same_run "$scratch/one" "$scratch/run"
    ;;
  rank_dies)
    mpi train "${args[@]}" --set episode.steps=3000 --updates 100000 --out "$scratch/run" >"$scratch/mpi.log" 2>&1 &
    job=$!
    # Wait for a few checkpoints, then kill rank 1.
    for _ in $(seq 300); do
      [ "$(wc -l <"$scratch/run/progress.csv" 2>/dev/null || echo 0)" -ge 4 ] && break
      sleep 0.1
    done
    victim=""
    for pid in $(pgrep -f -- "--out $scratch/run"); do
      tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1' && victim=$pid
    done
    [ -n "$victim" ] || { kill -9 $job; fail "no rank 1 found"; }
    start=$(date +%s)
    kill -9 "$victim"
    for _ in $(seq 200); do kill -0 $job 2>/dev/null || break; sleep 0.1; done
    kill -0 $job 2>/dev/null && { pkill -9 -f -- "--out $scratch/run"; fail "the job still runs 20 s after rank 1 died"; }
    wait $job && fail "the job exited 0 after a rank died"
    echo "the job ended $(( $(date +%s) - start )) s after rank 1 was killed"
    grep -q 'rank 1' "$scratch/mpi.log" || { cat "$scratch/mpi.log"; fail "no message names rank 1"; }
    done_updates=$(( $(wc -l <"$scratch/run/progress.csv") - 1 ))
    "$cascade" train --resume "$scratch/run" --updates $((done_updates + 2)) >"$scratch/resume.log" 2>&1 || {
      cat "$scratch/resume.log"; fail "the run does not resume after the job died"; }
    ;;
  report)
    policy_file="$(dirname "$0")/../../policies/rabbit.json"
    report=(report --policy "$policy_file" --quick --no-video --threads 1)
    "$cascade" "${report[@]}" --out "$scratch/one" >"$scratch/one.log" 2>&1 || { cat "$scratch/one.log"; fail "single report failed"; }
    mpi "${report[@]}" --out "$scratch/mpi" >"$scratch/mpi.log" 2>&1 || { cat "$scratch/mpi.log"; fail "mpirun report failed"; }
    diff -r "$scratch/one" "$scratch/mpi" >"$scratch/diff.log" || { head -20 "$scratch/diff.log"; fail "the reports differ"; }
    [ -s "$scratch/mpi/report.json" ] || fail "no report.json"
    ;;
  report_robot_set)
    # A policy trained with a robot_set, out of its run folder: every rank loads the robot
    # with the values it was trained with.
    "$cascade" train "${args[@]}" --updates 1 --set robot_set.gait.min_phase=0.45 --out "$scratch/set_run" \
      >/dev/null 2>&1 || fail "the robot_set run failed"
    cp "$scratch/set_run/latest.json" "$scratch/set_policy.json"
    report=(report --policy "$scratch/set_policy.json" --quick --no-video --threads 1)
    "$cascade" "${report[@]}" --out "$scratch/set_one" >"$scratch/one.log" 2>&1 || { cat "$scratch/one.log"; fail "single report failed"; }
    mpi "${report[@]}" --out "$scratch/set_mpi" >"$scratch/mpi.log" 2>&1 || { cat "$scratch/mpi.log"; fail "mpirun report with a robot_set failed"; }
    diff -r "$scratch/set_one" "$scratch/set_mpi" >"$scratch/diff.log" || { head -20 "$scratch/diff.log"; fail "the robot_set reports differ"; }
    grep -q '"gait.min_phase": 0.45' "$scratch/set_mpi/report.json" || fail "report.json lacks the robot_set"
    ;;
  other_commands)
    mpi info --robot rabbit >"$scratch/out.log" 2>&1 && fail "info ran under mpirun"
    grep -q "^cascade: error: under mpirun only 'cascade train' and 'cascade report' use the ranks; run 'info' without mpirun$" \
      "$scratch/out.log" || { cat "$scratch/out.log"; fail "no one-line error"; }
    # Rank 0 cannot re-run itself under xvfb-run inside the job: the video needs a display.
    env -u DISPLAY "$mpiexec" --oversubscribe --allow-run-as-root -n 2 "$cascade" report \
      --policy "$(dirname "$0")/../../policies/rabbit.json" --quick --out "$scratch/video" >"$scratch/video.log" 2>&1 &&
      fail "a report with video ran under mpirun without a display"
    grep -q "^cascade: error: under mpirun the video needs a display on rank 0's machine: run 'xvfb-run -a mpirun ...', or pass --no-video$" \
      "$scratch/video.log" || { cat "$scratch/video.log"; fail "no one-line error about the display"; }
    [ -e "$scratch/video" ] && fail "the refused report left a folder"
    ;;
  *) fail "unknown case" ;;
esac
echo "ok $case_name"
