#!/bin/sh
# Coupling error of the exchange step: RMS values of case 1 and case 4 as the
# base exchange step shrinks, with the controller period held at 1 ms (so the
# control loop is the same digital controller at every step) and every other
# period at one base step. Prints a Markdown table (docs/results.md).
# Usage: bench/convergence.sh [BUILD_DIR] [extra ives-sim args...]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
[ $# -gt 0 ] && shift
sim="$build/bin/ives-sim"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# json_rms FILE CASE KEY: the rms.KEY of the first run of CASE in an ives-sim JSON
json_rms() {
    awk -v want="$2" -v key="\"$3\":" '
        /"case":/ { gsub(/[^0-9]/, "", $2); c = $2 }
        /"rms":/ { inrms = 1 }
        inrms && $1 == key && c == want && !done { v = $2; gsub(/,/, "", v); print v; done = 1 }
        /}/ { inrms = 0 }' "$1"
}

echo "| exchange_us | controller.period_steps | case 1 SMA m/s² | case 1 ECC 1e-5 m | case 1 RS 1e-3 m | case 1 TD 1e-4 m | case 4 SMA m/s² | case 4 ECC 1e-5 m | case 4 RS 1e-3 m | case 4 TD 1e-4 m |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for ex in 1000 500 200 100; do
    steps=$((1000 / ex))
    "$sim" "$root/deploy/scenarios/paper.ini" --set run.exchange_us=$ex \
        --set controller.period_steps=$steps --set road.period_steps=$((10 * steps)) \
        --set tables.table3_cases= --set tables.fig9_case=0 "$@" --json "$tmp/r.json" >/dev/null
    row="| $ex | $steps"
    for c in 1 4; do
        for k in sma ecc rs td; do
            v=$(json_rms "$tmp/r.json" $c $k)
            case $k in
                sma) s=1 ;; ecc) s=100000 ;; rs) s=1000 ;; td) s=10000 ;;
            esac
            row="$row | $(awk -v v="$v" -v s="$s" 'BEGIN { printf "%.5f", v * s }')"
        done
    done
    echo "$row |"
done
