# Shared preamble of the command-line tests (sourced, not run): the binaries,
# the paper scenario, a private temporary folder, and pass/fail counting.
sim="$IVES_BIN/ives-sim"
paper="$IVES_SOURCE_DIR/deploy/scenarios/paper.ini"
tmp=$(mktemp -d)
trap '[ -n "${IVES_KEEP_TMP:-}" ] || rm -rf "$tmp"' EXIT
fails=0
passes=0

# check NAME STATUS: records one check from an exit status
check() {
    if [ "$2" -eq 0 ]; then echo "ok   $1"; passes=$((passes + 1)); else echo "FAIL $1"; fails=$((fails + 1)); fi
}

# check_run NAME STATUS ERRFILE: check of a run's exit status that, when the
# run failed, shows the end of its stderr (what a CI log needs to explain it)
check_run() {
    check "$1" "$2"
    [ "$2" -eq 0 ] || tail -n 30 "$3" | sed 's/^/     /'
}

# check_refused NAME WANT CMD...: a check that CMD, under `timeout 20` (so
# that a command that blocks fails instead of hanging CTest), exits 1 with
# nothing on stdout and WANT (a fixed string) in its stderr
check_refused() {
    _name=$1; _want=$2; shift 2
    timeout 20 "$@" >"$tmp/refused.out" 2>"$tmp/refused.err"
    _rc=$?
    if [ $_rc -eq 1 ] && grep -qF -- "$_want" "$tmp/refused.err" && [ ! -s "$tmp/refused.out" ]; then
        check "$_name: $(head -c 160 "$tmp/refused.err")" 0
    else
        check "$_name (exit $_rc; 124: timed out): $(head -c 300 "$tmp/refused.err")" 1
    fi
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
# (sh has no local variables: the helpers' own are prefixed with _)
lab_start() {
    _d=$1; _id=$2; shift 2
    for _s in $lab_services; do
        "$IVES_BIN/ives-$_s" "$@" --domain "$_d" --run-id "$_id" >"$tmp/$_id.$_s.log" 2>&1 &
        eval "lab_pid_$_s=$!"
    done
}

# lab_leftovers RUN_ID: prints the processes of a run that are still alive
# (the run id as a whole word on their command line)
lab_leftovers() {
    pgrep -af -- "--run-id $1( |\$)" || true
}

# log_wait FILE PATTERN [PID]: waits (up to 120 s, or while process PID
# lives) until a line of FILE matches the extended regular expression
# PATTERN, looking every 10 ms, so that a test can time what it does on what
# a service logs
log_wait() {
    for _i in $(seq 1 12000); do
        grep -q -E -- "$2" "$1" 2>/dev/null && return 0
        [ -z "${3:-}" ] || kill -0 "$3" 2>/dev/null || return 1
        sleep 0.01
    done
    return 1
}

# log_pid FILE SERVICE: the process id SERVICE logged in its start line
log_pid() {
    sed -n "s/^ives-$2: .* pid \([0-9]*\), scenario_hash .*/\1/p" "$1" 2>/dev/null
}

# lab_domain ERRFILE: the DDS domain ives-lab says (on stderr) it runs on
lab_domain() {
    sed -n 's/.* on DDS domain \([0-9]*\),.*/\1/p' "$1" | head -n 1
}

# lab_wait_started ERRFILE PID: waits (up to 120 s, or while the launcher
# PID lives) until ives-lab says it started its processes, and so holds its
# domain
lab_wait_started() {
    log_wait "$1" " on DDS domain [0-9]+," "$2"
}

# udp_wait_bound PORT: waits (up to 30 s) until a UDP socket of this host is
# bound to PORT (/proc/net/udp and udp6)
udp_wait_bound() {
    for _i in $(seq 1 300); do
        for _hex in $(awk 'FNR > 1 { n = split($2, a, ":"); print a[n] }' /proc/net/udp /proc/net/udp6 2>/dev/null); do
            [ $((0x$_hex)) -eq "$1" ] && return 0
        done
        sleep 0.1
    done
    return 1
}

# lab_wait_running RUN_ID SERVICES...: waits (up to 120 s each) until each
# service started by lab_start has passed the start handshake
lab_wait_running() {
    _id=$1; shift
    for _s in "$@"; do
        log_wait "$tmp/$_id.$_s.log" "ready; running" || return 1
    done
}

# --- real time (tests/cli/test_rt_*.sh) ------------------------------------
# The short scenario in real time: 1 s runs, RMS over 0.3-1 s.
rt_scenario="--set run.mode=realtime --set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 \
--set tables.table3_cases= --set tables.fig9_case=0"

# The real-time tests run --insecure and ask for SCHED_FIFO (granted to
# root, as in CI; refused and said elsewhere). On this 2-core machine the
# secure real-time lab needs more than its two cores: the plant missed
# 90-97 % of its periods in 5 of 5 quiet 6-s runs of case 4 (SMA 35-55 %
# above lockstep), and with SCHED_FIFO still 31-33 %; insecure on the normal
# scheduler 41 %; insecure with SCHED_FIFO 1.9-6.2 % (SMA within 4 % of
# lockstep; docs/reliability.md, "Real time that can be trusted"). The lab
# then says that the machine could not keep real time, which tests the
# machine, not the lab. So the secure lab is tested in lockstep, and in real
# time by tests/cli/test_security_lab.sh, which checks its permissions, not
# its timing.
rt_security="--insecure --set realtime.sched_fifo=10"
# IVES_TEST_COMPOSE (tests/CMakeLists.txt, the *_composed variants): the
# same real-time tests with those services composed in one ives-container
[ -z "${IVES_TEST_COMPOSE:-}" ] || rt_security="$rt_security --compose $IVES_TEST_COMPOSE"
# The lab's verdict on real time (realtime.max_miss_pct, max_stale_periods)
# judges the machine's timing. On this 2-core machine a healthy run with
# SCHED_FIFO still sees physics outages of 7-40 ms (9 of 10 quiet 6-s runs
# of case 4, bench/rt_trust.sh; docs/reliability.md), beside which the RMS
# values stay within a few % of lockstep: the tests of the plumbing allow
# 50 periods (50 ms at the plant's 1 kHz) rather than the default 5, and
# keep the default share of missed periods, in every build: a sanitizer
# build is judged by the same verdict, which there is almost always that
# the machine could not keep real time (rt_try). tests/cli/test_rt_outage.sh,
# the test of the verdict itself, sets the defaults again.
rt_verdict="--set realtime.max_stale_periods=50"
# A test that judges the physics (an RMS against lockstep, or against the
# passive DVAS) judges it only on a run the lab trusts at its own defaults:
# no relaxed bound (a run trusted under the 50 periods above came out 16 %
# off lockstep in case 4, with the physics composed).
rt_physics_verdict=""
rt_sets="$rt_scenario $rt_security $rt_verdict"

# A real-time test reads the lab's own verdict first. A run the lab did not
# trust for its timing (stdout: "the machine could not keep real time", or a
# physics outage the test did not cause) says nothing of the physics: the
# test runs it again, up to 3 runs in all. After a third, the test stops
# there, says so, and exits 77, which CTest counts as skipped, not passed
# (tests/CMakeLists.txt): this machine's speed drifts (ives-sim --jobs 1 on
# the paper scenario took 8.0 to 12.9 s within one hour, quiet), and in its
# slow spells no real-time run keeps its periods, which is what the lab then
# says; a failure would say nothing of the code. In a sanitizer build, whose
# processes run several times slower (the srm missed 93-97 % of its periods
# in quiet runs), one run is tried: what it can still show is a sanitizer's
# report, which fails the test (rt_sanitizer_reports).
# rt_untimely OUT: whether the lab's stdout OUT gives such a verdict, or
# its stderr beside it (OUT with .err for its extension) names a process
# that failed after the machine lost real time (a model integrated on
# inputs held too long can leave its domain: common/lab/ives_service.c,
# service_untimely_context)
rt_untimely() {
    grep -q -e "the machine could not keep real time" -e "NOT TRUSTED: a physics outage" "$1" 2>/dev/null ||
        grep -q -e "the machine could not keep real time" "${1%.*}.err" 2>/dev/null
}
# rt_reason OUT: the lab's reason, for the log
rt_reason() {
    { grep -o -e "NOT TRUSTED: .*" "$1"; grep -o -e "the machine could not keep real time.*" "${1%.*}.err"; } 2>/dev/null |
        head -n 1 | head -c 400
}
# The lab's own log folders (those of runs without --out, kept when a
# process failed) go under $tmp, where rt_sanitizer_reports looks.
export TMPDIR="$tmp"
# rt_sanitizer_reports: the files under $tmp (the runs' stdout, stderr and
# logs) that hold an AddressSanitizer, LeakSanitizer or UBSan report
rt_sanitizer_reports() {
    grep -rl -e "ERROR: AddressSanitizer" -e "ERROR: LeakSanitizer" -e "runtime error:" "$tmp" 2>/dev/null
}
# rt_try FN OUT: runs FN (one attempt: it runs the lab with its stdout in
# OUT) until the lab gives a verdict on its timing that is not against it,
# up to 3 times (once in a sanitizer build); when it never did, the test
# ends as skipped (exit 77), after the checks so far, the reason and the
# check that no sanitizer reported an error
rt_try() {
    _tries=3
    timing_representative || _tries=1
    _try=0
    while [ $_try -lt $_tries ]; do
        _try=$((_try + 1))
        "$1"
        rt_untimely "$2" || return 0
        echo "  run $_try of $_tries not trusted for its timing: $(rt_reason "$2")"
    done
    _reports=$(rt_sanitizer_reports)
    [ -z "$_reports" ]; check "no sanitizer report in the untrusted runs' output and logs ($_reports)" $?
    echo "SKIPPED: the machine could not keep real time in $_tries run(s) (the last: $(rt_reason "$2"))"
    echo "$passes passed, $fails failed, 1 skipped"
    [ "$fails" -eq 0 ] || exit 1
    exit 77
}

# Case 4 with the direct design for 15 ms (330 ms of margin beyond its own
# delay) rather than the paper's K_t (9.6 ms): the tests of the real-time
# plumbing must not hang on the scheduling's tail, which in a sanitizer
# build skips most periods and can drive K_t's loop unstable.
rt_case4="--set case4.gains=$IVES_SOURCE_DIR/deploy/gains/direct-tau15.json"

# jq_num FILE FILTER: a number of a JSON file (jq), or "null"
jq_num() {
    jq -r "$2" "$1" 2>/dev/null
}

# within X LO HI: whether LO <= X <= HI (numbers, awk)
within() {
    awk -v x="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(x != "" && x != "null" && x + 0 >= lo + 0 && x + 0 <= hi + 0) }'
}

# timing_representative: whether wall-clock timing means what it says here:
# not in a sanitizer build, where every process runs several times slower and
# the real-time lab overloads the machine (the checks that depend on timing
# then print what they measured and do not judge it)
timing_representative() {
    [ "${IVES_SANITIZED:-0}" = 0 ]
}
