# ives-lab run --external: a service left to the user's program. The lab
# starts the others, prints what that program needs and writes it into
# LOGS/external.env; here the program is this project's own ives-controller,
# started by hand from that file, under DDS Security with the controller's
# identity. The results JSON equals ives-sim's byte for byte, the printed
# scenario hash is the one the lab's processes run with, and the recorder
# reads the external's topic itself (an external program writes no copy).
# The template controller of docs/protocol.md (docs/examples/
# external_controller.c, Cyclone DDS, the IDL and the run list alone) gives
# the same JSON, secure.
# An external that never comes fails the lab within --timeout, naming it;
# one killed in the middle of a lockstep run fails it, named as the cause;
# a recorder or a composed service cannot be external.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
sets="--set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 --set tables.table2_cases=3,4 \
--set tables.table3_cases=4 --set tables.table3_tau_ms=15 --set tables.fig9_case=0"

# shellcheck disable=SC2086
"$sim" "$paper" $sets --json "$tmp/sim.json" >/dev/null 2>&1
check "the ives-sim reference" $?

# external_controller LOGS OUT: starts ives-controller as the lab's
# external.env in LOGS says, in the background (its output in OUT); pid in ctl
external_controller() {
    log_wait "$1/external.env" "^IVES_LAB_RUN_ID=" "$labpid" || return 1
    (
        . "$1/external.env"
        export CYCLONEDDS_URI IVES_DDS_MAX_PARTICIPANT_INDEX
        [ -n "${IVES_PKI:-}" ] && export IVES_PKI IVES_DDS_SECURITY_LIBS IVES_IDENTITY=controller
        # shellcheck disable=SC2086
        exec "$IVES_BIN/ives-controller" "$paper" $sets --domain "$IVES_LAB_DOMAIN" --run-id "$IVES_LAB_RUN_ID" \
            --external "$IVES_LAB_EXTERNAL"
    ) >"$2" 2>&1 &
    ctl=$!
}

# 1. secure, the controller external
# shellcheck disable=SC2086
"$lab" run "$paper" $sets --external controller --run-id ext-$$ --logs "$tmp/ext" --json "$tmp/ext.json" \
    >"$tmp/ext.txt" 2>"$tmp/ext.err" &
labpid=$!
external_controller "$tmp/ext" "$tmp/ext.ctl"
check "ives-lab wrote external.env" $?
wait "$ctl"
check "the external controller ended its runs (exit $?)" $?
wait "$labpid"
check_run "ives-lab run --external controller exits 0" $? "$tmp/ext.err"
cmp "$tmp/sim.json" "$tmp/ext.json"
check "the JSON equals ives-sim's" $?
grep -q "^ives-lab: external controller: the lab waits for it .*DDS Security as the identity ives-controller" "$tmp/ext.err"
check "it printed what the external needs, its identity too" $?
hash=$(sed -n "s/^IVES_LAB_SCENARIO_HASH='\(.*\)'$/\1/p" "$tmp/ext/external.env")
[ -n "$hash" ] && grep -q "^ives-plant: .* scenario_hash $hash: " "$tmp/ext/plant.log"
check "the printed scenario hash ($hash) is the plant's" $?
grep -q "^ives-recorder: .* reads .*ives_control[,;]" "$tmp/ext/recorder.log" &&
    grep -q "^ives-recorder: .* reads .*ives_plant_state_batch" "$tmp/ext/recorder.log"
check "the recorder reads ives_control itself, the lab's own topics as their copies" $?
[ -z "$(lab_leftovers ext-$$)" ]
check "nothing left running" $?

# 1b. the template of docs/protocol.md, docs/examples/external_controller.c:
# written from the protocol alone, on Cyclone DDS, fed the run list of
# ives-sim --print-runs json, secure as the controller
# shellcheck disable=SC2086
"$sim" "$paper" $sets --print-runs json >"$tmp/runs.json"
check "ives-sim --print-runs json" $?
# shellcheck disable=SC2086
"$lab" run "$paper" $sets --external controller --run-id example-$$ --logs "$tmp/example" \
    --json "$tmp/example.json" >"$tmp/example.txt" 2>"$tmp/example.err" &
labpid=$!
log_wait "$tmp/example/external.env" "^IVES_LAB_RUN_ID=" "$labpid"
# (its environment as a user takes it: ives-lab env SERVICE --lab LOGS)
(
    eval "$("$lab" env controller --lab "$tmp/example")" || exit 99
    [ "$IVES_IDENTITY" = controller ] && [ -n "$IVES_PKI" ] || exit 98
    exec "$IVES_BIN/ives-example-controller" "$tmp/runs.json" "$IVES_LAB_DOMAIN" "$IVES_LAB_RUN_ID"
) >"$tmp/example.ctl" 2>&1
check "the example controller ended (exit $?): $(tail -n 1 "$tmp/example.ctl")" $?
wait "$labpid"
check_run "ives-lab run --external controller, the example, exits 0" $? "$tmp/example.err"
cmp "$tmp/sim.json" "$tmp/example.json"
check "the example's JSON equals ives-sim's (with the delayed run of tau = 15 ms)" $?

# 2. an external that never comes
t0=$(date +%s)
# shellcheck disable=SC2086
"$lab" run "$paper" $sets --insecure --external controller --timeout 5 --run-id absent-$$ --logs "$tmp/absent" \
    >"$tmp/absent.txt" 2>"$tmp/absent.err"
rc=$?
t1=$(date +%s)
[ $rc -eq 1 ] && [ $((t1 - t0)) -lt 60 ] && grep -q "^ives-lab: the external controller never joined the lab" "$tmp/absent.err"
check "an absent external: exit 1 (exit $rc) after $((t1 - t0)) s, the controller named as never joined" $?

# 3. an external killed in the middle of a lockstep run
# shellcheck disable=SC2086
"$lab" run "$paper" $sets --insecure --external controller --timeout 20 --run-id killed-$$ --logs "$tmp/killed" \
    >"$tmp/killed.txt" 2>"$tmp/killed.err" &
labpid=$!
external_controller "$tmp/killed" "$tmp/killed.ctl"
log_wait "$tmp/killed.ctl" "ready; running" "$ctl"
sleep 0.5
kill -9 "$ctl"
wait "$labpid"
rc=$?
[ $rc -eq 1 ] && grep -q "the external controller (the user's program, not started by ives-lab)" "$tmp/killed.err"
check "an external killed: exit 1 (exit $rc), the external controller named" $?
[ -z "$(lab_leftovers killed-$$)" ]
check "nothing left running" $?

# 4. what cannot be external; env --lab without a running lab
"$lab" env controller --lab "$tmp/no-such-lab" >/dev/null 2>"$tmp/noenv.err"
rc=$?
[ $rc -eq 1 ] && grep -q "no $tmp/no-such-lab/external.env" "$tmp/noenv.err"
check "ives-lab env controller --lab without a lab there: exit 1 (exit $rc)" $?
"$lab" run "$paper" --insecure --external recorder >/dev/null 2>"$tmp/bad1.err"
rc=$?
[ $rc -eq 2 ] && grep -q "the recorder is the lab's witness" "$tmp/bad1.err"
check "--external recorder: exit 2 (exit $rc)" $?
"$lab" run "$paper" --insecure --external controller --compose controller,plant >/dev/null 2>"$tmp/bad2.err"
rc=$?
[ $rc -eq 2 ] && grep -q "is also in --compose" "$tmp/bad2.err"
check "--external controller --compose controller,plant: exit 2 (exit $rc)" $?
"$IVES_BIN/ives-controller" "$paper" --external controller,controller >/dev/null 2>"$tmp/bad3.err"
rc=$?
[ $rc -eq 2 ] && grep -q "expected distinct services" "$tmp/bad3.err"
check "a service's --external controller,controller: exit 2 (exit $rc)" $?
finish
