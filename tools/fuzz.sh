#!/usr/bin/env bash
# Runs every libFuzzer target of fuzz/ for SECONDS each (default 25), ASan + UBSan, seeded from the shipped
# files and the tests' data. Fails on a crash, a sanitizer report, a leak, an input that takes more than 1 s
# (-timeout=1) or more than 2 GB. tools/test.sh runs it with the default budget; a longer run is
#   tools/fuzz.sh 600
# Each target's libFuzzer log is build-fuzz/logs/TARGET.log; a failing input is saved as
# build-fuzz/artifacts/TARGET-crash-... (or -leak-, -timeout-, -oom-), to replay with build-fuzz/fuzz/TARGET FILE.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-25}
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: tools/fuzz.sh [SECONDS per target, a whole number >= 1], got '$seconds'" >&2
  exit 2
fi
if [ ! -f build-fuzz/build.ninja ]; then
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  fi
  cmake --preset fuzz "${launcher[@]}" >/dev/null
fi
targets=(fuzz_scene fuzz_results fuzz_script fuzz_numbers)
cmake --build build-fuzz -j "$(nproc 2>/dev/null || echo 2)" --target "${targets[@]}"

# Seeds: copied (libFuzzer writes new inputs into its first corpus folder only, a fresh one per run).
seeds() {
  case "$1" in
    fuzz_scene) echo scenes/*.toml tests/scenes/data/*.toml tests/gui/data/*.toml ;;
    fuzz_results) echo fuzz/seeds/results/* tests/gui/data/foreign.csv ;;
    fuzz_script) echo gui/scripts/*.script tests/gui/data/*.script ;;
    fuzz_numbers) echo fuzz/seeds/numbers/* ;;
  esac
}
max_len() {
  case "$1" in
    fuzz_scene) echo 16384 ;;
    fuzz_numbers) echo 256 ;;
    *) echo 8192 ;;
  esac
}
mkdir -p build-fuzz/logs build-fuzz/artifacts
status=0
for t in "${targets[@]}"; do
  rm -rf "build-fuzz/corpus/$t" "build-fuzz/seeds/$t"
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/seeds/$t"
  # shellcheck disable=SC2046
  cp $(seeds "$t") "build-fuzz/seeds/$t/"
  log=build-fuzz/logs/$t.log
  if ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
      "build-fuzz/fuzz/$t" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 -max_len="$(max_len "$t")" \
      -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$t-" \
      "build-fuzz/corpus/$t" "build-fuzz/seeds/$t" >"$log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    corpus=$(ls "build-fuzz/corpus/$t" | wc -l)
    echo "fuzz: $t: ${runs:-?} inputs in ${seconds} s, no failure (corpus +$corpus)"
  else
    # A timeout on a loaded machine (other builds, load far above the core count) can be the process waiting
    # for a core, not a slow input: the saved input is replayed alone, three times, under the same 1 s limit.
    # An input that is really slow fails the replay too; only one that runs in time is let through.
    slow=$(sed -n "s|.*Test unit written to \(build-fuzz/artifacts/$t-timeout-[0-9a-f]*\)\$|\1|p" "$log" | tail -1)
    if [ -n "$slow" ] && ASAN_OPTIONS=detect_leaks=1 "build-fuzz/fuzz/$t" -timeout=1 -runs=3 "$slow" >"$log.replay" 2>&1; then
      runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
      echo "fuzz: $t: ${runs:-?} inputs, then a timeout that its replay did not repeat (machine load; $slow" \
           "ran within 1 s 3 times, see $log.replay): not counted as a failure"
    else
      echo "fuzz: $t FAILED; the end of $log:" >&2
      tail -40 "$log" >&2
      status=1
    fi
  fi
done
exit "$status"
