#!/bin/sh
# Configure and build IVES into build/ (or $IVES_BUILD_DIR). Extra arguments
# go to cmake, e.g. -DIVES_SANITIZE=ON.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${IVES_BUILD_DIR:-"$root/build"}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
