#!/bin/sh
# The main job: install what IVES needs, build it, and run the paper's scenario
# as a lab of independent processes over Cyclone DDS on this host (lockstep),
# printing Tables 2 and 3 and the Fig. 9 comparison. Extra arguments go to
# ives-lab run (e.g. --json results.json --out results/).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/deploy/setup.sh"
"$root/deploy/build.sh"
exec "$root/deploy/ives-lab" run "$root/deploy/scenarios/paper.ini" "$@"
