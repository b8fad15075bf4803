#!/usr/bin/env bash
# Times every figure command of tools/make-figures.sh as a whole process (start, compute, draw, write, exit)
# with hyperfine, at the sizes the script uses, and prints a markdown table (BENCHMARKS.md holds today's).
# Usage: tools/bench-figures.sh [EXT] [RUNS]   (defaults: png 10; EXT png, svg or pdf)
# K: the binary (default build/cli/kinhaptics-headless, the default preset's RelWithDebInfo build).
set -euo pipefail
cd "$(dirname "$0")/.."
ext=${1:-png}
runs=${2:-10}
K=${K:-build/cli/kinhaptics-headless}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
args=()
while IFS= read -r line; do args+=("$K $line"); done < <(LIST=1 tools/make-figures.sh "$out" "$ext")
hyperfine --warmup 1 --runs "$runs" --style none --export-markdown "$out/table.md" "${args[@]}" >/dev/null
sed -e "s|$out/||g" -e "s|$K |kinhaptics |g" "$out/table.md"
