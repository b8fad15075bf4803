#!/usr/bin/env bash
# Regenerates every figure in docs/images/ from the commands documented in README.md (paper Figs. 2, 3, 5,
# 6, 7, 11, 12, 13 and the report's plot), with the headless binary. Builds it first when it is missing.
# tests/figures/docs_images_test.cpp runs it and compares the PNGs with the committed ones.
# Usage: tools/make-figures.sh [OUTDIR] [EXT]   (defaults: docs/images png; EXT png, svg or pdf)
# LIST=1: print each command's arguments (one line each, shell-quoted) instead of running it
# (tools/bench-figures.sh times them).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/images}
ext=${2:-png}
K=${K:-build/cli/kinhaptics-headless}
if [ -z "${LIST:-}" ] && [ ! -x "$K" ]; then
  tools/build.sh --target kinhaptics-headless
fi
[ -n "${LIST:-}" ] || mkdir -p "$out"
serial="--lengths 0.2,0.15"
fivebar="--lengths 0.1,0.12,0.12,0.16,0.16"
run() {
  if [ -n "${LIST:-}" ]; then
    printf '%q ' "$@"
    echo
    return
  fi
  echo "+ kinhaptics $*" >&2
  "$K" "$@" >/dev/null
}

# Fig. 2: the serial arm's workspace (a) without joint limits, (b) with joint 1 limited to +-90 deg, (c) an aspect
# inside the whole workspace.
run map serial $serial --layer aspects --size 400 --out "$out/fig2a_serial_workspace.$ext"
run map serial $serial --joint-limits -1.5708,1.5708 --layer aspects --size 400 --out "$out/fig2b_serial_joint1_limits.$ext"
run map serial $serial --joint-limits -1.5708,1.5708 --layer aspects --mode +1 --aspect 0 --size 400 \
  --out "$out/fig2c_serial_one_aspect.$ext"
# Fig. 3: the joint-limit index (and the serial arm's map of it).
run plot limit-index --joint-limits -1.5708,1.5708 --margin 0.15 --out "$out/fig3_joint_limit_index.$ext"
run map serial $serial --joint-limits -1.5708,1.5708 --layer index --index limit --size 400 \
  --out "$out/fig3_serial_limit_index_map.$ext"
# Fig. 5: the five-bar drawn in its four working modes at one P, and the region each of them reaches.
run plot working-modes $fivebar --ik 0.05,0.2 --out "$out/fig5_fivebar_working_modes.$ext"
run map fivebar $fivebar --layer modes --size 300 --out "$out/fig5_fivebar_working_mode_regions.$ext"
# Fig. 6: the two assembly modes for the same actuated angles.
run plot assembly $fivebar --dk 1.9,1.2 --out "$out/fig6_fivebar_assembly_modes.$ext"
# Fig. 7: the singular curves of all working modes over index_a x index_b, and the aspects.
run map fivebar $fivebar --layer index --size 400 --out "$out/fig7_fivebar_singular_curves.$ext"
run map fivebar $fivebar --layer aspects --size 300 --out "$out/fig7_fivebar_aspects.$ext"
# Fig. 11: the friction law F(d).
run plot friction --c 1.5 --f1 0.5 --f2 0.1 --out "$out/fig11_friction.$ext"
# Fig. 12: the serial arm's path across a posture change; Fig. 13: the five-bar's, and without the change
# E held in the wrong aspect. Each path over the map of the mode E is in.
run plot trajectory scenes/default.toml --mechanism serial --case mode_change --without-mode-change \
  --out "$out/fig12_serial_trajectory.$ext"
run plot trajectory scenes/default.toml --mechanism fivebar --case mode_change --without-mode-change \
  --out "$out/fig13_fivebar_trajectories.$ext"
# The report's plot on a synthetic class (docs/synthetic_results.csv: made-up numbers that show the layout).
run report docs/synthetic_results.csv --plot "$out/report_synthetic_example.$ext"
# Kinematic against dynamic: the five-bar flick through its parallel singularity (compare --plot).
run compare scenes/lesson_fivebar_dynamic.toml --case flick --plot "$out/compare_flick.$ext"
[ -n "${LIST:-}" ] || echo "figures written to $out" >&2
