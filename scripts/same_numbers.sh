#!/usr/bin/env bash
# Checks that a change computes the same numbers: the first updates of every shipped recipe
# (policies/*_train.toml) reproduce their recorded rows of policies/*_progress.csv bit for
# bit (every column but wall_seconds), and `cascade report --quick` on the policy beside each recipe
# gives report folders (report.json, report.html with its embedded plots, every CSV and
# gnuplot script) that can be saved before a change and compared after it.
#
#   scripts/same_numbers.sh [--updates N] [--save DIR | --compare DIR] [--cascade BIN]
#
# --save DIR stores the quick reports in DIR; --compare DIR compares with the ones stored
# there (report.json always; the page and the suite files when DIR holds them). Exit 0 when everything matched, 1 otherwise
# (a policy with no saved report in DIR counts as not matched).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
cascade="$root/build/apps/cascade/cascade"
updates=4
save=""
compare=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --updates) updates="$2"; shift 2 ;;
    --save) save="$2"; shift 2 ;;
    --compare) compare="$2"; shift 2 ;;
    --cascade) cascade="$2"; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "same_numbers.sh: unknown argument '$1' (see --help)" >&2; exit 1 ;;
  esac
done
[[ -x "$cascade" ]] || { echo "same_numbers.sh: no cascade binary at $cascade (build first)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0

# Every column but wall_seconds (5th) of the first $updates rows; a later `stage` column
# is ignored so that recipes recorded before it existed still compare.
rows() { awk -F, -v n="$updates" 'NR > 1 && NR <= n + 1 { $5 = ""; NF = 21; print }' OFS=, "$1"; }

cd "$root"
shopt -s nullglob
recipes=(policies/*_train.toml)
[[ ${#recipes[@]} -gt 0 ]] || { echo "same_numbers.sh: no policies/*_train.toml under $root" >&2; exit 1; }
for config in "${recipes[@]}"; do
  name=$(basename "$config" _train.toml)
  recorded="policies/${name}_progress.csv"
  [[ -f "$recorded" ]] || continue
  "$cascade" train --config "$config" --updates "$updates" --out "$work/$name" >"$work/$name.log" 2>&1 ||
    { echo "FAIL $name: training failed (see below)"; tail -3 "$work/$name.log"; status=1; continue; }
  if diff <(rows "$recorded") <(rows "$work/$name/progress.csv") >"$work/$name.diff"; then
    echo "same $name: rows 1-$updates of $recorded"
  else
    echo "DIFF $name: rows 1-$updates differ from $recorded:"; head -6 "$work/$name.diff"; status=1
  fi
done

if [[ -n "$save" || -n "$compare" ]]; then
  [[ -n "$save" ]] && mkdir -p "$save"
  # Every trained shipped policy: the one beside each recipe (the step-in-place gaits are
  # checked through the recipes that start from them).
  for config in "${recipes[@]}"; do
    name=$(basename "$config" _train.toml)
    policy="policies/$name.json"
    [[ -f "$policy" ]] || { echo "FAIL report $name: no $policy beside $config"; status=1; continue; }
    "$cascade" report --policy "$policy" --out "$work/report_$name" --quick --no-video >"$work/report_$name.log" 2>&1 ||
      { echo "FAIL report $name"; tail -3 "$work/report_$name.log"; status=1; continue; }
    if [[ -n "$save" ]]; then
      cp "$work/report_$name/report.json" "$save/$name.report.json"
      rm -rf "$save/$name.report" && cp -r "$work/report_$name" "$save/$name.report"
      echo "saved report $name"
    elif [[ ! -f "$compare/$name.report.json" ]]; then
      echo "NONE report $name: no $compare/$name.report.json to compare with (--save one first)"; status=1
    else
      if [[ -d "$compare/$name.report" ]]; then
        # Everything but the PNGs themselves, which the page embeds byte for byte.
        if diff -r -q -x '*.png' "$compare/$name.report" "$work/report_$name" >"$work/$name.files.diff"; then
          echo "same report files $name (report.html, CSVs, scripts)"
        else
          echo "DIFF report files $name:"; head -8 "$work/$name.files.diff"; status=1
        fi
      fi
      if cmp -s "$compare/$name.report.json" "$work/report_$name/report.json"; then
        echo "same report $name"
      else
        echo "DIFF report $name:"; { diff <(tr ',' '\n' <"$compare/$name.report.json") \
          <(tr ',' '\n' <"$work/report_$name/report.json") || true; } | head -8; status=1
      fi
    fi
  done
fi
exit $status
