# Physics outages and stale commands in real time (issue 14;
# docs/reliability.md, "Real time that can be trusted"). A 6-s real-time
# run of case 4, in which one physics producer (road, tire, srm) is frozen
# with SIGSTOP 1.5 s after the run's common start and resumed 3 s later:
# the run is NOT TRUSTED, its first output line names the stopped link
# with a start and a length that cover the stop, the recorder writes no
# result file, and the lab exits 1. Then an 8-s run in which the
# controller is frozen for 5 s: the plant applies no command older than its
# bound after the resume (tau_real stays far below the stop), and counts
# the ones it refused. The stops are timed on the wall clock from the
# plant's "run 0 (case 4) started" line; what they cause does not depend on
# the machine's load: a 3-s stop is 3000 periods, against a bound of 5. A
# run in which the plant's model fails during the outage (on one held block)
# ends with that failure, which names the outage: the other verdict.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

# the verdict is under test: its bounds at their defaults, in every build
sets="$rt_scenario $rt_security $rt_case4 --set tables.table2_cases=4 --set realtime.max_stale_periods=5"

# stop_during ID SERVICE AFTER_S FOR_S LAB_PID: freezes the service of run
# ID AFTER_S after the plant's start line, for FOR_S
stop_during() {
    log_wait "$tmp/$1/logs/plant.log" "^ives-plant: run 0 \(case 4\) started" "$5" || return 1
    _pid=$(pgrep -f -- "ives-$2 .*--run-id $1( |\$)" | head -n 1)
    [ -n "$_pid" ] || return 1
    sleep "$3"
    kill -STOP "$_pid"
    sleep "$4"
    kill -CONT "$_pid"
}

# frozen SERVICE TOPIC CONSUMER: one run with SERVICE frozen for 3 s
frozen() {
    _id=rt-freeze-$1-$$
    "$lab" run "$paper" $sets --set run.duration_s=6 --set run.rms_end_s=6 --run-id $_id \
        --json "$tmp/$_id.json" --out "$tmp/$_id" >"$tmp/$_id.txt" 2>"$tmp/$_id.err" &
    _lab=$!
    stop_during $_id "$1" 1.5 3 $_lab
    _frozen=$?
    wait $_lab
    _rc=$?
    # a freeze that failed shows why: the lab's last words, and the service's
    check_run "$1: found and frozen for 3 s at 1.5 s into the run" $_frozen "$tmp/$_id.err"
    [ $_frozen -eq 0 ] || tail -n 15 "$tmp/$_id/logs/$1.log" 2>/dev/null | sed 's/^/     | /'
    [ $_rc -eq 1 ]; check_run "$1 frozen: the lab exits 1 (exit $_rc)" $((_rc != 1)) "$tmp/$_id.err"
    # The plant may not live through the outage: integrated for seconds on
    # one held block, its model can leave its domain (the UEMF's gap
    # closing). Then no tables come, and the plant's failure names the
    # outage first (service_untimely_context): that is the verdict.
    _failed=$(grep -o -m 1 "the machine could not keep real time ([0-9]* physics outages\{0,1\} of its inputs: .*" "$tmp/$_id.err")
    if [ ! -s "$tmp/$_id.txt" ] && [ -n "$_failed" ]; then
        _from=$(echo "$_failed" | sed -n "s/.*$2 ($1 -> $3) stale from t = \([0-9.]*\) s.*/\1/p")
        echo "  the plant failed in the outage: $(echo "$_failed" | head -c 300)"
        within "$_from" 1.0 3.0
        check "$1 frozen: the failure names the outage of $2 ($1 -> $3), from t = $_from s" $?
        [ ! -e "$tmp/$_id.json" ] && [ ! -d "$tmp/$_id/topics" ]; check "$1 frozen: no result file" $?
        [ -z "$(lab_leftovers $_id)" ]; check "$1 frozen: nothing left running" $?
        return
    fi
    head -n 1 "$tmp/$_id.txt" | grep -q "^PHYSICS OUTAGE, run 1 (case 4, "
    check "$1 frozen: the first output line is a physics outage: $(head -n 1 "$tmp/$_id.txt" | head -c 200)" $?
    # the stopped link's line: its start and its length
    _line=$(grep -F "): $2 ($1 -> $3) stale from t = " "$tmp/$_id.txt" | head -n 1)
    _from=$(echo "$_line" | sed -n 's/.* stale from t = \([0-9.]*\) s for \([0-9.]*\) s.*/\1/p')
    _len=$(echo "$_line" | sed -n 's/.* stale from t = \([0-9.]*\) s for \([0-9.]*\) s.*/\2/p')
    _all=$(echo "$_line" | sed -n 's/.*, \([0-9.]*\) s in all$/\1/p')
    echo "  $2 ($1 -> $3): stale from $_from s for $_len s (the longest); $_all s in all"
    # the stop lasts 3 s; the outage is that, plus the catching up after
    # the resume. Where the lab says that the machine could not keep real
    # time besides (a sanitizer build; beside CPU hogs, where the stop
    # itself comes late and the run's end cuts the outage: 3.110 s from
    # 3.132 s), only the total is judged.
    if timing_representative && ! grep -q "the machine could not keep real time" "$tmp/$_id.txt"; then
        within "$_len" 2.5 4.5 && within "$_from" 1.0 3.0
    else
        within "$_all" 2.5 6
    fi
    check "$1 frozen: the outage of $2 to the $3 starts after 1 s and lasts 2.5-4.5 s ($_from s, $_len s; $_all s in all)" $?
    grep -q "^NOT TRUSTED: .*a physics outage in run 1: .* no --json or --out results were written$" "$tmp/$_id.txt"
    check "$1 frozen: NOT TRUSTED, with the reason" $?
    [ ! -e "$tmp/$_id.json" ] && [ ! -e "$tmp/$_id/fig11.png" ] && [ ! -d "$tmp/$_id/topics" ]
    check "$1 frozen: no result file" $?
    [ -z "$(lab_leftovers $_id)" ]; check "$1 frozen: nothing left running" $?
}

frozen road ives_road_window tire
frozen tire ives_tire_block plant
frozen srm ives_srm_block plant

# the controller frozen for 5 s: passive meanwhile, and after the resume no
# command computed from the state it had before the stop
id=rt-freeze-controller-$$
"$lab" run "$paper" $sets --set run.duration_s=8 --set run.rms_end_s=8 --run-id $id \
    --out "$tmp/$id" >"$tmp/$id.txt" 2>"$tmp/$id.err" &
lab_pid=$!
stop_during $id controller 1.5 5 $lab_pid
check "controller: found and frozen for 5 s at 1.5 s into the run" $?
wait $lab_pid
rc=$?
echo "  the lab's verdict (exit $rc): $(grep '^NOT TRUSTED' "$tmp/$id.txt" | head -c 300)"
tau_max=$(sed -n 's/^tau_real, sensing to actuation .* max \([0-9.]*\)$/\1/p' "$tmp/$id.txt" | head -n 1)
refused=$(sed -n 's/^stale uses: .*commands refused as stale \([0-9]*\)$/\1/p' "$tmp/$id.txt" | head -n 1)
echo "  tau_real max $tau_max ms; commands refused as stale: $refused"
# The bound is 2 controller periods (2 ms) from the state a command was
# computed from; tau_real adds the plant's own lateness on the wall clock.
# Before issue 14 the plant applied a command 4982 ms old here.
# Where the lab says that the machine could not keep real time (a sanitizer
# build; beside CPU hogs: the plant missed 45 % of its periods, tau_real max
# 56.46 ms), the plant's own lateness is judged only against the stop's
# 5000 ms, at a tenth of it.
bound=50
timing_representative && ! grep -q "the machine could not keep real time" "$tmp/$id.txt" || bound=500
within "$tau_max" 0 $bound
check "controller frozen: no command applied older than its bound after the resume (tau_real max $tau_max ms <= $bound ms)" $?
within "$refused" 1 1000000
check "controller frozen: the commands refused as stale are counted ($refused)" $?
grep -q "^ives-plant: run 0: fresh commands again: control resumes at t = " "$tmp/$id/logs/plant.log" &&
    ! grep -q "stale ives_control .*holding it" "$tmp/$id/logs/plant.log"
check "controller frozen: control resumes, and no stale command is held" $?
! grep -q "^PHYSICS OUTAGE.*: ives_control " "$tmp/$id.txt"
check "controller frozen: the control link is not a physics link" $?
[ -z "$(lab_leftovers $id)" ]; check "controller frozen: nothing left running" $?
finish
