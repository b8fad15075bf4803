#!/usr/bin/env bash
# README command 2: installs what is missing, checks the C++ layout against .clang-format, builds everything
# and runs every test: the whole suite (the GUI tests under Xvfb with Mesa's software OpenGL), then the
# servo-loop tests again under ThreadSanitizer, then the Release build compiled, then every input parser fuzzed
# for 25 s (clang's libFuzzer, ASan + UBSan).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/format.sh --check
jobs=$(nproc 2>/dev/null || echo 2)

tools/build.sh
(cd build && ctest -j "$jobs" --output-on-failure --timeout 300)

# ThreadSanitizer build of the layers below the GUI; the haptics tests (devices, servo loop, its threads) run there.
if [ ! -f build-tsan/build.ninja ]; then
  cmake --preset tsan >/dev/null
fi
cmake --build build-tsan -j "$jobs" --target haptics_tests haptics_alloc_tests haply_tests haply_alloc_tests
(cd build-tsan && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
   ctest -j "$jobs" --output-on-failure --timeout 300 -L servo)

# The Release build (-O3, warnings as errors) that BENCHMARKS.md's figures come from: GCC 12 warns at -O3
# where it does not at -O2, so it is built here too (not run: benchmarks are measured by hand).
if [ ! -f build-release/build.ninja ]; then
  cmake --preset release >/dev/null
fi
cmake --build build-release -j "$jobs"

# The parsers of every input (scene, results, GUI script, CLI numbers) under libFuzzer with ASan + UBSan, 25 s
# each from seeds of the shipped files and the tests' data: a crash, a leak, a sanitizer report or an input
# that takes more than 1 s fails (tools/fuzz.sh; its own build dir, build-fuzz, clang-14).
tools/fuzz.sh 25
