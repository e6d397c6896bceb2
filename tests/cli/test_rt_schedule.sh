# The delay-scheduled controller (deploy/scenarios/scheduled.ini, case 5).
# In lockstep the scenario's tau drives it: at a design's delay it is that
# design, bit for bit, and between two designs it is neither. In real time
# it follows the delay it measures: with the control link's delay stepping
# from 0 to 30 ms mid-run, its scheduled delay goes from near 0 to about
# 30 ms, the loop stays bounded (RMS SMA under 1.5 times the passive DVAS's,
# peak suspension travel within z1_max) and the actuator saturates in less
# than 5 % of the run. Bounded, not better than passive: in lockstep the
# schedule at 30 ms is 13 % below the passive DVAS over this window, and in
# real time each command refused as stale puts u = 0 for a step; trusted
# runs gave 0.86-0.94 times the passive DVAS's RMS SMA here and 1.02 in a
# clean-clone CI run, while a loop that has lost its stability (the paper's
# K_t at 30 ms, docs/results.md Tables 2 and 3: 5.78 against 1.09 m/s^2)
# gives 5.3 times, saturated.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
sched="$IVES_SOURCE_DIR/deploy/scenarios/scheduled.ini"
direct="$IVES_SOURCE_DIR/deploy/scenarios/direct.ini"
one_s="--set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 --set tables.table2_cases=2"

# shellcheck disable=SC2086
"$sim" "$sched" $one_s --set tables.table3_cases=5 --set tables.table3_tau_ms=15,20,30 --json "$tmp/s.json" \
    >/dev/null 2>"$tmp/s.err"
check "the scheduled controller runs in lockstep" $?
# shellcheck disable=SC2086
"$sim" "$direct" $one_s --set tables.table3_cases=4,5 --set tables.table3_tau_ms=15,20,30 --json "$tmp/d.json" \
    >/dev/null 2>"$tmp/d.err"
check "the direct designs run in lockstep" $?
sma() { jq_num "$1" ".runs[] | select(.case == $2 and .tau_ms == $3) | .rms.sma"; }
[ "$(sma "$tmp/s.json" 5 15)" = "$(sma "$tmp/d.json" 4 15)" ] && [ -n "$(sma "$tmp/s.json" 5 15)" ]
check "at 15 ms it is direct-tau15, bit for bit ($(sma "$tmp/s.json" 5 15))" $?
[ "$(sma "$tmp/s.json" 5 30)" = "$(sma "$tmp/d.json" 5 30)" ]
check "at 30 ms it is direct-tau30, bit for bit ($(sma "$tmp/s.json" 5 30))" $?
s20=$(sma "$tmp/s.json" 5 20)
[ "$s20" != "$(sma "$tmp/d.json" 4 20)" ] && [ "$s20" != "$(sma "$tmp/d.json" 5 20)" ]
check "at 20 ms it is neither design ($s20 against $(sma "$tmp/d.json" 4 20) and $(sma "$tmp/d.json" 5 20))" $?

# real time: 0 ms, then 30 ms on the control link from 0.8 s of a 2 s run
run_step() {
    "$lab" run "$sched" $rt_security $rt_physics_verdict --set run.mode=realtime --set run.duration_s=2.0 \
        --set run.rms_start_s=0.5 --set run.rms_end_s=2.0 --set tables.table2_cases=2,5 --set tables.table3_cases= \
        --set latency.control_step_ms=30 --set latency.control_step_at_s=0.8 --run-id rt-sched-$$ \
        --json "$tmp/rt.json" >"$tmp/rt.txt" 2>"$tmp/rt.err"
    rc=$?
}
rt_try run_step "$tmp/rt.txt"
check_run "a real-time run with a 0 to 30 ms step on the control link exits 0" $rc "$tmp/rt.err"
j="$tmp/rt.json"
run5=".runs[] | select(.case == 5)"
p50=$(jq_num "$j" "$run5 | .realtime.tau_sched_ms.p50")
min=$(jq_num "$j" "$run5 | .realtime.tau_sched_ms.min")
tau=$(jq_num "$j" "$run5 | .realtime.tau_ms.p50")
echo "     scheduled delay: min $min ms, p50 $p50 ms; tau_real p50 $tau ms"
# a sanitizer build's overload adds some milliseconds of its own to what it measures
pre=5 post=36
timing_representative || { pre=15 post=45; }
within "$min" 0 $pre; check "before the step it schedules for the small delay it measures (min $min ms, up to $pre)" $?
within "$p50" 25 $post; check "after the step, 60 % of the run, it schedules for about 30 ms (p50 $p50 ms, 25 to $post)" $?
sma5=$(jq_num "$j" "$run5 | .rms.sma")
sma2=$(jq_num "$j" '.runs[] | select(.case == 2) | .rms.sma')
# (in a sanitizer build, where the lab's verdict is lifted and most
# commands come past their bound and are not applied, u = 0 for those
# steps, the RMS is printed, not judged: it is not the loop's)
if timing_representative; then
    awk -v a="$sma5" -v b="$sma2" 'BEGIN { exit !(a > 0 && a < 1.5 * b) }'
    check "the loop stays bounded: RMS SMA $sma5 m/s^2, under 1.5 times the passive DVAS's $sma2" $?
else
    echo "     RMS SMA $sma5 m/s^2 against the passive DVAS's $sma2, $(jq_num "$j" "$run5 | .realtime.commands_stale")" \
        "commands refused as stale (not judged in a sanitizer build)"
fi
rs=$(jq_num "$j" "$run5 | .peak.rs")
awk -v r="$rs" 'BEGIN { exit !(r > 0 && r <= 0.08) }'; check "peak suspension travel $rs m within z1_max" $?
sat=$(jq_num "$j" "$run5 | .saturated")
if timing_representative; then
    within "$sat" 0 0.05; check "the actuator saturates in $sat of the run, under 5 %" $?
else
    echo "     saturated share $sat (not judged in a sanitizer build)"
fi
finish
