#!/usr/bin/env bash
# Runs the libFuzzer harnesses of build-fuzz (docs/reliability.md).
#   tests/fuzz/run.sh seeds            each harness over its seed corpus once (no fuzzing)
#   tests/fuzz/run.sh fuzz SECONDS     each harness fuzzes for SECONDS, growing build-fuzz/corpus/
set -euo pipefail
cd "$(dirname "$0")/../.."
mode=${1:-seeds}
seconds=${2:-60}
bin=build-fuzz/bin
declare -A seeds=(
  [scenario]="tests/data/scenarios docs/scenarios"
  [certificate]="tests/fuzz/seeds/certificate"
  [measurements]="tests/fuzz/seeds/measurements"
  [set]="tests/fuzz/seeds/set"
  [recheck]="tests/fuzz/seeds/recheck"
)
for h in scenario certificate measurements set recheck; do
  log="build-fuzz/fuzz_$h.log"
  if [ "$mode" = seeds ]; then
    # Files as arguments: libFuzzer runs each once and exits non-zero on any finding.
    # shellcheck disable=SC2086
    files=$(find ${seeds[$h]} -type f | wc -l)
    # shellcheck disable=SC2086
    if find ${seeds[$h]} -type f -print0 | xargs -0 "$bin/fuzz_$h" -rss_limit_mb=2048 -timeout=30 > "$log" 2>&1; then
      echo "fuzz_$h: $files seed inputs, no finding"
    else
      tail -n 30 "$log"; echo "fuzz_$h: FINDING (log $log)"; exit 1
    fi
  else
    mkdir -p "build-fuzz/corpus/$h"
    # shellcheck disable=SC2086
    status=0
    "$bin/fuzz_$h" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 "build-fuzz/corpus/$h" ${seeds[$h]} > "$log" 2>&1 || status=$?
    grep -E '^#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss_mb|SUMMARY' "$log" || true
    echo "fuzz_$h: corpus build-fuzz/corpus/$h ($(ls "build-fuzz/corpus/$h" | wc -l) inputs), log $log"
    if [ "$status" != 0 ]; then tail -n 30 "$log"; echo "fuzz_$h: FINDING"; exit 1; fi
  fi
done
