#!/usr/bin/env bash
# Times every figure command of tools/make-figures.sh as a whole process (start, compute, draw, write, exit)
# with hyperfine, at the sizes the script uses, and prints a markdown table of the wall time and the CPU time
# (user + system: what a loaded machine inflates least) per command (BENCHMARKS.md holds today's).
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
hyperfine --warmup 1 --runs "$runs" --style none --export-json "$out/times.json" "${args[@]}" >/dev/null 2>&1
python3 - "$out/times.json" "$out/" "$K " <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["results"]
print("| command | wall mean [ms] | wall min [ms] | CPU, user + sys, mean [ms] |")
print("|---|---:|---:|---:|")
for r in runs:
    cmd = r["command"].replace(sys.argv[2], "").replace(sys.argv[3], "kinhaptics ").replace("\\,", ",").strip()
    cpu = r["user"] + r["system"]  # hyperfine's means over the runs
    print(f"| `{cmd}` | {1e3 * r['mean']:.0f} | {1e3 * r['min']:.0f} | {1e3 * cpu:.0f} |")
PY

# The 1024 x 1024 index maps as whole processes (PNG), against the target of 50 ms.
hyperfine --warmup 2 --runs "$runs" --style none --export-json "$out/big.json" \
  "$K map serial --lengths 0.2,0.15 --layer index --size 1024 --out $out/map1024_serial.png" \
  "$K map fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --layer index --size 1024 --out $out/map1024_fivebar.png" \
  >/dev/null 2>&1
python3 - "$out/big.json" "$out/" "$K " <<'PY'
import json, sys
print()
print("| 1024 x 1024 index map, whole process | wall mean [ms] | wall min [ms] | CPU, user + sys, mean [ms] | target wall <= 50 ms |")
print("|---|---:|---:|---:|---|")
for r in json.load(open(sys.argv[1]))["results"]:
    cmd = r["command"].replace(sys.argv[2], "").replace(sys.argv[3], "kinhaptics ").strip()
    verdict = "met" if r["mean"] <= 0.050 else "**not met**"
    print(f"| `{cmd}` | {1e3 * r['mean']:.0f} | {1e3 * r['min']:.0f} | {1e3 * (r['user'] + r['system']):.0f} | {verdict} |")
PY
