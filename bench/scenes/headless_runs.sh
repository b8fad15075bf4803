#!/usr/bin/env bash
# Whole-process times of the headless verbs, start-up included, with Debian's hyperfine:
#   run:   `run scenes/default.toml --mechanism fivebar --case smooth --behaviour dynamic` (the default dynamic
#          five-bar case), as a multiple of real time (the case's simulated time over the process's wall time);
#   check: `check` of a lesson of N cases (default 1000), generated from the default scene's six cases, each
#          copy's target moved by up to 2.5 mm (a lesson file with one setup per mechanism, as instructors write
#          them);
#   check: `check` of the 1 MiB lesson of distinct cases: the default scene's six cases over and over, copy k's
#          origin moved by k x 1e-7 m (so that no two cases ask the same question), as many as fit in the scene
#          file's limit of 1 MiB (about 3350 cases).
# Usage: bench/scenes/headless_runs.sh [BIN] [N] [RUNS]
#   BIN  default build-release/cli/kinhaptics-headless; N default 1000; RUNS default 10 (hyperfine --runs)
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-build-release/cli/kinhaptics-headless}
n=${2:-1000}
runs=${3:-10}
command -v hyperfine >/dev/null || { echo "headless_runs: needs hyperfine (apt-get install hyperfine)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The lesson: the default scene's settings (everything before its first case), then N cases.
lesson=$work/lesson_$n.toml
awk '/^\[\[case\]\]/ { exit } { print }' scenes/default.toml > "$lesson"
awk -v n="$n" '
  BEGIN { c = -1 }
  /^\[\[case\]\]/ { c++; next }
  c >= 0 && NF > 0 && $0 !~ /^#/ { body[c] = body[c] $0 "\n" }
  END {
    for (k = 0; k < n; k++) {
      j = k % (c + 1)
      dx = ((k * 37) % 11 - 5) * 0.0005; dy = ((k * 53) % 11 - 5) * 0.0005
      split(body[j], lines, "\n")
      printf "[[case]]\n"
      for (i = 1; lines[i] != ""; i++) {
        line = lines[i]
        if (line ~ /^name = /) { sub(/"$/, sprintf("_%04d\"", k), line) }
        if (line ~ /^target = \[/) {
          split(line, xy, /[\[\],]/)
          line = sprintf("target = [%.4f, %.4f]", xy[2] + dx, xy[3] + dy)
        }
        print line
      }
      printf "\n"
    }
  }' scenes/default.toml >> "$lesson"

# The 1 MiB lesson of distinct cases: the default scene's settings, then its six cases over and over, copy k's
# origin moved by k x 1e-7 m in x (no two cases share a question, so no answer is shared), as many as fit in
# 1 MiB (the scene file's limit).
distinct_lesson() {
  local out=$1
  awk '/^\[\[case\]\]/ { exit } { print }' scenes/default.toml > "$out"
  local head_bytes
  head_bytes=$(wc -c < "$out")
  awk -v budget=$((1048576 - head_bytes)) '
    BEGIN { c = -1 }
    /^\[\[case\]\]/ { c++; next }
    c >= 0 && NF > 0 && $0 !~ /^#/ { body[c] = body[c] $0 "\n" }
    END {
      used = 0
      for (k = 0; ; k++) {
        j = k % (c + 1)
        split(body[j], lines, "\n")
        text = "[[case]]\n"
        for (i = 1; lines[i] != ""; i++) {
          line = lines[i]
          if (line ~ /^name = /) { sub(/"$/, sprintf("_%04d\"", k), line) }
          if (line ~ /^origin = \[/) {
            split(line, xy, /[\[\],]/)
            line = sprintf("origin = [%.7f, %s]", xy[2] + k * 1e-7, xy[3])
          }
          text = text line "\n"
        }
        text = text "\n"
        if (used + length(text) > budget) break
        printf "%s", text
        used += length(text)
      }
    }' scenes/default.toml >> "$out"
}
big=$work/lesson_distinct_1mib.toml
distinct_lesson "$big"

echo "== run: the default dynamic five-bar case (scenes/default.toml, fivebar/smooth, dynamic)"
run_cmd="$bin run scenes/default.toml --mechanism fivebar --case smooth --behaviour dynamic --quiet --json $work/run.json"
$run_cmd
sim_s=$(sed -n 's/.*"time_s": *\([0-9.eE+-]*\).*/\1/p' "$work/run.json" | head -1)
echo "simulated time: $sim_s s"
hyperfine -N --warmup 2 --runs "$runs" --export-json "$work/run_h.json" "$run_cmd"
field() { sed -n "s/.*\"$1\": *\([0-9.eE+-]*\).*/\1/p" "$2" | head -1; }
mean=$(field mean "$work/run_h.json") min=$(field min "$work/run_h.json")
user=$(field user "$work/run_h.json") sys=$(field system "$work/run_h.json")
awk -v s="$sim_s" -v m="$mean" -v lo="$min" -v u="$user" -v k="$sys" \
  'BEGIN { printf "run: %.1f x real time (mean %.1f ms), %.1f x at the fastest run (%.1f ms); %.1f x of its CPU time (user + system %.1f ms: the figure on a machine with a core to spare)\n", s / m, 1e3 * m, s / lo, 1e3 * lo, s / (u + k), 1e3 * (u + k) }'

echo "== check: a lesson of $n cases"
holds=$("$bin" check "$lesson" | grep -c " holds: " || true)
echo "claims that hold: $holds of $n"
hyperfine -N --warmup 1 --runs "$runs" -i --export-json "$work/check_h.json" "$bin check $lesson"
mean=$(field mean "$work/check_h.json") user=$(field user "$work/check_h.json") sys=$(field system "$work/check_h.json")
awk -v m="$mean" -v n="$n" -v u="$user" -v k="$sys" \
  'BEGIN { printf "check: %.2f s for %d cases (%.2f ms a case); CPU time user + system %.2f s\n", m, n, 1e3 * m / n, u + k }'

echo "== check: the 1 MiB lesson of distinct cases"
cases=$(grep -c '^\[\[case\]\]' "$big")
echo "$(wc -c < "$big") bytes, $cases cases; claims that hold: $("$bin" check "$big" | grep -c " holds: " || true)"
hyperfine -N --warmup 1 --runs "$runs" -i --export-json "$work/big_h.json" "$bin check $big"
mean=$(field mean "$work/big_h.json") user=$(field user "$work/big_h.json") sys=$(field system "$work/big_h.json")
awk -v m="$mean" -v n="$cases" -v u="$user" -v k="$sys" \
  'BEGIN { printf "check (1 MiB, distinct): %.2f s for %d cases (%.3f ms a case); CPU time user + system %.2f s\n", m, n, 1e3 * m / n, u + k }'
