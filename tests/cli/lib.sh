# Shared preamble of the command-line tests (sourced, not run): the binaries,
# the paper scenario, a private temporary folder, and pass/fail counting.
sim="$IVES_BIN/ives-sim"
paper="$IVES_SOURCE_DIR/deploy/scenarios/paper.ini"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
passes=0

# check NAME STATUS: records one check from an exit status
check() {
    if [ "$2" -eq 0 ]; then echo "ok   $1"; passes=$((passes + 1)); else echo "FAIL $1"; fails=$((fails + 1)); fi
}

# finish: the summary line CTest reads, and the exit status
finish() {
    echo "$passes passed, $fails failed"
    [ "$fails" -eq 0 ]
}
