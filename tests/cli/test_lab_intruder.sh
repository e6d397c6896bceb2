# Pinned writers, without DDS Security (--insecure): another program that
# joins a lockstep lab's domain and partition (tests/tools/ives_intruder.c)
# and publishes ives_control samples of 2500 N stamped ahead of the real
# controller, NaN commands under a wrong scenario hash, or a forged FAILED
# status for "plant (pid 4242)", cannot feed the lab, stop it, or have a
# real peer blamed: its samples are dropped and counted as foreign by the
# plant, it is logged once with its GUID and host, the recorder (which reads
# the topic's copy, not the topic) counts and logs the writer, the printed case 3 equals the clean
# reference (ives-sim) as printed, and the run is still not trusted: the
# table ends with NOT TRUSTED, no JSON is written and ives-lab exits 1. An
# ives_control writer that never writes and lets its liveliness lapse (it
# could make the live controller look dead) makes the run NOT TRUSTED too,
# and so does an ives_status writer that never writes.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
intruder="$IVES_BIN/ives-intruder"
sets="--set run.duration_s=8.0 --set run.rms_start_s=1.0 --set run.rms_end_s=8.0 --set tables.table2_cases=3 \
--set tables.table3_cases= --set tables.fig9_case=0"

# shellcheck disable=SC2086
"$sim" "$paper" $sets >"$tmp/ref.txt" 2>&1
check "the clean reference (ives-sim)" $?

# attack RUN_ID MODE...: a lab run with the intruder started once the plant
# runs; the lab's stdout, stderr and logs in $tmp/RUN_ID.*, the intruder's in
# $tmp/RUN_ID.intruder
attack() {
    _id=$1; shift
    # shellcheck disable=SC2086
    "$lab" run "$paper" $sets --insecure --run-id "$_id" --logs "$tmp/$_id.logs" --json "$tmp/$_id.json" \
        >"$tmp/$_id.txt" 2>"$tmp/$_id.err" &
    _lab=$!
    log_wait "$tmp/$_id.logs/plant.log" "ready; running" "$_lab" ||
        { echo "     the plant never ran"; wait $_lab; return 99; }
    _d=$(lab_domain "$tmp/$_id.err")
    "$intruder" --domain "$_d" --partition "$_id" --run-id "$_id" --seconds 4 "$@" >"$tmp/$_id.intruder" 2>&1
    wait $_lab
    _rc=$?
    return $_rc
}

# 1. control samples of 2500 N stamped ahead
attack forge-u-$$ --publish-control 2500
rc=$?
[ $rc -eq 1 ]; check "ives-lab exits 1 after an intruder published ives_control (exit $rc)" $?
grep -q "intruder: wrote [1-9]" "$tmp/forge-u-$$.intruder"
check "the intruder did write: $(tail -n 1 "$tmp/forge-u-$$.intruder")" $?
# the recorder reads the topic's copy, not the topic: it counts the writer
foreign=$(awk -F'|' '$1 ~ /^ives_control / { gsub(/ /, "", $6); print $6 }' "$tmp/forge-u-$$.txt")
[ -n "$foreign" ] && [ "$foreign" -gt 0 ]; check "the recorder counts $foreign foreign ives_control writer" $?
[ "$(grep -c "a foreign writer on ives_control: participant [0-9a-f:]* on host " \
    "$tmp/forge-u-$$.logs/recorder.log")" = 1 ]
check "the recorder logs it once, with its GUID and host" $?
grep -q "^NOT TRUSTED: " "$tmp/forge-u-$$.txt"; check "the table ends with NOT TRUSTED and the reason" $?
[ ! -e "$tmp/forge-u-$$.json" ]; check "no JSON is written" $?
grep -q "dropping ives_control from a foreign writer: participant [0-9a-f:]* on host .* (pid [0-9]*)" \
    "$tmp/forge-u-$$.logs/plant.log"
check "the plant logs the foreign writer with its GUID, host and pid" $?
[ "$(grep -c "from a foreign writer" "$tmp/forge-u-$$.logs/plant.log")" = 1 ]; check "once" $?
line=$(grep -m 1 "^3 " "$tmp/forge-u-$$.txt")
[ -n "$line" ] && [ "$line" = "$(grep -m 1 "^3 " "$tmp/ref.txt")" ]
check "case 3 printed as the clean reference prints it: $(echo "$line" | cut -c1-60)" $?

# 2. NaN commands under a wrong hash, and a forged FAILED for the plant
attack forge-s-$$ --publish-control 0 --nan --hash 0123456789abcdef --forge-status plant:FAILED
rc=$?
[ $rc -eq 1 ]; check "ives-lab exits 1 after forged samples and status (exit $rc)" $?
grep -q "^NOT TRUSTED: " "$tmp/forge-s-$$.txt"; check "NOT TRUSTED, the tables printed" $?
grep -q "intruder: wrote [1-9]" "$tmp/forge-s-$$.intruder"
check "the intruder did write NaN commands: $(grep "wrote" "$tmp/forge-s-$$.intruder")" $?
grep -E "plant \(pid 4242\) (failed|was)|another scenario|not finite|NaN" "$tmp/forge-s-$$.err" "$tmp/forge-s-$$.logs/"*.log
[ $? -eq 1 ]; check "no real peer is blamed, and nothing stopped on the NaN or the hash (grep found nothing, and read every log)" $?
grep -q "ignoring a forged status (state [0-9]*) that claims to be the plant (pid 4242)" "$tmp/forge-s-$$.logs/controller.log"
check "the forged status is ignored and logged" $?
[ -z "$(lab_leftovers forge-s-$$)" ]; check "nothing left running" $?

# silent RUN_ID MODE: a lab run with the intruder's silent writer (MODE:
# --silent-control, --silent-status) there from before the start to the
# end; rc: the lab's exit status, ist: the intruder's
silent() {
    _id=$1
    # shellcheck disable=SC2086
    "$lab" run "$paper" $sets --insecure --run-id "$_id" --logs "$tmp/$_id.logs" --json "$tmp/$_id.json" \
        >"$tmp/$_id.txt" 2>"$tmp/$_id.err" &
    lab_pid=$!
    log_wait "$tmp/$_id.err" "on DDS domain" "$lab_pid"
    "$intruder" --domain "$(lab_domain "$tmp/$_id.err")" --partition "$_id" --run-id "$_id" --seconds 600 \
        "$2" >"$tmp/$_id.intruder" 2>&1 &
    ipid=$!
    wait $lab_pid
    rc=$?
    kill -TERM $ipid
    wait $ipid
    ist=$?
    cat "$tmp/$_id.intruder"
}

# 3. a silent ives_control writer
silent silent-$$ --silent-control
[ $ist -eq 0 ]; check "the silent writer was matched by the lab's readers (exit $ist)" $?
[ $rc -eq 1 ] && grep -q "^NOT TRUSTED: foreign writers were in the lab: [1-9][0-9]* met, 0 samples" "$tmp/$_id.txt"
check "ives-lab exits 1 (exit $rc), NOT TRUSTED: a foreign writer met, no sample from it" $?
[ ! -e "$tmp/$_id.json" ]; check "no JSON is written" $?
line=$(grep -m 1 "^3 " "$tmp/$_id.txt")
[ -n "$line" ] && [ "$line" = "$(grep -m 1 "^3 " "$tmp/ref.txt")" ]
check "case 3 printed as the clean reference prints it" $?
grep -E "lost the controller" "$tmp/$_id.err" "$tmp/$_id.txt" "$tmp/$_id.logs/"*.log
[ $? -eq 1 ]; check "the live controller is not taken for lost" $?
[ -z "$(lab_leftovers "$_id")" ]; check "nothing left running" $?

# 4. a silent ives_status writer: no status of it is ever taken, so only
# its matching can count it
silent silent-st-$$ --silent-status
[ $ist -eq 0 ]; check "the silent status writer was matched by the lab's readers (exit $ist)" $?
[ $rc -eq 1 ] && grep -q "^NOT TRUSTED: foreign writers were in the lab: [1-9][0-9]* met, 0 samples" "$tmp/$_id.txt"
check "ives-lab exits 1 (exit $rc), NOT TRUSTED: a foreign status writer met, no status from it" $?
[ ! -e "$tmp/$_id.json" ]; check "no JSON is written" $?
[ "$(grep -c "dropping ives_status from a foreign writer" "$tmp/$_id.logs/recorder.log")" = 1 ]
check "the recorder logs the writer once" $?
[ -z "$(lab_leftovers "$_id")" ]; check "nothing left running" $?
finish
