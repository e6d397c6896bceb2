#!/bin/sh
# Real-time benchmark (docs/performance.md): in one go on this machine,
#   1. Cyclone DDS's own latency: ddsperf ping / pong over the lab's loopback
#      configuration, just before the lab (one-way = round trip / 2);
#   2. the lab in real time at the default rates (plant, srm, tire and
#      controller at 1 kHz, road at 100 Hz), all six processes, one run of
#      case 4 for DURATION seconds (default 60), nothing injected;
#   3. ddsperf again, just after;
# then prints, as Markdown: each process's loop jitter (wake-up time minus
# its period's start: p50, p99, max) and deadline misses, the latency of each
# topic, and the sensing-to-actuation delay tau_real (state sampled to
# command applied: p50, p99, max), against the targets (tau_real p99 <=
# 0.5 ms, no deadline miss) and as a multiple of the DDS floor.
# Usage: bench/rt_bench.sh [BUILD_DIR] [DURATION_S] [--set section.key=value ...]
#   e.g. bench/rt_bench.sh build 60 --set realtime.sched_fifo=50 --set realtime.lock_memory=true
# The verdict is relaxed and the CPU read as bench/rt_lib.sh says.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
duration=${2:-60}
[ $# -ge 2 ] && shift 2 || shift $#
bin="$build/bin"
. "$root/bench/rt_lib.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds-lab.xml"
domain=${IVES_BENCH_DOMAIN:-191}

# ddsperf_oneway: 10 s of ping-pong, the mean one-way of the last 5 reports, us
ddsperf_oneway() {
    ddsperf -i "$domain" -D 12 pong >"$tmp/pong.txt" 2>&1 &
    pong=$!
    sleep 1
    ddsperf -i "$domain" -D 10 ping >"$tmp/ping.txt" 2>&1 || true
    wait "$pong" || true
    awk '/ mean / { for (i = 1; i <= NF; i++) if ($i == "mean") { v = $(i + 1); sub(/us/, "", v); a[n++] = v } }
        END { if (n == 0) { print "nan"; exit } s = 0; k = 0; for (i = (n > 5 ? n - 5 : 0); i < n; i++) { s += a[i]; k++ }
              printf "%.2f", s / k / 2 }' "$tmp/ping.txt"
}

before=$(ddsperf_oneway)
rt_measure "$bin" "$duration" "$tmp" "$@" || exit 1
after=$(ddsperf_oneway)
j="$tmp/rt.json"

echo "Real time, case 4 for $duration s, $(jq -r '.runs[0].realtime.services.plant.scheduling' "$j"); ddsperf one-way $before us before, $after us after"
echo
echo "| process | periods | deadline misses | skipped | overrun max ms | wake-up jitter p50 ms | p99 ms | max ms |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
for s in plant srm tire controller road; do
    jq -r --arg s "$s" '.runs[0].realtime.services[$s] | "| \($s) | \(.periods) | \(.deadline_misses) | \(.skipped) | \(.overrun_max_ms) | \(.wake_ms.p50) | \(.wake_ms.p99) | \(.wake_ms.max) |"' "$j"
done
echo
lab_cpu "$tmp" | awk -v d="$duration" '{ printf "CPU of the lab processes: %.2f s in all, %.0f %% of one core over the %s s run;", $1, 100 * $1 / d, d
    for (i = 2; i < NF; i += 2) printf " %s %.2f s", $i, $(i + 1); print "" }'
echo
echo "| topic | rate Hz | latency p50 ms | p99 ms | max ms | p50 / DDS floor | lost | stale |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
for t in ives_plant_state ives_road_window ives_srm_block ives_tire_block ives_control; do
    jq -r --arg t "$t" --arg floor "$before" '.runs[0].realtime.topics[$t] |
        "| \($t) | \(.rate_hz) | \(.latency_ms.p50) | \(.latency_ms.p99) | \(.latency_ms.max) | \((.latency_ms.p50 * 1000 / ($floor | tonumber)) | floor) x | \(.lost) | \(.stale) |"' "$j"
done
echo
jq -r '.runs[0].realtime.tau_ms as $t | ([.runs[0].realtime.services[].deadline_misses] | add) as $m |
    "| sensing to actuation, tau_real | p50 \($t.p50) ms, p99 \($t.p99) ms, max \($t.max) ms (\($t.count) steps) |\n| target: tau_real p99 <= 0.5 ms | \(if $t.p99 <= 0.5 then "met" else "not met, by \(($t.p99 - 0.5) * 1000 | floor) us" end) |\n| target: no deadline miss in the run | \(if $m == 0 then "met" else "not met: \($m) misses" end) |\n| RMS SMA | \(.runs[0].rms.sma) m/s^2 |"' "$j" |
    sed '1i | quantity | value |\n| --- | --- |'
