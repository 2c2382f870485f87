#!/usr/bin/env bash
# The whole test suite and the robustness suite under AddressSanitizer and
# UndefinedBehaviorSanitizer, in build-sanitize/ (warnings are errors there too).
# Usage: scripts/sanitize.sh [ctest arguments, e.g. -L robustness or -E slow]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-sanitize"
"$root/scripts/setup.sh" --deps-only
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCASCADE_SANITIZE=ON -DCASCADE_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)"
cd "$build"
# MuJoCo and OpenGL are not built here: leaks inside them are not ours to report, and a
# leak is not what these tests look for. Every other finding fails the test.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --output-on-failure -j "$(nproc 2>/dev/null || echo 2)" --timeout 1800 "$@"
