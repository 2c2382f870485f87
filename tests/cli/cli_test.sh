#!/usr/bin/env bash
# CLI smoke tests: bash cli_test.sh <path to cascade> <case>. Checks the exit code and
# the output of one invocation; prints both on failure.
set -u
cascade="$1"
case_name="$2"
out="$(mktemp)"
trap 'rm -f "$out"' EXIT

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
    ;;
  stand_bad_option)
    run stand --robot cassie --bogus
    [ "$code" -ne 0 ] || fail "expected a non-zero exit code"
    expect_output 'bogus'
    ;;
  *)
    echo "unknown case '$case_name'"
    exit 2
    ;;
esac
echo "PASS ($case_name)"
