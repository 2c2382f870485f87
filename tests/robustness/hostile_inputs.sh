#!/usr/bin/env bash
# Hostile files fed to every file argument of the CLI. Each is generated here from a good
# file: empty, binary noise, the first half (truncated), numbers replaced by nan, by 1e308
# and by -1, deep nesting, and a directory in the file's place. Every one must end with
# exit code 1 (never a crash or a signal) and one "cascade: error:" line naming the file,
# or, for values that are legal (a policy of 1e308 weights still runs), a normal exit; and
# no file that existed before may change.
# Usage: bash hostile_inputs.sh <path to cascade> <repository root>
set -u
cascade="$1"
root="$2"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
export CASCADE_MODELS="$root/models"
failures=0
cases=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# The files every case may read; none of them may change.
keep="$scratch/keep"
mkdir -p "$keep"
cp "$root/policies/rabbit.json" "$keep/policy.json"
cp "$root/policies/cassie_step_in_place.toml" "$keep/coefficients.toml"
cp "$root/scenarios/forward.toml" "$keep/scenario.toml"
cp -r "$root/models/rabbit" "$keep/robot"
printf 'robot = "rabbit"\nupdates = 2\n[episode]\nsteps = 300\n[pool]\ncount = 2\nsettle_seconds = 0.5\n[es]\npopulation = 4\n' \
  >"$keep/train.toml"
"$cascade" train --config "$keep/train.toml" --out "$keep/run" >/dev/null 2>&1 || { echo "FAIL: the good run"; exit 1; }
before="$(cd "$keep" && find . -type f ! -name '.lock' -exec md5sum {} + | sort)"

# variants <good file> <folder>: writes the hostile versions of the file into <folder>.
variants() {
  local good="$1" dir="$2"
  mkdir -p "$dir"
  : >"$dir/empty"
  head -c 3000 /dev/zero | tr '\0' '\377' >"$dir/binary"
  printf '\x00\x01{["\xc3\x28' >>"$dir/binary"
  head -c "$(($(wc -c <"$good") / 2))" "$good" >"$dir/truncated"
  sed -E 's/(^|[^A-Za-z_.0-9])[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?/\1nan/g' "$good" >"$dir/nan"
  sed -E 's/(^|[^A-Za-z_.0-9])[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?/\11e308/g' "$good" >"$dir/huge"
  sed -E 's/(^|[^A-Za-z_.0-9-])[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?/\1-1/g' "$good" >"$dir/negative"
  { printf 'x = '; head -c 20000 /dev/zero | tr '\0' '['; } >"$dir/nested"
  mkdir -p "$dir/directory"
}

# check <label> <may be accepted: 0/1> <hostile file> <cascade args...>
check() {
  local label="$1" may_accept="$2" file="$3"
  shift 3
  cases=$((cases + 1))
  local out="$scratch/out.txt"
  timeout 120 "$cascade" "$@" >"$out" 2>&1
  local code=$?
  if [ "$code" -ge 124 ]; then
    fail "$label: exit $code (a crash, a signal or a hang): $(tail -2 "$out" | tr '\n' ' ')"
  elif [ "$code" -eq 1 ]; then
    [ "$(grep -c '^cascade: error: ' "$out")" -eq 1 ] || fail "$label: not one error line: $(cat "$out")"
    grep -q "^cascade: error: .*$(basename "$file")" "$out" || fail "$label: the error does not name the file: $(cat "$out")"
    if [[ "$label" == *directory* ]]; then
      grep -q "is a directory" "$out" || fail "$label: a directory is not called one: $(cat "$out")"
    fi
  elif [ "$may_accept" -eq 0 ] || { [ "$code" -ne 0 ] && [ "$code" -ne 3 ] && [ "$code" -ne 4 ]; }; then
    fail "$label: exit $code: $(tail -2 "$out" | tr '\n' ' ')"
  fi
  [ -z "${HOSTILE_VERBOSE:-}" ] || echo "$label: exit $code: $(tail -1 "$out")"
}

structural="empty binary truncated nested directory"
numeric="nan huge negative"

variants "$keep/policy.json" "$scratch/policy"
for v in $structural $numeric; do
  f="$scratch/policy/$v"
  accept=0
  case "$v" in huge | negative) accept=1 ;; esac
  check "run --policy $v" "$accept" "$f" run --policy "$f" --robot rabbit --seconds 0.3
  check "eval --policy $v" "$accept" "$f" eval --policy "$f" --robot rabbit --scenario "$keep/scenario.toml" \
    --out "$scratch/eval-$v"
done
for v in $structural; do
  f="$scratch/policy/$v"
  check "report --policy $v" 0 "$f" report --policy "$f" --robot rabbit --out "$scratch/report-$v" --no-video --quick
done

variants "$keep/scenario.toml" "$scratch/scenario"
for v in $structural $numeric; do
  f="$scratch/scenario/$v"
  accept=0
  # An empty file is the default scenario (10 s standing still), and the first half of
  # forward.toml is a shorter valid one.
  case "$v" in empty | truncated) accept=1 ;; esac
  check "eval --scenario $v" "$accept" "$f" eval --policy "$keep/policy.json" --scenario "$f" --out "$scratch/es-$v"
done

variants "$keep/train.toml" "$scratch/config"
for v in $structural $numeric; do
  f="$scratch/config/$v"
  check "train --config $v" 1 "$f" train --config "$f" --robot rabbit --out "$scratch/train-$v" --updates 1 \
    --set episode.steps=300 --set pool.count=2 --set pool.settle_seconds=0.5 --set es.population=4
done

variants "$keep/coefficients.toml" "$scratch/coefficients"
for v in $structural $numeric; do
  f="$scratch/coefficients/$v"
  check "policy fixed --coefficients $v" 0 "$f" policy fixed --robot cassie --coefficients "$f" \
    --out "$scratch/fixed-$v.json"
done

# copy_with <good folder> <file> <hostile version> <new folder>: the folder with one file replaced.
copy_with() {
  rm -rf "$4"
  cp -r "$1" "$4"
  rm -rf "${4:?}/$2"
  cp -r "$3" "$4/$2"
}

# A run folder with one of its files replaced. A progress.csv whose rows were replaced is
# refused by its checksum, and a truncated one is short of the checkpoint's rows; -1 may
# stay legal in robot.toml and config.toml.
for file in checkpoint.json config.toml progress.csv pool.json robot.toml robot.xml; do
  variants "$keep/run/$file" "$scratch/run-$file"
  for v in $structural $numeric; do
    copy_with "$keep/run" "$file" "$scratch/run-$file/$v" "$scratch/resume-$file-$v"
    accept=0
    case "$file:$v" in robot.toml:negative | config.toml:negative) accept=1 ;; esac
    check "train --resume with $v $file" "$accept" "$file" train --resume "$scratch/resume-$file-$v" --updates 3
  done
done

# A robot folder with a hostile robot.toml or robot.xml.
for file in robot.toml robot.xml; do
  variants "$keep/robot/$file" "$scratch/robot-$file"
  for v in $structural $numeric; do
    copy_with "$keep/robot" "$file" "$scratch/robot-$file/$v" "$scratch/robot-$file-$v"
    accept=0
    [ "$file:$v" = robot.toml:negative ] && accept=1
    check "stand --robot with $v $file" "$accept" "$file" stand --robot "$scratch/robot-$file-$v" --seconds 0.3
  done
done

after="$(cd "$keep" && find . -type f ! -name '.lock' -exec md5sum {} + | sort)"
[ "$before" = "$after" ] || fail "files that existed before changed: $(diff <(echo "$before") <(echo "$after"))"
[ "$failures" -eq 0 ] || { echo "$failures of $cases cases failed"; exit 1; }
echo "$cases hostile inputs: every one refused with one line naming its file, or run normally; nothing changed"
