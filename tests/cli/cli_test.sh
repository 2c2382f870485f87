#!/usr/bin/env bash
# CLI smoke tests: bash cli_test.sh <path to cascade> <case>. Checks the exit code and
# the output of one invocation; prints both on failure.
set -u
cascade="$1"
case_name="$2"
out="$(mktemp)"
scratch="$(mktemp -d)"
policies="$(cd "$(dirname "$0")/../../policies" && pwd)"
trap 'rm -rf "$out" "$scratch"' EXIT

run() {  # run <args...>: runs cascade, stdout and stderr into $out, sets $code.
  "$cascade" "$@" >"$out" 2>&1
  code=$?
}
fail() {
  echo "FAIL ($case_name): $*"
  echo "--- exit code $code; output:"
  cat "$out"
  exit 1
}
# write_stl FILE: a binary STL tetrahedron (80-byte header, 4 triangles of normal, 3
# vertices and 2 bytes), a decorative mesh for a model to name.
write_stl() {
  { head -c 80 /dev/zero; printf '\x04\x00\x00\x00'
    local z='\x00\x00\x00\x00' t='\xcd\xcc\xcc\x3d'  # 0.0f and 0.1f
    for tri in "$z$z$z $t$z$z $z$t$z" "$z$z$z $z$t$z $z$z$t" "$z$z$z $z$z$t $t$z$z" "$t$z$z $z$z$t $z$t$z"; do
      set -- $tri; printf "$z$z$z$1$2$3\x00\x00"
    done; } >"$1"
}
expect_code() { [ "$code" -eq "$1" ] || fail "expected exit code $1"; }
expect_output() { grep -Eq -- "$1" "$out" || fail "output does not match /$1/"; }

case "$case_name" in
  info_cassie)
    run info --robot cassie
    expect_code 0
    expect_output '^actuators +10$'
    expect_output '20 independent'
    expect_output 'total mass +33\.3'
    ;;
  stand_unknown_robot)
    run stand --robot nope
    expect_code 1
    expect_output 'unknown robot'
    expect_output 'cassie'
    ;;
  stand_rabbit)
    run stand --robot rabbit --seconds 2
    expect_code 0
    expect_output 'stood after 2\.0 s'
    expect_output '^OK'
    # Sliding down a slope is not standing, whatever the height says.
    run stand --robot rabbit --seconds 3 --slope 10 --tolerance 1
    expect_code 3
    expect_output 'feet slid [0-9.]+ m \(more than --max-slide 0.02 m\)'
    expect_output '^FAILED'
    ;;
  stand_bad_option)
    run stand --robot cassie --bogus
    [ "$code" -ne 0 ] || fail "expected a non-zero exit code"
    expect_output 'bogus'
    ;;
  train_help)
    run train --help
    expect_code 0
    expect_output '--resume'
    expect_output '--set'
    expect_output 'es.sigma=0.05'
    ;;
  train_bad_set)
    run train --robot rabbit --out "$scratch/run" --set es.sigmaa=0.1
    expect_code 1
    expect_output '^cascade: error: --set es.sigmaa=0.1: es.sigmaa: unknown key$'
    [ "$(wc -l <"$out")" -eq 1 ] || fail "expected a one-line error"
    [ ! -e "$scratch/run" ] || fail "a rejected config must not create the run folder"
    run train --robot rabbit --out "$scratch/run" --set es.population=7
    expect_code 1
    expect_output 'es.population must be even'
    run train --robot rabbit --out "$scratch/run" --set robot=cassie
    expect_code 1
    expect_output '^cascade: error: --robot rabbit and --set robot=cassie disagree: give the robot once$'
    [ ! -e "$scratch/run" ] || fail "a rejected config must not create the run folder"
    ;;
  train_tiny_and_resume)
    run train --robot rabbit --out "$scratch/run" --threads 2 --updates 1 --set es.population=4 \
      --set episode.steps=1000 --set pool.count=2 --set eval_every=1
    expect_code 0
    expect_output '^update 1/1 '
    expect_output '^best policy +.*/run/best.json$'
    [ -s "$scratch/run/checkpoint.json" ] || fail "no checkpoint.json"
    # Rabbit's robot.toml [commands] (forward only) sets the episode ranges; --set wins.
    grep -q '^vx_min = 0.1$' "$scratch/run/config.toml" || fail "config.toml: vx_min is not Rabbit's 0.1"
    grep -q '^vx_max = 0.9$' "$scratch/run/config.toml" || fail "config.toml: vx_max is not Rabbit's 0.9"
    run train --robot rabbit --out "$scratch/run2" --updates 1 --set es.population=4 --set episode.steps=100 \
      --set pool.count=1 --set episode.vx_max=0.5
    expect_code 0
    grep -q '^vx_max = 0.5$' "$scratch/run2/config.toml" || fail "config.toml: --set episode.vx_max lost"
    run train --robot rabbit --out "$scratch/run"
    expect_code 1
    expect_output 'not empty'
    run train --resume "$scratch/run" --seed 3
    expect_code 1
    expect_output '--seed cannot be combined with --resume'
    run train --resume "$scratch/run" --updates 2
    expect_code 0
    expect_output '^resuming .* at update 1/2$'
    expect_output '^update 2/2 '
    run train --resume "$scratch/run"
    expect_code 0
    expect_output 'the run is complete'
    ;;
  bench_training)
    printf '[episode]\nsteps = 400\n[pool]\ncount = 2\nsettle_seconds = 0.5\n[es]\npopulation = 4\n' >"$scratch/tiny.toml"
    run bench --robot rabbit --seconds 0.05 --repetitions 1 --training --config "$scratch/tiny.toml" --updates 2 \
      --threads 2
    expect_code 0
    expect_output '^  mj_step, standing robot +[0-9]+ steps/s'
    expect_output '^  1 thread +[0-9]+ steps/s'
    expect_output '^  2 threads +[0-9]+ steps/s'
    expect_output '^  raw mj_step, training states +[1-9][0-9]* steps/s.*\([1-9][0-9]* states of those episodes'
    expect_output '^  raw mj_step, training, 2 threads +[0-9]+ steps/s.*x one core\)$'
    expect_output '^  1 thread / raw mj_step +[0-9.]+ % of the training states. \(per CPU and repetition [0-9.]+\.\.[0-9.]+\), [0-9.]+ % of the standing robot.s \([0-9.]+ % of mj_step timed inside the episodes\)$'
    expect_output '^  repetition 1/1: 1 thread( on cpu [0-9]+)? [0-9]+ steps/s \([0-9.]+ % of raw on its states\).*; 2 threads [0-9]+ \([0-9.]+x one thread\)$'
    expect_output '^  where 1 thread.s time goes +[0-9.]+ % inside mj_step'
    expect_output '^  2 threads / \(2 x 1 thread\) +[0-9.]+ %  \([0-9.]+x one thread; per repetition [0-9.]+\.\.[0-9.]+\)$'
    expect_output '^  mj_step, standing, 2 threads +[0-9]+ steps/s.*x one core'
    expect_output '^  mj_step inside, 2 threads +[0-9]+ steps/s.*% per thread\)$'
    tmp=$(grep -o '/[^ ]*cascade-bench-[A-Za-z0-9]*' "$out" | head -1)
    [ -n "$tmp" ] && [ ! -e "$tmp" ] || fail "the temporary run folder $tmp was not removed"
    run bench --robot rabbit --training --config "$scratch/missing.toml"
    expect_code 1
    expect_output 'missing.toml'
    # The config's robot_set reaches the robot bench measures.
    printf '[robot_set]\ngait.min_phse = 0.3\n' >"$scratch/set.toml"
    run bench --robot rabbit --training --config "$scratch/set.toml"
    expect_code 1
    expect_output "^cascade: error: .*/rabbit/robot.toml: gait.min_phse: unknown key \(with the config's robot_set applied\)$"
    ;;
  outputs_protected)
    run policy init --robot cassie --out "$scratch/p.json"
    expect_code 0
    cp "$scratch/p.json" "$scratch/before.json"
    run policy init --robot cassie --out "$scratch/p.json"
    expect_code 1
    expect_output "^cascade: error: $scratch/p.json: exists: pass --force to replace it$"
    run policy init --robot cassie --out "$scratch/p.json" --force
    expect_code 0
    cp "$policies/cassie_step_in_place.toml" "$scratch/c.toml"
    run policy fixed --robot cassie --coefficients "$scratch/c.toml" --out "$scratch/c.toml" --force
    expect_code 1
    expect_output 'is also an input'
    cmp -s "$scratch/c.toml" "$policies/cassie_step_in_place.toml" || fail "the coefficients file changed"
    ln -s "$scratch/before.json" "$scratch/link.csv"
    run run --policy "$policies/cassie.json" --seconds 0.1 --csv "$scratch/link.csv"
    expect_code 1
    expect_output 'link.csv: is a symbolic link'
    [ -L "$scratch/link.csv" ] || fail "the link was replaced"
    cp "$policies/cassie.json" "$scratch/cassie.json"
    run run --policy "$scratch/cassie.json" --seconds 0.1 --csv "$scratch/cassie.json"
    expect_code 1
    expect_output 'is also an input'
    cmp -s "$scratch/cassie.json" "$policies/cassie.json" || fail "the policy was overwritten"
    run pool --robot rabbit --out "$scratch/p.json" --count 1
    expect_code 1
    expect_output 'exists: pass --force'
    ;;
  full_disk_keeps_old)
    # A 1-block file size limit stands in for a full disk: the write fails, the old CSV stays.
    echo old >"$scratch/keep.csv"
    (ulimit -f 1; "$cascade" run --policy "$policies/cassie.json" --seconds 3 --csv "$scratch/keep.csv") >"$out" 2>&1
    code=$?
    expect_code 1
    expect_output '^cascade: error: .*File too large'
    [ "$(cat "$scratch/keep.csv")" = old ] || fail "the old CSV was changed"
    [ ! -e "$scratch/keep.csv.part" ] || fail "a .part was left behind"
    (ulimit -f 1; "$cascade" stand --robot rabbit --seconds 3 --csv "$scratch/keep.csv") >"$out" 2>&1
    code=$?
    expect_code 1
    [ "$(cat "$scratch/keep.csv")" = old ] || fail "stand changed the old CSV"
    [ ! -e "$scratch/keep.csv.part" ] || fail "stand left a .part behind"
    # An evaluation cut short by the disk names the file and leaves no summary.json (the
    # mark of a whole evaluation) and no temporary file.
    (ulimit -f 20; "$cascade" eval --policy "$policies/cassie_step_in_place.json" --scenario step_in_place \
      --out "$scratch/ev") >"$out" 2>&1
    code=$?
    expect_code 1
    expect_output "^cascade: error: $scratch/ev/timeseries.csv: write failed \\(File too large\\)"
    [ ! -e "$scratch/ev/summary.json" ] || fail "summary.json written for a cut-short evaluation"
    [ -z "$(find "$scratch/ev" -name '*.tmp.*' -o -name '*.part')" ] || fail "temporary files left in $scratch/ev"
    ;;
  typo_suggests)
    run trian --robot rabbit
    expect_code 1
    expect_output "did you mean 'train'\?"
    run run --policy "$policies/cassie.json" --secnds 3
    expect_code 1
    expect_output 'did you mean --seconds for --secnds\?'
    run policy int --robot cassie
    expect_code 1
    expect_output "did you mean 'init'\?"
    ;;
  numbers_checked)
    run bench --robot rabbit --seconds nan
    expect_code 1
    expect_output '^cascade: error: --seconds: must be a finite number \(got nan\)'
    # A coefficients file with a key nobody reads (a misspelt role) is refused, naming it.
    sed 's/^swing_knee =/swing_kneee =/' "$policies/cassie_step_in_place.toml" >"$scratch/typo.toml"
    run policy fixed --robot cassie --coefficients "$scratch/typo.toml" --out "$scratch/typo.json"
    expect_code 1
    expect_output 'typo.toml: coefficients.swing_kneee: unknown key \(the roles of cassie: swing_hip_roll, '
    [ ! -e "$scratch/typo.json" ] || fail "a policy was written from a file with a typo"
    run run --policy "$policies/cassie.json" --vx nan
    expect_code 1
    expect_output '^cascade: error: --vx: must be a finite number \(got nan\)'
    run run --policy "$policies/cassie.json" --seconds -1
    expect_code 1
    expect_output '^cascade: error: --seconds: must be in \[0.001, 3600\] \(got -1\)'
    run stand --robot cassie --slope 89
    expect_code 1
    expect_output 'slope: must be in \[-45, 45\]'
    run render --policy "$policies/cassie.json" --out "$scratch/r.mp4" --fps 1e9
    expect_code 1
    expect_output 'fps: must be in \[1, 240\]'
    [ ! -e "$scratch/r.mp4" ] && [ ! -e "$scratch/r.mp4.part" ] || fail "a refused render left a file"
    ;;
  eval_help)
    run eval --help
    expect_code 0
    expect_output '--scenario'
    expect_output '--video'
    expect_output 'summary.json'
    expect_output '^  forward +constant'
    ;;
  eval_list)
    run eval --list
    expect_code 0
    expect_output '^  forward +constant v_x = 0.3 m/s'
    expect_output '^  speed_profile +Fig. 7'
    run eval --show forward
    expect_code 0
    expect_output '^duration = 20.0$'
    ;;
  eval_bad_scenario)
    printf '[[push]]\nstart = 1\nforce = [1, 2, 3]\nframe = "body"\n' >"$scratch/bad.toml"
    run eval --policy "$policies/cassie_step_in_place.json" --scenario "$scratch/bad.toml" --out "$scratch/out"
    expect_code 1
    expect_output "^cascade: error: $scratch/bad.toml: push\\[0\\]\\.frame: expected \"world\" or \"heading\"$"
    [ "$(wc -l <"$out")" -eq 1 ] || fail "expected a one-line error"
    [ ! -e "$scratch/out" ] || fail "a rejected scenario must not create the output folder"
    run eval --policy "$policies/cassie_step_in_place.json" --scenario no_such --out "$scratch/out"
    expect_code 1
    expect_output "no built-in scenario of that name.*speed_profile"
    run eval --scenario forward --out "$scratch/out"
    expect_code 1
    expect_output 'needs --policy'
    ;;
  eval_short)
    printf 'name = "short"\nduration = 3.0\n[[push]]\nstart = 2.5\nduration = 0.1\nforce = [0, 40, 0]\nframe = "heading"\n' \
      >"$scratch/short.toml"
    run eval --policy "$policies/cassie_step_in_place.json" --scenario "$scratch/short.toml" --out "$scratch/out"
    expect_code 0
    expect_output '^walked 3\.0 s'
    expect_output 'rmse vx [0-9.]+ m/s'
    for f in summary.json timeseries.csv steps.csv velocity.png joints.png base.png plots.gp; do
      [ -s "$scratch/out/$f" ] || fail "no $f"
    done
    grep -q '"fell": false' "$scratch/out/summary.json" || fail "summary.json: fell is not false"
    grep -q '"robot": "cassie"' "$scratch/out/summary.json" || fail "summary.json: robot is not cassie"
    grep -q '"pushes": 1' "$scratch/out/summary.json" || fail "summary.json: pushes is not 1"
    # An earlier evaluation is replaced only with --force; a video it left is removed.
    printf 'not this run'"'"'s video' >"$scratch/out/video.mp4"
    cp "$scratch/out/summary.json" "$scratch/summary_before.json"
    run eval --policy "$policies/cassie_step_in_place.json" --scenario "$scratch/short.toml" --out "$scratch/out"
    expect_code 1
    expect_output "^cascade: error: $scratch/out: holds an earlier run's output \\(summary.json\\): pass --force"
    cmp -s "$scratch/out/summary.json" "$scratch/summary_before.json" || fail "the refused eval changed summary.json"
    [ -e "$scratch/out/video.mp4" ] || fail "the refused eval removed video.mp4"
    run eval --policy "$policies/cassie_step_in_place.json" --scenario "$scratch/short.toml" --out "$scratch/out" --force
    expect_code 0
    [ ! -e "$scratch/out/video.mp4" ] || fail "the earlier run's video.mp4 is still there"
    expect_output "removed $scratch/out/video.mp4: an earlier run.s, not this one.s"
    run eval --policy "$policies/cassie_step_in_place.json" --scenario "$scratch/short.toml" --out "$scratch/short.toml"
    expect_code 1
    expect_output "short.toml: exists and is not a folder"
    ;;
  report_help)
    run report --help
    expect_code 0
    expect_output '--quick'
    expect_output '--threads'
    expect_output '--progress'
    expect_output '--grid-vx'
    expect_output '--grid-seconds'
    expect_output 'report.html'
    ;;
  report_bad_args)
    run report --out "$scratch/r"
    expect_code 1
    expect_output '^cascade: error: report needs --policy and --out'
    run report --policy "$policies/cassie_step_in_place.json" --out "$scratch/r" --progress "$scratch/none.csv"
    expect_code 1
    expect_output "^cascade: error: --progress $scratch/none.csv: no such file$"
    [ "$(wc -l <"$out")" -eq 1 ] || fail "expected a one-line error"
    printf 'update,episodes\n1,2\n' >"$scratch/bad.csv"
    run report --policy "$policies/cassie_step_in_place.json" --out "$scratch/r" --progress "$scratch/bad.csv" --no-video
    expect_code 1
    expect_output "^cascade: error: $scratch/bad.csv:1: no column 'sim_steps'"
    run report --policy "$scratch/none.json" --out "$scratch/r" --no-video
    expect_code 1
    expect_output 'none.json'
    run report --policy "$policies/cassie_step_in_place.json" --out "$scratch/r" --no-video --grid-vx -0.3,x,0.3
    expect_code 1
    expect_output "^cascade: error: --grid-vx -0.3,x,0.3: 'x' is not a speed in m/s"
    [ "$(wc -l <"$out")" -eq 1 ] || fail "expected a one-line error"
    run report --policy "$policies/cassie_step_in_place.json" --out "$scratch/r" --no-video --grid-vy 0.2,0
    expect_code 1
    expect_output '^cascade: error: command grid: vy commands must be finite and increasing \(got 0 m/s at index 1\)$'
    run report --policy "$policies/cassie_step_in_place.json" --out "$scratch/r" --no-video --grid-seconds 0
    expect_code 1
    expect_output '^cascade: error: command grid: duration must be in \(0, 3600\] s \(got 0\)$'
    [ "$(wc -l <"$out")" -eq 1 ] || fail "expected a one-line error"
    ;;
  report_quick)
    # The whole report, shrunk: every section, its plots and the walk video in one page.
    run report --policy "$policies/cassie_step_in_place.json" --out "$scratch/r" --quick --threads 2
    expect_code 0
    expect_output '^push recovery +[0-9]+/24 pushes survived'
    expect_output '^slopes +[0-9]/5 walked'
    expect_output '^command grid +[0-9]/4 commands walked 6 s, [0-9]/4 within 0.1 m/s'
    expect_output '^speed tracking +v_x rmse [0-9.]+ m/s'
    expect_output '^learning curve +skipped: no training progress.csv'
    expect_output '^report +.*/r/report.html'
    html="$scratch/r/report.html"
    for id in glance contents video speed cycle push slopes rough grid curve files; do
      grep -q "id=\"$id\"" "$html" || fail "report.html has no section $id"
    done
    images=$(grep -o 'src="data:image/png;base64,iVBORw0KGgo' "$html" | wc -l)
    [ "$images" -eq 6 ] || fail "report.html embeds $images PNG plots, expected 6"
    grep -q 'src="data:video/mp4;base64,' "$html" || fail "report.html embeds no video"
    [ -s "$scratch/r/walk.mp4" ] || fail "no walk.mp4"
    for f in report.json push_recovery/push_grid.csv push_recovery/push_recovery.png slopes/slopes.csv \
             slopes/slopes.png rough_terrain/rough_terrain.png limit_cycle/phase_portraits.png \
             speed_tracking/velocity.png speed_tracking/summary.json command_grid/command_grid.csv \
             command_grid/command_grid.png; do
      [ -s "$scratch/r/$f" ] || fail "no $f"
    done
    grep -q '"format": "cascade-report"' "$scratch/r/report.json" || fail "report.json: no format"
    grep -q '"quick": true' "$scratch/r/report.json" || fail "report.json: quick is not true"
    grep -q '"command_grid": {' "$scratch/r/report.json" || fail "report.json: no command_grid"
    ;;
  robot_check_video)
    # Rabbit's 4 actuated joints, 1 s each at 30 fps.
    run robot check --robot rabbit --video "$scratch/joints.mp4"
    expect_code 0
    expect_output '^joint directions: .*/joints\.mp4 \(each actuated joint swings'
    duration="$(ffprobe -v error -select_streams v:0 -show_entries stream=duration -of csv=p=0 "$scratch/joints.mp4")" ||
      fail "ffprobe cannot read joints.mp4"
    awk -v d="$duration" 'BEGIN { exit !(d >= 3.9 && d <= 4.2) }' || fail "duration $duration s, expected 4 s"
    ;;
  render_short)
    # 1 s at 640x360, 30 fps: ffprobe must see that size and about 1 s of frames.
    run render --policy "$policies/cassie_step_in_place.json" --seconds 1 --width 640 --height 360 \
      --out "$scratch/walk.mp4"
    expect_code 0
    expect_output '^video: .*/walk\.mp4 \([0-9]+ frames\)$'
    expect_output '^walked 1\.0 s'
    [ -s "$scratch/walk.mp4" ] || fail "no walk.mp4, or it is empty"
    [ ! -e "$scratch/walk.mp4.part" ] || fail "the temporary walk.mp4.part was left behind"
    probe="$(ffprobe -v error -select_streams v:0 -show_entries stream=width,height,duration -of csv=p=0 \
      "$scratch/walk.mp4")" || fail "ffprobe cannot read walk.mp4"
    IFS=, read -r width height duration <<<"$probe"
    [ "$width" = 640 ] && [ "$height" = 360 ] || fail "frame size ${width}x${height}, expected 640x360"
    awk -v d="$duration" 'BEGIN { exit !(d >= 0.9 && d <= 1.15) }' || fail "duration $duration s, expected about 1 s"
    ;;
  render_bad_policy)
    run render --policy "$scratch/missing.json" --seconds 1 --out "$scratch/walk.mp4"
    expect_code 1
    expect_output "^cascade: error: .*$scratch/missing.json"
    [ ! -e "$scratch/walk.mp4" ] || fail "a failed render must not leave a video"
    run render --policy "$policies/cassie_step_in_place.json" --scenario forward --vx 0.3 --out "$scratch/walk.mp4"
    expect_code 1
    expect_output 'with --scenario'
    ;;
  eval_cleans_dead_temporaries)
    # A write killed before its rename leaves "<file>.tmp.<pid>"; the next eval into the
    # folder removes those of dead processes and keeps a live one's.
    mkdir -p "$scratch/e/sub"
    sleep 30 & live=$!
    dead=$(bash -c 'echo $$')
    : >"$scratch/e/summary.json.tmp.$dead"
    : >"$scratch/e/sub/steps.csv.tmp.$dead"
    : >"$scratch/e/timeseries.csv.tmp.$live"
    : >"$scratch/e/notes.tmp.txt"
    run eval --policy "$policies/cassie.json" --scenario forward --out "$scratch/e"
    kill $live 2>/dev/null
    expect_code 0
    expect_output 'removed 2 temporaries an interrupted earlier run left in'
    [ ! -e "$scratch/e/summary.json.tmp.$dead" ] && [ ! -e "$scratch/e/sub/steps.csv.tmp.$dead" ] ||
      fail "a dead process's temporary is still there"
    [ -e "$scratch/e/timeseries.csv.tmp.$live" ] || fail "a live process's temporary was removed"
    [ -e "$scratch/e/notes.tmp.txt" ] || fail "a file that is no temporary was removed"
    ;;
  layer_section_typo)
    # Each layer reads its own section of robot.toml, and every command that loads a robot
    # reads them all first: a typo in any of them stops it, naming the file and the key.
    cp -r "$(dirname "$policies")/models/rabbit" "$scratch/bot"
    sed -i 's/^\[regulator\]$/[regulator]\nkp_torso_rol = 1/' "$scratch/bot/robot.toml"
    for command in "stand --robot $scratch/bot --seconds 0.1" "run --robot $scratch/bot --policy $policies/rabbit.json --seconds 0.1" \
                   "robot check --robot $scratch/bot" "train --robot $scratch/bot --out $scratch/run --updates 1"; do
      run $command
      expect_code 1
      expect_output "(^cascade: error: |description and MJCF +)$scratch/bot/robot.toml: regulator.kp_torso_rol: unknown key"
    done
    [ ! -e "$scratch/run" ] || fail "train left a run folder behind"
    cp "$(dirname "$policies")/models/rabbit/robot.toml" "$scratch/bot/robot.toml"
    sed -i 's/^\[termination\]$/[termination]\nmin_height = "low"/;s/^min_height = 0.55$//' "$scratch/bot/robot.toml"
    run stand --robot "$scratch/bot" --seconds 0.1
    expect_code 1
    expect_output "^cascade: error: $scratch/bot/robot.toml: termination.min_height: expected a number"
    ;;
  train_known_gait_search)
    # A run from a known gait does not search one: by default the search is dropped (and
    # config.toml says so); asked for explicitly, it is an error before any folder is made.
    tiny="--set episode.steps=200 --set pool.count=2 --set es.population=2 --threads 1"
    run train --robot cassie --out "$scratch/run" --updates 1 $tiny --set init_policy="$policies/cassie.json"
    expect_code 0
    grep -q '^updates = 0$' "$scratch/run/config.toml" || fail "config.toml: the gait search was not dropped"
    grep -q 'init_policy starts from a known gait: no gait search' "$scratch/run/train.log" || fail "train.log: no note"
    run train --robot cassie --out "$scratch/run2" --updates 1 $tiny --set init_policy="$policies/cassie.json" \
        --set gait_search.updates=4
    expect_code 1
    expect_output 'gait_search.updates and init_policy: a run from a known gait does not search one'
    [ ! -e "$scratch/run2" ] || fail "a run folder was made"
    # The search's own guard with no search to use it: said, not silently dropped.
    run train --robot cassie --out "$scratch/run3" --updates 1 $tiny --set init_policy="$policies/cassie.json" \
        --set gait_search.min_phase=0.8
    expect_code 0
    expect_output '^cascade train: warning: gait_search.min_phase = 0.8 has no effect: the run has no gait search \(it starts from init_policy\)$'
    grep -q 'warning: gait_search.min_phase = 0.8 has no effect' "$scratch/run3/train.log" || fail "train.log: no warning"
    ! grep -q 'has no effect' "$scratch/run/train.log" || fail "a warning without gait_search.min_phase"
    ;;
  train_robot_set)
    # A variant of a robot is part of the run's config: robot_set changes robot.toml values,
    # the run folder's robot.toml carries them (so a resume sees them), and a misspelt key
    # or a bad value stops the run before any folder is made.
    tiny="--set episode.steps=200 --set pool.count=2 --set es.population=2 --threads 1"
    run train --robot rabbit --out "$scratch/run" --updates 1 $tiny --set robot_set.gait.min_phase=0.375 \
        --set robot_set.reward.guard_hold=0.5
    expect_code 0
    expect_output ' steps per episode, 1 thread$'
    grep -q ', 1 thread, population 2,' "$scratch/run/train.log" || fail "train.log: not '1 thread'"
    grep -q '^min_phase = 0.375$' "$scratch/run/robot.toml" || fail "robot.toml lacks the set min_phase"
    grep -q '^guard_hold = 0.5$' "$scratch/run/robot.toml" || fail "robot.toml lacks the set guard_hold"
    grep -q '^gait.min_phase = 0.375$' "$scratch/run/config.toml" || fail "config.toml lacks robot_set"
    run train --resume "$scratch/run" --updates 2
    expect_code 0
    grep -q 'resumed at update 1 with 1 thread: ' "$scratch/run/train.log" || fail "train.log: no resume with 1 thread"
    grep -q '^min_phase = 0.375$' "$scratch/run/robot.toml" || fail "the resume lost the set min_phase"
    # The policy carries its robot_set: out of the run folder it runs on models/rabbit with
    # the same values, so it walks as it does on the run's robot.toml alone.
    walk_of() { grep -v 'robot_set' "$out" | sed 's/; [0-9.]* s wall$//'; }  # What the robot did.
    run run --policy "$scratch/run/latest.json" --seconds 3 --no-robot-set
    expect_code 0
    expect_output "^cascade: --no-robot-set: .*/run is the run folder's copy of the robot, whose robot.toml has the robot_set the run trained with \(gait.min_phase = 0.375, reward.guard_hold = 0.5\); name another robot with --robot$"
    walk_of >"$scratch/in_folder.txt"
    mkdir "$scratch/elsewhere" && cp "$scratch/run/latest.json" "$scratch/elsewhere/p.json"
    run run --policy "$scratch/elsewhere/p.json" --seconds 3
    expect_code 0
    expect_output "^cascade: .*/elsewhere/p.json was trained with robot_set gait.min_phase = 0.375, reward.guard_hold = 0.5; rabbit runs with them$"
    walk_of | diff "$scratch/in_folder.txt" - >/dev/null || fail "out of its run folder the policy walks differently"
    run run --policy "$scratch/elsewhere/p.json" --seconds 3 --robot rabbit  # A named robot gets them too.
    expect_output "^cascade: .*/elsewhere/p.json was trained with robot_set .*; rabbit runs with them$"
    walk_of | diff "$scratch/in_folder.txt" - >/dev/null || fail "on --robot rabbit the policy walks differently"
    # Without it (a table this version does not know is skipped), models/rabbit's own values.
    sed 's/\[robot_set\]/[robot_sex]/' "$scratch/run/latest.json" >"$scratch/elsewhere/plain.json"
    run run --policy "$scratch/elsewhere/plain.json" --seconds 3
    expect_code 0
    ! grep -q 'robot_set' "$out" || fail "a policy without robot_set says it has one"
    walk_of | diff "$scratch/in_folder.txt" - >/dev/null && fail "min_phase 0.375 and 0.5 walk alike: the check cannot fail"
    walk_of >"$scratch/plain.txt"
    # --no-robot-set: robot.toml's own values, as for a policy that records none.
    run run --policy "$scratch/elsewhere/p.json" --seconds 3 --no-robot-set
    expect_code 0
    expect_output "^cascade: --no-robot-set: rabbit runs with its robot.toml values, not with the robot_set .*/p.json was trained with \(gait.min_phase = 0.375, reward.guard_hold = 0.5\)$"
    walk_of | diff "$scratch/plain.txt" - >/dev/null || fail "--no-robot-set walks otherwise than robot.toml's values"
    # An evaluation's summary.json records them (0: walked; 3: fell, as a 2-update policy may).
    run eval --policy "$scratch/elsewhere/p.json" --scenario step_in_place --out "$scratch/ev_set"
    [ "$code" -eq 0 ] || [ "$code" -eq 3 ] || fail "eval failed"
    grep -q '"gait.min_phase": 0.375' "$scratch/ev_set/summary.json" || fail "summary.json lacks the robot_set"
    run eval --policy "$scratch/elsewhere/p.json" --scenario step_in_place --out "$scratch/ev_plain" --no-robot-set
    [ "$code" -eq 0 ] || [ "$code" -eq 3 ] || fail "eval --no-robot-set failed"
    [ -f "$scratch/ev_plain/summary.json" ] || fail "eval --no-robot-set wrote no summary.json"
    ! grep -q 'robot_set' "$scratch/ev_plain/summary.json" || fail "summary.json has a robot_set that was not applied"
    # A recorded config that cannot be read, or a value the robot refuses: one line naming
    # the policy; --no-robot-set still runs it.
    sed 's/"config": "/"config": "= 1\\n/' "$scratch/run/latest.json" >"$scratch/elsewhere/broken.json"
    run run --policy "$scratch/elsewhere/broken.json" --seconds 3
    expect_code 1
    expect_output "^cascade: error: .*/elsewhere/broken.json: metadata.config:1: .* \(--no-robot-set runs the policy on robot.toml's own values\)$"
    run run --policy "$scratch/elsewhere/broken.json" --seconds 3 --no-robot-set
    expect_code 0
    walk_of | diff "$scratch/plain.txt" - >/dev/null || fail "--no-robot-set on a broken record walks otherwise"
    sed 's/gait.min_phase = 0.375/gait.min_phse = 0.375/' "$scratch/run/latest.json" >"$scratch/elsewhere/typo.json"
    run run --policy "$scratch/elsewhere/typo.json" --seconds 3
    expect_code 1
    expect_output "^cascade: error: .*/rabbit/robot.toml: gait.min_phse: unknown key \(with the config's robot_set applied\): the robot_set .*/typo.json was trained with \(gait.min_phse = 0.375, reward.guard_hold = 0.5\); --no-robot-set runs it on robot.toml's own values$"
    run train --robot rabbit --out "$scratch/bad" --updates 1 --set robot_set.gait.min_phse=0.3
    expect_code 1
    expect_output "^cascade: error: .*/rabbit/robot.toml: gait.min_phse: unknown key \(with the config's robot_set applied\)$"
    run train --robot rabbit --out "$scratch/bad" --updates 1 --set robot_set.gait.min_phase=2
    expect_code 1
    expect_output "gait.min_phase: must be in \[0, gait.max_phase\)"
    [ ! -e "$scratch/bad" ] || fail "a refused robot_set left a run folder behind"
    ;;
  run_disable)
    # --disable takes the names of the one regulation table (control::Regulations()), in the
    # order the regulations are applied.
    run run --policy "$policies/cassie.json" --seconds 0.2 --disable foot_placment
    expect_code 1
    expect_output '^cascade: error: --disable foot_placment: unknown regulation \(integral, foot_placement, heading, slope_estimate, swing_foot, stance_foot, torso, all\)$'
    run run --policy "$policies/cassie.json" --seconds 0.2 --disable heading,torso
    expect_code 0
    run run --policy "$policies/cassie.json" --seconds 0.2 --disable all
    expect_code 0
    ;;
  robot_from_run_folder)
    # A robot brought from anywhere: its run folder's copy serves every later command, no --robot.
    cp -r "$(dirname "$policies")/models/rabbit" "$scratch/bot"
    sed -i 's/^name = "rabbit"/name = "my_rabbit"/' "$scratch/bot/robot.toml"
    run train --robot "$scratch/bot" --out "$scratch/run" --updates 1 --set episode.steps=400 --set pool.count=2 \
      --set eval_episodes=2 --set eval_every=1
    expect_code 0
    run run --policy "$scratch/run/best.json" --seconds 0.5
    expect_code 0
    expect_output 'walked|FELL|fell'
    run eval --policy "$scratch/run/best.json" --scenario forward --out "$scratch/e"
    expect_output 'robot my_rabbit'  # Exit 0, or 3 when the one-update policy falls.
    [ -f "$scratch/e/summary.json" ] || fail "eval wrote no summary.json"
    rm -rf "$scratch/run/robot.toml"
    run run --policy "$scratch/run/best.json" --seconds 0.5
    expect_code 1
    expect_output "my_rabbit"
    ;;
  train_copies_meshes)
    # A robot whose MJCF names a mesh: the run folder keeps a copy, and resumes without the original.
    cp -r "$(dirname "$policies")/models/rabbit" "$scratch/bot"
    mkdir -p "$scratch/bot/meshes"
    write_stl "$scratch/bot/meshes/deco.stl"
    sed -i 's|<worldbody>|<asset><mesh name="deco" file="meshes/deco.stl"/></asset><worldbody>|' "$scratch/bot/robot.xml"
    sed -i '0,/<geom name="left_foot"/s|<geom name="left_foot"|<geom type="mesh" mesh="deco" class="visual"/><geom name="left_foot"|' \
      "$scratch/bot/robot.xml"
    run train --robot "$scratch/bot" --out "$scratch/run" --updates 1 --set episode.steps=400 --set pool.count=2 \
      --set eval_episodes=2
    expect_code 0
    cmp -s "$scratch/bot/meshes/deco.stl" "$scratch/run/meshes/deco.stl" || fail "the run folder has no copy of the mesh"
    rm -rf "$scratch/bot"
    run train --resume "$scratch/run" --updates 2
    expect_code 0
    ;;
  robot_check)
    run robot check --robot rabbit
    expect_code 0
    expect_output '^PASS  stand, slope \+5 deg +stood 10 s'
    expect_output '^PASS  torques when standing'
    expect_output '^OK: 15 passed, 0 warned, 0 failed$'
    # Knees too weak to hold the robot: standing fails, and so does the check.
    cp -r "$(dirname "$policies")/models/rabbit" "$scratch/weak"
    sed -i 's/^\(left_knee\|right_knee\) = { torque_limit = 100,/\1 = { torque_limit = 5,/' "$scratch/weak/robot.toml"
    run robot check --robot "$scratch/weak"
    expect_code 3
    expect_output '^FAIL  stand, flat'
    expect_output '^FAILED: '
    # A left hip pitch axis reversed against [[symmetry]]'s sign: the mirrored gait would
    # swing that leg the wrong way.
    cp -r "$(dirname "$policies")/examples/simple-biped" "$scratch/flipped"
    sed -i 's|<joint name="left_hip_pitch" axis="0 -1 0"|<joint name="left_hip_pitch" axis="0 1 0"|' "$scratch/flipped/robot.xml"
    run robot check --robot "$scratch/flipped"
    expect_code 3
    expect_output '^FAIL  joint directions .*left: \+hip_pitch moves the foot back.*do not mirror each other as \[\[symmetry\]\] says.*: hip_pitch \(sign \+1\)$'
    # Missing keys get suggested values: PD gains from the joint's inertia, policy ranges
    # from the stand pose.
    cp -r "$(dirname "$policies")/examples/simple-biped" "$scratch/sparse"
    sed -i 's/^left_knee = { torque_limit = 200, kp = 500, kd = 18 }$/left_knee = { torque_limit = 200 }/' \
      "$scratch/sparse/robot.toml"
    sed -i '/^\[policy\]$/,/^\]$/d' "$scratch/sparse/robot.toml"
    run robot check --robot "$scratch/sparse"
    expect_code 0
    expect_output '^WARN  PD gains .*suggested .*: left_knee = \{ torque_limit = 200, kp = [0-9.]+, kd = [0-9.]+ \}$'
    expect_output '^WARN  policy joints .*suggested joints = \[\{ role = "swing_hip_roll", lo = -0\.20, hi = 0\.20 \}'
    expect_output '^OK: 13 passed, 2 warned, 0 failed$'
    run robot check --robot "$scratch/nothing-here"
    expect_code 1
    expect_output '^FAIL  description and MJCF'
    ;;
  bring_your_own_biped)
    # docs/bring-your-own-biped.md, followed for examples/simple-biped: a vendor-style model
    # (its own floor, no keyframe, unnamed foot geoms) given decorative meshes here.
    cp -r "$(dirname "$policies")/examples/simple-biped" "$scratch/bot"
    mkdir -p "$scratch/bot/meshes"
    write_stl "$scratch/bot/meshes/shell.stl"
    sed -i 's|<worldbody>|<asset><mesh name="shell" file="meshes/shell.stl"/></asset><worldbody>|' "$scratch/bot/robot.xml"
    sed -i 's|<geom class="sole" pos="0.02 0 -0.04"/>|&<geom type="mesh" mesh="shell" class="visual"/>|' "$scratch/bot/robot.xml"
    [ "$(grep -c 'mesh="shell"' "$scratch/bot/robot.xml")" -eq 2 ] || fail "the feet did not get their meshes"
    run robot check --robot "$scratch/bot"
    expect_code 0
    expect_output '^PASS  keyframe feet on ground'
    expect_output '^PASS  stand, flat'
    run stand --robot "$scratch/bot" --seconds 3
    expect_code 0
    # The defaults: a robot that is not planar starts with the gait search (its evaluation
    # went 893 -> 6,024 over these 10 updates when measured).
    run train --robot "$scratch/bot" --out "$scratch/run" --updates 10
    expect_code 0
    # The evaluation return of the first and the last evaluated update: learning started.
    first=$(awk -F, 'NR > 1 && $21 != "nan" { print $21; exit }' "$scratch/run/progress.csv")
    last=$(awk -F, 'NR > 1 && $21 != "nan" { v = $21 } END { print v }' "$scratch/run/progress.csv")
    awk -v a="$first" -v b="$last" 'BEGIN { exit !(b > a) }' || fail "evaluation return did not rise: $first -> $last"
    ;;
  headless_refuses_video)
    # A build with CASCADE_WITH_RENDER=OFF trains and evaluates; video is refused in one line.
    run render --policy "$policies/cassie.json" --seconds 1 --out "$scratch/walk.mp4"
    expect_code 1
    expect_output 'built without video \(CASCADE_WITH_RENDER=OFF'
    [ ! -e "$scratch/walk.mp4" ] && [ ! -e "$scratch/walk.mp4.part" ] || fail "a refused render left a file"
    run play --policy "$policies/cassie.json"
    expect_code 1
    expect_output '^cascade: error: cascade play needs a build with video'
    run run --policy "$policies/cassie.json" --seconds 0.5 --video "$scratch/v.mp4"
    expect_code 1
    expect_output 'built without video'
    run eval --policy "$policies/cassie.json" --scenario forward --out "$scratch/e" --video
    expect_code 1
    expect_output 'built without video'
    run report --policy "$policies/cassie.json" --out "$scratch/r" --quick --threads 2
    expect_code 1
    expect_output 'pass --no-video'
    run eval --policy "$policies/cassie.json" --scenario forward --out "$scratch/e2"
    expect_code 0
    [ -f "$scratch/e2/summary.json" ] || fail "a headless eval wrote no summary.json"
    ;;
  play_no_display)
    # No xvfb-run fallback for an interactive window: one clear line instead.
    saved_display="${DISPLAY-}"
    unset DISPLAY
    run play --policy "$policies/cassie_step_in_place.json"
    [ -n "$saved_display" ] && export DISPLAY="$saved_display"
    expect_code 1
    expect_output '^cascade: error: cascade play needs a display; use cascade render for a video$'
    [ "$(wc -l <"$out")" -eq 1 ] || fail "expected a one-line error"
    ;;
  *)
    echo "unknown case '$case_name'"
    exit 2
    ;;
esac
echo "PASS ($case_name)"
