# A real-time lab with an external controller (ives-lab run --external
# controller; docs/protocol.md, "Real time"): this project's own
# ives-controller, started by hand under `ives-lab env controller --lab
# LOGS`, takes its part in the start barrier, the clock check and the run
# statistics. The lab trusts the run (its own verdict first: rt_try), the
# controller was not lost, its statistics are in the run's account, tau_real
# was measured on most steps, and the recorder read ives_control itself.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

# the scenario options of rt_sets, without the launcher's own (--insecure)
ctl_sets="$rt_scenario $rt_verdict --set realtime.sched_fifo=10 $rt_case4 --set run.duration_s=2 --set tables.table2_cases=4"
run_external() {
    rm -rf "$tmp/ext"
    # shellcheck disable=SC2086
    "$lab" run "$paper" $rt_sets $rt_case4 --set run.duration_s=2 --set tables.table2_cases=4 --external controller \
        --run-id rt-ext-$$ --logs "$tmp/ext" --json "$tmp/ext.json" >"$tmp/ext.txt" 2>"$tmp/ext.err" &
    _labpid=$!
    if log_wait "$tmp/ext/external.env" "^IVES_LAB_RUN_ID=" "$_labpid"; then
        (
            eval "$("$lab" env controller --lab "$tmp/ext")" || exit 99
            # shellcheck disable=SC2086
            exec "$IVES_BIN/ives-controller" "$paper" $ctl_sets --domain "$IVES_LAB_DOMAIN" \
                --run-id "$IVES_LAB_RUN_ID" --external "$IVES_LAB_EXTERNAL"
        ) >"$tmp/ext.ctl" 2>&1
        ctl_rc=$?
    else
        ctl_rc=98
    fi
    wait "$_labpid"
    rc=$?
}
rt_try run_external "$tmp/ext.txt"
check_run "a real-time run of case 4 with the controller external exits 0" $rc "$tmp/ext.err"
[ "$ctl_rc" -eq 0 ]; check "the external controller ended its run (exit $ctl_rc): $(tail -n 1 "$tmp/ext.ctl")" $?
j="$tmp/ext.json"
[ "$(jq_num "$j" '.runs | length')" = 1 ]; check "one run in the JSON" $?
[ "$(jq -r '.runs[0].realtime.outages.controller_lost' "$j" 2>/dev/null)" = false ]
check "the controller was not lost" $?
within "$(jq_num "$j" '.runs[0].realtime.services.controller.periods')" 1 100000
check "the controller's run statistics are in the run's account" $?
lo=1000
timing_representative || lo=1
within "$(jq_num "$j" '.runs[0].realtime.tau_ms.count')" $lo 2000; check "tau_real measured on most steps" $?
grep -q "^ives-recorder: .* reads .*ives_control[,;]" "$tmp/ext/recorder.log"
check "the recorder read ives_control itself" $?
[ -z "$(lab_leftovers rt-ext-$$)" ]; check "nothing left running" $?
finish
