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
targets=(fuzz_scene fuzz_results fuzz_script fuzz_numbers fuzz_flags)
cmake --build build-fuzz -j "$(nproc 2>/dev/null || echo 2)" --target "${targets[@]}"

# Seeds: copied (libFuzzer writes new inputs into its first corpus folder only, a fresh one per run).
seeds() {
  case "$1" in
    fuzz_scene) echo scenes/*.toml tests/scenes/data/*.toml tests/gui/data/*.toml ;;
    fuzz_results) echo fuzz/seeds/results/* tests/gui/data/foreign.csv ;;
    fuzz_script) echo gui/scripts/*.script tests/gui/data/*.script ;;
    fuzz_numbers) echo fuzz/seeds/numbers/* ;;
    fuzz_flags) echo fuzz/seeds/flags/* ;;
  esac
}
max_len() {
  case "$1" in
    fuzz_scene) echo 16384 ;;
    fuzz_numbers | fuzz_flags) echo 256 ;;
    *) echo 8192 ;;
  esac
}
mkdir -p build-fuzz/logs build-fuzz/artifacts
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
status=0
for t in "${targets[@]}"; do
  rm -rf "build-fuzz/corpus/$t" "build-fuzz/seeds/$t"
  rm -f "build-fuzz/artifacts/$t-"*
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/seeds/$t"
  # shellcheck disable=SC2046
  cp $(seeds "$t") "build-fuzz/seeds/$t/"
  log=build-fuzz/logs/$t.log
  # Fork mode (one worker): a crash, a leak, a sanitizer report or an OOM stops the run and fails it. A
  # timeout (> 1 s) is saved and the run goes on, because on a loaded machine (other builds, a load far above
  # the core count) a process waiting for a core looks like a slow input; each saved one is replayed alone
  # below, three times under the same 1 s limit, and one that is really slow fails the run there.
  "build-fuzz/fuzz/$t" -fork=1 -ignore_timeouts=1 -ignore_ooms=0 -ignore_crashes=0 -max_total_time="$seconds" \
    -timeout=1 -rss_limit_mb=2048 -max_len="$(max_len "$t")" -artifact_prefix="build-fuzz/artifacts/$t-" \
    "build-fuzz/corpus/$t" "build-fuzz/seeds/$t" >"$log" 2>&1 || true
  runs=$(sed -n 's/^#\([0-9]*\): cov:.*/\1/p' "$log" | tail -1)
  corpus=$(find "build-fuzz/corpus/$t" -type f | wc -l)
  failures=$(find build-fuzz/artifacts -name "$t-*" ! -name "$t-timeout-*" | sort)
  timeouts=$(find build-fuzz/artifacts -name "$t-timeout-*" | sort)
  slow=""
  for f in $timeouts; do
    if ! "build-fuzz/fuzz/$t" -timeout=1 -runs=3 "$f" >"$f.replay.log" 2>&1; then slow="$slow $f"; fi
  done
  if [ -n "$failures" ] || [ -n "$slow" ] || ! grep -q "^INFO: exiting: \(0\|70\) " "$log"; then
    echo "fuzz: $t FAILED after ${runs:-?} inputs; failing inputs:${failures:+ $failures}${slow:+ (slow when replayed:$slow)}" >&2
    tail -40 "$log" >&2
    status=1
  else
    n_to=$(echo "$timeouts" | grep -c . || true)
    echo "fuzz: $t: ${runs:-?} inputs in ${seconds} s, no crash, leak, sanitizer report or OOM; corpus $corpus files;" \
         "$n_to timeouts under load, none slow when replayed alone"
  fi
done
exit "$status"
