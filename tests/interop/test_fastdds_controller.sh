# The cross-vendor test of docs/protocol.md: an --insecure lockstep lab
# whose controller is tests/interop/fastdds_controller.cpp on eProsima Fast
# DDS (ives-lab run --external controller), fed the run list of ives-sim
# --print-runs json. The results JSON equals ives-sim's byte for byte, the
# delayed run of tau = 15 ms included. Insecure: the DDS Security handshake
# between Fast DDS 2.9 and Cyclone DDS 0.10 is not known to work
# (docs/protocol.md, "Security"). Without Fast DDS the test says so and is
# skipped (77).
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
if [ "${IVES_FASTDDS:-0}" != 1 ] || [ ! -x "$IVES_BIN/ives-fastdds-controller" ]; then
    echo "skipped: Fast DDS is not installed (libfastrtps-dev and fastddsgen: deploy/setup.sh installs them), so ives-fastdds-controller was not built"
    exit 77
fi
sets="--set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 --set tables.table2_cases=1,3,4 \
--set tables.table3_cases=4 --set tables.table3_tau_ms=15 --set tables.fig9_case=0"
# shellcheck disable=SC2086
"$sim" "$paper" $sets --json "$tmp/sim.json" >/dev/null 2>&1
check "the ives-sim reference" $?
# shellcheck disable=SC2086
"$sim" "$paper" $sets --print-runs json >"$tmp/runs.json"
check "ives-sim --print-runs json" $?
# shellcheck disable=SC2086
"$lab" run "$paper" $sets --insecure --external controller --run-id fastdds-$$ --logs "$tmp/logs" \
    --json "$tmp/lab.json" >"$tmp/lab.txt" 2>"$tmp/lab.err" &
labpid=$!
log_wait "$tmp/logs/external.env" "^IVES_LAB_RUN_ID=" "$labpid"
check "ives-lab wrote external.env" $?
# (the sanitizer build: Fast DDS 2.9's own RTPSReader destructor frees with
# a mismatched size, a new-delete-type-mismatch inside libfastrtps.so.2.9
# when the participant is deleted, not in this project's code)
(
    . "$tmp/logs/external.env"
    ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}new_delete_type_mismatch=0 \
        exec "$IVES_BIN/ives-fastdds-controller" "$tmp/runs.json" "$IVES_LAB_DOMAIN" "$IVES_LAB_RUN_ID"
) >"$tmp/ctl.log" 2>&1
check "the Fast DDS controller ended (exit $?): $(tail -n 1 "$tmp/ctl.log")" $?
wait "$labpid"
check_run "ives-lab run --insecure --external controller exits 0" $? "$tmp/lab.err"
cmp "$tmp/sim.json" "$tmp/lab.json"
check "the JSON equals ives-sim's (with the delayed run of tau = 15 ms)" $?
grep -q "peers pinned: .*controller pid [0-9]* on unknown" "$tmp/logs/plant.log"
check "the plant pinned the controller, a participant without Cyclone's __Pid (host unknown)" $?
[ -z "$(lab_leftovers fastdds-$$)" ]
check "nothing left running" $?
finish
