#!/bin/sh
# The plant's and the drive's accuracy curve (docs/model.md, "The plant's
# integrator"; issue 16's accuracy rule): on the paper scenario, the largest
# relative deviation of any RMS value of Tables 2 and 3 (and Fig. 9's run)
# from a tight reference, and the wall time of the run, for each integrator
# (plant.integrator), relative tolerance (plant.rtol) and drive step
# (srm.dt_us). Two references, one per integrator, at rtol 1e-9, atol 1e-12 m
# and srm.dt_us = 1 (the rule's command); their deviation from each other is
# printed first, since neither is exact. Prints a Markdown table.
# Usage: bench/accuracy.sh [BUILD_DIR] [SCENARIO.ini]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
scenario=${2:-"$root/deploy/scenarios/paper.ini"}
sim="$build/bin/ives-sim"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$root/tests/cli/rms_deviation.sh"

# run NAME ARGS...: one ives-sim run on one thread into $tmp/NAME.json; its wall s into $tmp/NAME.s
run() {
    _n=$1; shift
    _t0=$(date +%s.%N)
    "$sim" "$scenario" --jobs 1 "$@" --json "$tmp/$_n.json" >/dev/null
    _t1=$(date +%s.%N)
    echo "$_t0 $_t1" | awk '{ printf "%.3f", $2 - $1 }' >"$tmp/$_n.s"
}

tight="--set plant.rtol=1e-9 --set plant.atol_m=1e-12 --set srm.dt_us=1"
# shellcheck disable=SC2086
run ref-bdf --set plant.integrator=bdf $tight
# shellcheck disable=SC2086
run ref-erk --set plant.integrator=erk $tight
echo "| reference | wall s (one thread) | deviation from the other reference |"
echo "| --- | --- | --- |"
echo "| bdf, rtol 1e-9, atol 1e-12 m, srm.dt_us 1 | $(cat "$tmp/ref-bdf.s") | $(rms_deviation "$tmp/ref-bdf.json" "$tmp/ref-erk.json") |"
echo "| erk, rtol 1e-9, atol 1e-12 m, srm.dt_us 1 | $(cat "$tmp/ref-erk.s") | |"
echo
echo "| plant.integrator | plant.rtol | srm.dt_us | wall s (one thread) | largest deviation from the bdf reference (value) | rule: <= 3e-4 |"
echo "| --- | --- | --- | --- | --- | --- |"
for integ in bdf erk; do
    for rtol in 1e-4 1e-5 3e-6 1e-6; do
        for dt in 5 10; do
            run v --set plant.integrator=$integ --set plant.rtol=$rtol --set srm.dt_us=$dt
            dev=$(rms_deviation "$tmp/v.json" "$tmp/ref-bdf.json")
            ok=$(echo "$dev" | awk '{ print ($1 <= 3e-4) ? "met" : "not met" }')
            echo "| $integ | $rtol | $dt | $(cat "$tmp/v.s") | $dev | $ok |"
        done
    done
done
