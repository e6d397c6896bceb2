# ives-lab run --observers N: the start waits for N participants outside the
# lab that read the data topics, so that an observer misses nothing. An
# observer (ives-intruder --listen, readers of ives_plant_state and
# ives_control) started 2 s after the lab's processes receives every sample
# of every run (the counts ives-sim --print-runs gives), and the recorder
# names it after its counts. With no observer the start fails at --timeout,
# saying what it waited for; a bad N is refused.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
intruder="$IVES_BIN/ives-intruder"
sets="--set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 --set tables.table2_cases=3,4 \
--set tables.table3_cases= --set tables.fig9_case=0"

# shellcheck disable=SC2086
"$sim" "$paper" $sets --print-runs json >"$tmp/runs.json"
check "ives-sim --print-runs json" $?
want=$(python3 -c "import json, sys; r = json.load(open(sys.argv[1]))['runs']
print(sum(x['topics']['ives_plant_state']['samples'] for x in r), sum(x['topics']['ives_control']['samples'] for x in r))" \
    "$tmp/runs.json")

# 1. one observer, started late
# shellcheck disable=SC2086
"$lab" run "$paper" $sets --insecure --observers 1 --run-id obs-$$ --logs "$tmp/obs" >"$tmp/obs.txt" 2>"$tmp/obs.err" &
labpid=$!
log_wait "$tmp/obs/external.env" "^IVES_LAB_RUN_ID=" "$labpid"
check "ives-lab wrote the observers' environment" $?
sleep 2
(
    . "$tmp/obs/external.env"
    export CYCLONEDDS_URI IVES_DDS_MAX_PARTICIPANT_INDEX
    exec "$intruder" --domain "$IVES_LAB_DOMAIN" --partition "$IVES_LAB_RUN_ID" --run-id "$IVES_LAB_RUN_ID" --listen \
        --seconds 120
) >"$tmp/obs.intruder" 2>&1 &
obs=$!
wait "$labpid"
check_run "ives-lab run --observers 1 exits 0" $? "$tmp/obs.err"
# the lab has ended: the observer has all it will get
sleep 0.5
kill -INT "$obs"
wait "$obs"
got=$(sed -n 's/.* received plant_state \([0-9]*\), control \([0-9]*\),.*/\1 \2/p' "$tmp/obs.intruder")
[ -n "$want" ] && [ "$got" = "$want" ]
check "the observer started 2 s late received every plant state and command: $got of $want" $?
grep -q "^Observers (readers outside the lab that the start waited for, --observers 1): 1: participant [0-9a-f:]* on host .* (pid [0-9]*): ives_plant_state ives_control$" \
    "$tmp/obs.txt"
check "the recorder names it, with its topics" $?

# 2. nobody comes
# shellcheck disable=SC2086
"$lab" run "$paper" $sets --insecure --observers 1 --timeout 5 --run-id none-$$ --logs "$tmp/none" \
    >"$tmp/none.txt" 2>"$tmp/none.err"
rc=$?
[ $rc -eq 1 ] && grep -q "still waiting for observers 0 of 1 (--observers)" "$tmp/none.err"
check "no observer: exit 1 (exit $rc), waiting for observers 0 of 1" $?
[ -z "$(lab_leftovers none-$$)" ]
check "nothing left running" $?

# 3. a bad N
"$lab" run "$paper" --insecure --observers 17 >/dev/null 2>"$tmp/bad.err"
rc=$?
[ $rc -eq 2 ] && grep -q "expected an integer from 0 to 16" "$tmp/bad.err"
check "--observers 17: exit 2 (exit $rc)" $?
finish
