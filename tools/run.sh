#!/usr/bin/env bash
# README command 1: installs what is missing, builds, and starts kinhaptics on its default scene.
# Arguments are passed to the program (e.g. `tools/run.sh gui scenes/lesson_fivebar_modes.toml`).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh --target kinhaptics
exec build/gui/kinhaptics "$@"
