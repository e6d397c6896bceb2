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

# --- the lab (tests/cli/test_lab_*.sh) ---------------------------------------
lab="$IVES_SOURCE_DIR/deploy/ives-lab"
export IVES_BIN
# Services started by hand use the launcher's Cyclone DDS configuration.
export CYCLONEDDS_URI="file://$IVES_SOURCE_DIR/deploy/cyclonedds-lab.xml"
lab_services="road srm tire controller plant recorder"

# A short version of the paper scenario: 1 s runs of cases 1-4, case 4 at
# tau = 15 ms (Table 3) and case 1 without the UEMF (Fig. 9).
short_sets="--set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 \
--set tables.table3_cases=4 --set tables.table3_tau_ms=0,15 --set tables.fig9_case=1"

# lab_start DOMAIN RUN_ID ARGS...: starts every service by hand in the
# background, logs in $tmp/<run_id>.<service>.log; pids in lab_pid_<service>
lab_start() {
    d=$1; id=$2; shift 2
    for s in $lab_services; do
        "$IVES_BIN/ives-$s" "$@" --domain "$d" --run-id "$id" >"$tmp/$id.$s.log" 2>&1 &
        eval "lab_pid_$s=$!"
    done
}

# lab_leftovers RUN_ID: prints the processes of a run that are still alive
lab_leftovers() {
    pgrep -af -- "--run-id $1" | grep -v pgrep || true
}
