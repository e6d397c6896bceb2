#!/bin/sh
# Regenerate the shipped direct designs (docs/controller.md, "Direct design"):
# deploy/gains/direct-tau{0,15,30,40}.json (objective: RMS SMA),
# deploy/gains/direct-wk-tau{0,15,30,40}.json (objective: its ISO 2631-1 W_k
# RMS), and direct-tau{2,5,10}.json, which the delay schedule of
# deploy/scenarios/scheduled.ini also interpolates between; each from zero,
# the paper's gains and our LMI gains, on the paper's scenario. Each design
# prints its figures.
# Usage: deploy/design.sh [BUILD_DIR] [OUT_DIR]   (defaults: build, deploy/gains)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
out=${2:-"$root/deploy/gains"}
cd "$root"
for objective in sma sma_wk; do
    taus="0 15 30 40"
    [ "$objective" = sma ] && taus="0 2 5 10 15 30 40"
    for tau in $taus; do
        echo "design: tau_d = $tau ms, objective $objective"
        "$build/bin/ives-synth" deploy/scenarios/paper.ini --method direct --tau-ms "$tau" \
            --objective "$objective" \
            --start deploy/gains/paper-kc.json --start deploy/gains/paper-kt.json \
            --start deploy/gains/ours-kc.json --start deploy/gains/ours-kt.json --out "$out"
    done
done
