#!/bin/sh
# The lab across hosts against the lab on one host (issue 17;
# docs/performance.md, "Across hosts"), side by side in one go, in turn:
#   lockstep: the paper scenario's Table 2 runs (4 runs of 3 s), secure, on
#     one host (loopback) and on the 3 namespace hosts of
#     deploy/hosts/three-netns, ROUNDS times each: the time after the start
#     handshake, the UDP datagrams sent per exchange step (this machine's
#     network and the hosts' namespaces, /proc/net/snmp), and whether the
#     JSON is ives-sim's;
# and the same lab on one host with the physics composed as three-netns
# composes it (--compose srm,tire,plant), which separates the placement's
# effect from the composition's;
#   real time: one 10-s run of case 4 each way: tau_real p50 and p99, the
#     deadline misses, and each topic's latency (p50, p99), with the lab's
#     verdict relaxed as bench/rt_lib.sh does.
# Usage: bench/hosts_bench.sh [BUILD_DIR] [ROUNDS]   (root: network namespaces)
# Brings up the hosts with deploy/ives-hosts up 3 if they are not, and takes
# them down after if it did.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
rounds=${2:-3}
bin="$build/bin"
lab="$root/deploy/ives-lab"
hosts_tool="$root/deploy/ives-hosts"
three="$root/deploy/hosts/three-netns"
tmp=$(mktemp -d)
made=0
"$hosts_tool" status | grep -q "^ives-h1:" || made=1
trap '[ $made -eq 1 ] && "$hosts_tool" down >/dev/null 2>&1; rm -rf "$tmp"' EXIT
"$hosts_tool" up 3 >/dev/null
IVES_BIN="$bin" "$root/deploy/ives-pki" "$tmp/pki" 2>/dev/null
scenario="$root/deploy/scenarios/paper.ini"
t2="--set tables.table3_cases= --set tables.fig9_case=0"
# shellcheck disable=SC2086
"$bin/ives-sim" "$scenario" $t2 --json "$tmp/sim.json" >/dev/null

# udp: the UDP datagrams sent so far, on this machine and in the 3 hosts
udp() {
    { cat /proc/net/snmp; for k in 1 2 3; do ip netns exec "ives-h$k" cat /proc/net/snmp; done; } |
        awk '/^Udp: [0-9]/ { n += $5 } END { print n }'
}
# lockstep NAME OPTIONS...: one lab run; appends "after-handshake-s datagrams same" to $tmp/NAME.rows
lockstep() {
    _n=$1; shift
    rm -rf "$tmp/logs"
    _u0=$(udp)
    # shellcheck disable=SC2086
    IVES_BIN="$bin" "$lab" run "$scenario" $t2 --pki "$tmp/pki" "$@" --json "$tmp/$_n.json" --logs "$tmp/logs" \
        >/dev/null 2>"$tmp/$_n.err" || { cat "$tmp/$_n.err" >&2; exit 1; }
    _u1=$(udp)
    _s=$(sed -n 's/.* in \([0-9.]*\) s after the start handshake.*/\1/p' "$tmp/logs/recorder.log")
    _steps=$(sed -n 's/.*(\([0-9]*\) steps).*/\1/p' "$tmp/logs/recorder.log")
    cmp -s "$tmp/sim.json" "$tmp/$_n.json" && _same=yes || _same=NO
    echo "$_s $(( (_u1 - _u0) )) $_steps $_same" >>"$tmp/$_n.rows"
}
for r in $(seq 1 "$rounds"); do
    lockstep one
    lockstep composed --compose srm,tire,plant
    lockstep three --hosts "$three"
done
# med FILE: "median (min-max)" of the first column
med() {
    awk '{ print $1 }' "$1" | sort -n | awk '{ v[NR] = $1 } END {
        m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.3f s (%.3f-%.3f)", m, v[1], v[NR] }'
}
dgs() { awk '{ d += $2; s += $3 } END { printf "%.1f", d / s }' "$1"; }
same() { awk '$4 != "yes" { bad = 1 } END { print bad ? "NO" : "yes" }' "$1"; }
echo "Lockstep, secure, the paper scenario's Table 2 runs, $rounds rounds each, in turn"
echo
echo "| placement | after the handshake, median (range) | datagrams per step | JSON == ives-sim |"
echo "| --- | --- | --- | --- |"
echo "| one host, loopback, six processes | $(med "$tmp/one.rows") | $(dgs "$tmp/one.rows") | $(same "$tmp/one.rows") |"
echo "| one host, loopback, --compose srm,tire,plant (three-netns's processes) | $(med "$tmp/composed.rows") | $(dgs "$tmp/composed.rows") | $(same "$tmp/composed.rows") |"
echo "| 3 namespace hosts (three-netns) | $(med "$tmp/three.rows") | $(dgs "$tmp/three.rows") | $(same "$tmp/three.rows") |"
echo

# real time
rt() {
    _n=$1; shift
    IVES_BIN="$bin" "$lab" run "$scenario" --pki "$tmp/pki" --set run.mode=realtime --set run.duration_s=10 \
        --set run.rms_start_s=1 --set run.rms_end_s=10 --set tables.table2_cases=4 $t2 \
        --set realtime.max_miss_pct=100 --set realtime.max_stale_periods=1000000 "$@" \
        --json "$tmp/$_n.json" >/dev/null 2>"$tmp/$_n.err" || { cat "$tmp/$_n.err" >&2; exit 1; }
}
rt rt-one
rt rt-composed --compose srm,tire,plant
rt rt-three --hosts "$three"
echo "Real time, secure, 10 s of case 4 (one run each, in turn)"
echo
echo "| placement | tau_real p50 ms | tau_real p99 ms | deadline misses |"
echo "| --- | --- | --- | --- |"
for n in one composed three; do
    case $n in
        one) p="one host, six processes" ;;
        composed) p="one host, --compose srm,tire,plant" ;;
        three) p="3 namespace hosts (three-netns)" ;;
    esac
    jq -r --arg p "$p" '.runs[0].realtime |
        "| \($p) | \(.tau_ms.p50) | \(.tau_ms.p99) | \([.services[].deadline_misses] | add) |"' "$tmp/rt-$n.json"
done
echo
echo "| topic, latency p50 / p99 ms | one host, six processes | one host, composed | 3 namespace hosts |"
echo "| --- | --- | --- | --- |"
for t in ives_plant_state ives_road_window ives_srm_block ives_tire_block ives_control; do
    row="| $t"
    for n in one composed three; do
        row="$row | $(jq -r ".runs[0].realtime.topics.$t.latency_ms | \"\(.p50) / \(.p99)\"" "$tmp/rt-$n.json")"
    done
    echo "$row |"
done
