#!/bin/sh
# The main job: install what IVES needs, build it, and run the paper's scenario,
# printing Tables 2 and 3 and the Fig. 9 comparison. Extra arguments go to
# ives-sim (e.g. --json results.json --out results/).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/deploy/setup.sh"
"$root/deploy/build.sh"
exec "$root/build/bin/ives-sim" "$root/deploy/scenarios/paper.ini" "$@"
