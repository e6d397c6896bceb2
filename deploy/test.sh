#!/bin/sh
# The tests: install what IVES needs, build it twice (plain, and with
# AddressSanitizer + UndefinedBehaviorSanitizer) and run the CTest suite on
# both builds.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/deploy/setup.sh"
jobs=$(nproc)

IVES_BUILD_DIR="$root/build" "$root/deploy/build.sh"
ctest --test-dir "$root/build" -j "$jobs" --output-on-failure

IVES_BUILD_DIR="$root/build-sanitize" "$root/deploy/build.sh" -DIVES_SANITIZE=ON
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$root/build-sanitize" -j "$jobs" --output-on-failure
