#!/usr/bin/env bash
# Runs two builds of haptics_tick_bench alternately, N times each (before, after, before, ...), and prints per run
# the five-bar dynamic tick's Google Benchmark median (3 repetitions) and its Report line's wall and CPU medians
# (1,000 timed ticks) [us]. Alternating in the same minutes keeps the machine's drift out of the comparison.
# Usage: bench/haptics/alternate_tick_runs.sh BEFORE_BENCH AFTER_BENCH [N=20]
set -euo pipefail
before=$1 after=$2 n=${3:-20}
for i in $(seq 1 "$n"); do
  for which in before after; do
    bin=$before
    [ "$which" = after ] && bin=$after
    out=$(KINHAPTICS_BENCH_HAPLY_SECONDS=1 chrt -f 10 "$bin" 1000 --benchmark_filter='BM_TickFiveBarDynamicScripted$' \
          --benchmark_repetitions=3 --benchmark_min_time=0.3 --benchmark_report_aggregates_only=true 2>/dev/null)
    bm=$(echo "$out" | awk '/BM_TickFiveBarDynamicScripted_median/ {printf "%.3f", $2 / 1000}')
    wall=$(echo "$out" | awk '/^fivebar dynamic scripted +wall/ {print $8}')
    cpu=$(echo "$out" | awk '/^fivebar dynamic scripted +cpu/ {print $8}')
    echo "$i $which bm_us=$bm report_wall_us=$wall report_cpu_us=$cpu load=$(cut -d' ' -f1 /proc/loadavg)"
  done
done
