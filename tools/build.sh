#!/usr/bin/env bash
# Configures (once) and builds kinhaptics in ./build with the default preset (RelWithDebInfo, warnings as
# errors). Incremental: a second run only rebuilds what changed. Extra arguments go to `cmake --build`.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
if [ ! -f build/build.ninja ]; then
  cmake --preset default >/dev/null
fi
cmake --build build -j "$jobs" "$@"
