#!/bin/sh
# Real time, two builds side by side (docs/performance.md, "Real time"): N
# pairs of DURATION-s real-time runs of case 4, nothing injected, run A then
# B, A then B..., so that a drift of the machine's speed falls on both.
# Each run is this checkout's deploy/ives-lab with the executables of one
# build and the same PKI, the verdict relaxed and the CPU read as
# bench/rt_lib.sh says (the handshake included).
# Prints, as Markdown, one row per run: the periods missed or skipped by
# all processes, tau_real p50 and p99, and the CPU time (user + system) of
# all the lab's processes; then the median of each column for A and for B.
# Usage: bench/rt_compare.sh A_BUILD B_BUILD [N] [DURATION_S] [ives-lab options]
#   e.g. bench/rt_compare.sh ../old/build build 5 20 --insecure
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 2 ] || { echo "usage: bench/rt_compare.sh A_BUILD B_BUILD [N] [DURATION_S] [ives-lab options]" >&2; exit 2; }
a=$(cd "$1" && pwd)
b=$(cd "$2" && pwd)
n=${3:-5}
duration=${4:-20}
[ $# -ge 4 ] && shift 4 || shift $#
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$root/bench/rt_lib.sh"

# one NAME BUILD K: a run; appends "NAME missed p50 p99 cpu" to $tmp/rows
one() {
    name=$1 build=$2 pair=$3
    shift 3
    rt_measure "$build/bin" "$duration" "$tmp" "$@" || exit 1
    missed=$(jq '[.runs[0].realtime.services[] | .deadline_misses + .skipped] | add' "$tmp/rt.json")
    p50=$(jq '.runs[0].realtime.tau_ms.p50' "$tmp/rt.json")
    p99=$(jq '.runs[0].realtime.tau_ms.p99' "$tmp/rt.json")
    cpu=$(lab_cpu "$tmp" | cut -d' ' -f1)
    echo "$name $missed $p50 $p99 $cpu" >>"$tmp/rows"
    echo "| $name | $pair | $missed | $p50 | $p99 | $cpu |"
}

echo "Real time, case 4 for $duration s, $n pairs; A = $a, B = $b; options: ${*:-none}"
echo
echo "| build | pair | periods missed or skipped | tau_real p50 ms | p99 ms | CPU s |"
echo "| --- | --- | --- | --- | --- | --- |"
: >"$tmp/rows"
k=1
while [ "$k" -le "$n" ]; do
    one A "$a" "$k" "$@"
    one B "$b" "$k" "$@"
    k=$((k + 1))
done
echo
for w in A B; do
    awk -v w="$w" '$1 == w' "$tmp/rows" >"$tmp/$w"
    med() { sort -g -k"$1","$1" "$tmp/$w" | awk -v c="$1" '{ v[NR] = $c } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
    echo "median $w: $(med 2) periods missed or skipped, tau_real p50 $(med 3) ms, p99 $(med 4) ms, CPU $(med 5) s ($(awk -v c="$(med 5)" -v d="$duration" 'BEGIN { printf "%.0f", 100 * c / d }') % of one core over the run)"
done
