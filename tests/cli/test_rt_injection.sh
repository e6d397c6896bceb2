# Latency injection in real time: 15 ms on the control link (a run's tau,
# controller.tau_ms = 15, applied as injected latency) measures as 15 ms
# within 1 ms at p50 on the control topic, and the loop's tau_real grows by
# as much; an injected loss drops about its share of the samples; a bad
# jitter or an injection in lockstep is refused, naming the key.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

run_inj() {
    "$lab" run "$paper" $rt_sets $rt_case4 --set tables.table2_cases=4 --set controller.tau_ms=15 --run-id rt-inj-$$ \
        --json "$tmp/inj.json" >"$tmp/inj.txt" 2>"$tmp/inj.err"
    rc=$?
}
rt_try run_inj "$tmp/inj.txt"
check_run "a real-time run with 15 ms on the control link exits 0" $rc "$tmp/inj.err"
j="$tmp/inj.json"
p50=$(jq_num "$j" '.runs[0].realtime.topics.ives_control.latency_ms.p50')
within "$p50" 14 16; check "control latency p50 $p50 ms is 15 ms within 1 ms" $?
within "$(jq_num "$j" '.runs[0].realtime.injected_control_ms')" 15 15; check "the report names the 15 ms injected" $?
p99=$(jq_num "$j" '.runs[0].realtime.topics.ives_control.latency_ms.p99')
if timing_representative; then
    # the machine's own scheduling adds a tail (docs/performance.md: a p99
    # of 3 ms on SCHED_OTHER); a jitter of the injection would add more
    within "$(awk -v a="$p99" -v b="$p50" 'BEGIN { print a - b }')" 0 5
    check "with no jitter, its p99 ($p99 ms) is within 5 ms of its p50" $?
fi
dds=$(jq_num "$j" '.runs[0].realtime.topics.ives_control.dds_latency_ms.p50')
within "$dds" 0 5; check "its DDS part ($dds ms) is reported apart" $?
tau=$(jq_num "$j" '.runs[0].realtime.tau_ms.p50')
within "$tau" 15 25; check "tau_real p50 $tau ms includes the 15 ms" $?

run_loss() {
    "$lab" run "$paper" $rt_sets $rt_case4 --set tables.table2_cases=4 --set latency.control_loss_pct=20 \
        --run-id rt-loss-$$ --json "$tmp/loss.json" >"$tmp/loss.txt" 2>"$tmp/loss.err"
    rc=$?
}
rt_try run_loss "$tmp/loss.txt"
check_run "a real-time run with 20 % loss on the control link exits 0" $rc "$tmp/loss.err"
lost=$(jq_num "$tmp/loss.json" '.runs[0].realtime.topics.ives_control.injected_lost')
within "$lost" 100 300; check "about 20 % of about 1000 control samples dropped ($lost)" $?

out=$("$sim" "$paper" --set run.mode=realtime --set latency.srm_block_jitter=normal:-1 --print-scenario 2>&1)
[ $? -eq 1 ] && echo "$out" | grep -q "latency.srm_block_jitter" && echo "$out" | grep -q "normal:-1"
check "a bad jitter is refused, naming the key and the value" $?
out=$("$sim" "$paper" --set latency.plant_state_delay_ms=5 --print-scenario 2>&1)
[ $? -eq 1 ] && echo "$out" | grep -q "latency.plant_state_delay_ms.*needs run.mode = realtime"
check "injection in lockstep is refused" $?
"$sim" "$paper" --set run.mode=realtime --print-scenario | grep -q "^control_jitter = none"
check "--print-scenario lists the latency keys" $?
finish
