#!/bin/sh
# Memory over a long real-time run (docs/performance.md): runs case 4 in real
# time for DURATION seconds (default 600) with --out (so the recorder streams
# every topic's CSV and the run's time series), samples every process's
# resident set (VmRSS) every 10 s, and prints, per process, the RSS at 30 s,
# at the last sample before the run ends, and the difference, against the
# bound of 10 MB.
# Usage: bench/rt_memory.sh [BUILD_DIR] [DURATION_S]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
duration=${2:-600}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
id="rtmem-$$"
IVES_BIN="$build/bin" "$root/deploy/ives-lab" run "$root/deploy/scenarios/paper.ini" --set run.mode=realtime \
    --set run.duration_s="$duration" --set run.rms_start_s=1 --set run.rms_end_s="$duration" \
    --set tables.table2_cases=4 --set tables.table3_cases= --set tables.fig9_case=0 \
    --run-id "$id" --out "$tmp/out" --json "$tmp/rt.json" >"$tmp/rt.txt" 2>"$tmp/rt.err" &
lab=$!
start=$(date +%s)
: >"$tmp/rss"
while kill -0 "$lab" 2>/dev/null; do
    now=$(( $(date +%s) - start ))
    for p in $(pgrep -f -- "--run-id $id( |\$)" || true); do
        # a process may end between pgrep and the reads
        name=$( (tr '\0' ' ' <"/proc/$p/cmdline") 2>/dev/null | awk '{ n = $1; sub(/.*\//, "", n); print n }' || true)
        rss=$( (awk '/^VmRSS/ { print $2 }' "/proc/$p/status") 2>/dev/null || true)
        case $name in ives-*) [ -n "$rss" ] && echo "$now $name $rss" >>"$tmp/rss" ;; esac
    done
    sleep 10
done
wait "$lab" || { echo "the run failed:"; tail "$tmp/rt.err"; exit 1; }
echo "Real time, case 4 for $duration s with --out ($(du -sh "$tmp/out" | cut -f1) written)"
echo
echo "| process | RSS at 30 s, MB | RSS at the end, MB | growth, MB | within 10 MB |"
echo "| --- | --- | --- | --- | --- |"
awk -v end="$duration" '
    { t = $1; n = $2; r = $3 / 1024
      if (t >= 30 && !(n in first)) first[n] = r
      last[n] = r }
    END { for (n in first) { g = last[n] - first[n]
          printf "| %s | %.1f | %.1f | %+.1f | %s |\n", n, first[n], last[n], g, (g <= 10 ? "yes" : "NO") } }' "$tmp/rss" | sort
