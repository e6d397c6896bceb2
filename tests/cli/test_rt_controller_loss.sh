# Controller loss -> passive, in real time (docs/architecture.md, "Real
# time": losing the controller). Three 3-s runs, case 4 (the robust direct
# design for 15 ms), then case 2 (the passive DVAS, the same seed: the same
# road), then case 3; the test kills the controller (SIGKILL, found by its
# run id) at t = 1 s of the first. It times the kill on the wall clock: the
# plant logs "run 0 (case 4) started" at the run's common start, the test
# polls its log every 10 ms and kills 1 s later. Checks: the lab completes
# (exit 0) and its output's first line names the outage; run 1 has one
# outage that starts at about 1 s and lasts to the end; the plant held its
# last command for no more than 3 controller periods, then u = 0 (the
# run's time series, u_n, and the plant states' wall stamps in the topic
# CSVs); from 0.5 s into the outage (the body mode's decay after the step
# in force) the RMS SMA of case 4 is case 2's within 10 %; case 2 runs
# without the controller, and case 3 is passive from its start to its end.
# In lockstep, killing the controller stays a failure. In a sanitizer build
# the timing-dependent figures are printed, not judged, and the hold gets a
# generous margin.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

n=0
kill_run() {
    n=$((n + 1))
    id=rt-closs-$$-$n
    rm -rf "$tmp/out" "$tmp/rt.json"
    "$lab" run "$paper" $rt_scenario $rt_security $rt_physics_verdict $rt_case4 --set run.duration_s=3 --set tables.table2_cases=4,2,3 --run-id $id \
        --json "$tmp/rt.json" --out "$tmp/out" >"$tmp/rt.txt" 2>"$tmp/rt.err" &
    lab_pid=$!
    # the controller by its run id, first: nothing stands between the start and the kill but the sleep
    for i in $(seq 1 1200); do
        ctl=$(pgrep -f -- "ives-controller .*--run-id $id( |\$)" | head -n 1)
        [ -n "$ctl" ] || ! kill -0 "$lab_pid" 2>/dev/null && break
        sleep 0.1
    done
    log_wait "$tmp/out/logs/plant.log" "^ives-plant: run 0 \(case 4\) started" "$lab_pid" && [ -n "$ctl" ]
    found=$?
    sleep 1
    kill -9 "$ctl"
    wait "$lab_pid"
    rc=$?
}
rt_try kill_run "$tmp/rt.txt"
check "run 1 started, the controller found by its run id (pid $ctl)" $found
check_run "the lab completes, exit 0, though the controller was killed at t = 1 s" $rc "$tmp/rt.err"
grep -q "ives-controller (pid $ctl) was killed by signal 9; in real time the lab goes on" "$tmp/rt.err"
check "the launcher says the controller was killed and the lab went on" $?
head -n 1 "$tmp/rt.txt" | grep -q "^CONTROLLER OUTAGE, run 1 (case 4, "
check "the output's first line names run 1's outage" $?

j="$tmp/rt.json"
out="$tmp/out"
col() {  # the awk rule that names the columns of a CSV header: c[name] = column
    echo 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }'
}
[ "$(jq_num "$j" '.runs | length')" = 3 ]; check "three runs in the JSON" $?
start=$(jq_num "$j" '.runs[0].realtime.outages.windows[-1].start_s')
last_cmd_t=$(awk -F, "$(col)"' $c["run_index"] == 0 { t = $c["t_s"] } END { print t }' "$out/topics/ives_control.csv")
echo "  the controller's last command is stamped $last_cmd_t s; the outage starts at $start s" \
    "($(jq_num "$j" '.runs[0].realtime.outages.count') outages in run 1, $(jq_num "$j" \
    '.runs[0].realtime.outages.passive_s') s passive)"
[ "$(jq_num "$j" '.runs[0].realtime.outages.windows[-1].end_s')" = null ] &&
    [ "$(jq_num "$j" '[.runs[0].realtime.outages.windows[] | select(.end_s == null)] | length')" = 1 ] &&
    [ "$(jq_num "$j" '.runs[0].realtime.outages.controller_lost')" = true ]
check "run 1: one outage runs to the end, the controller lost" $?
awk -v a="$(jq_num "$j" '.runs[0].realtime.outages.passive_s')" -v s="$start" 'BEGIN { exit !(a >= 3 - s - 1e-6) }'
check "run 1: passive at least from the outage's start to the end" $?
if timing_representative; then
    within "$start" 0.9 1.3; check "the outage starts at about 1 s ($start s)" $?
fi

# u = 0 from the outage's start at the latest (the records' u_n): a command
# past its bound (2 controller periods from the state it was computed from)
# is refused before the silence of 3 periods makes an outage, so u = 0 may
# begin up to 3 periods before it. The last
# command applied is the u_n of the last record before it: the plant took
# it fresh at the first step of the last stretch with that force, and by
# the rule it may hold it for 3 controller periods from its hand-over and
# not a step more, or 2 plant periods more when the plant was late itself. On the wall clock (the plant states' wall stamps: when
# the plant began each step and chose its command) the last step with it
# began within 3 periods of the first, to within the few us between a
# state's stamp and the plant's reading of its inputs (a generous margin in
# a sanitizer build). The recorder's own last command may be a later one
# the plant never got (the controller died sending it), or miss the
# plant's: the plant's records decide.
# the last stretch of records with the last nonzero force: the start of its first step, its end, the force
last=$(awk -F, "$(col)"' $c["u_n"] != 0 { if ($c["u_n"] != u) first = prev; u = $c["u_n"]; t = $c["t_s"] }
    { prev = $c["t_s"] } END { printf "%.6f %.6f %s\n", first, t, u }' "$out/case4_tau0ms_uemfon.csv")
t_first=${last%% *}
u_last=${last##* }
t_switch=${last#* }
t_switch=${t_switch%% *}
awk -v a="$t_switch" -v b="$start" 'BEGIN { exit !(a != "" && a - b < 1e-9 && b - a < 0.003 + 1e-9) }'
check "the time series: u = 0 from at most 3 ms before the outage's start ($start s) to the end ($t_switch s)" $?
# wall_of T: the wall stamp of run 1's plant state stamped T s, in ms
wall_of() {
    awk -F, -v t="$1" "$(col)"' $c["run_index"] == 0 && $c["t_s"] - t < 1e-9 && t - $c["t_s"] < 1e-9 { w = $c["wall_ns"] }
        END { if (w != "") printf "%.6f\n", w * 1e-6 }' "$out/topics/ives_plant_state.csv"
}
w_first=$(wall_of "$t_first")
w_held=$(wall_of "$(awk -v t="$t_switch" 'BEGIN { printf "%.6f", t - 0.001 }')")
w_zero=$(wall_of "$t_switch")
held=$(awk -v a="$w_held" -v b="$w_first" 'BEGIN { if (a != "" && b != "") printf "%.3f", a - b }')
zero=$(awk -v a="$w_zero" -v b="$w_first" 'BEGIN { if (a != "" && b != "") printf "%.3f", a - b }')
echo "  the last command applied, u = $u_last N, from the step at $t_first s: its last step began $held ms" \
    "later (wall clock), the first at u = 0 $zero ms later; 3 controller periods are 3 ms"
# 1 ms for the step's granularity, and 2 more for the grace a late plant
# gives (services/plant/plant_service.c, plant_watch_commands)
margin=3
timing_representative || margin=20
within "$held" 0 "$(awk -v m=$margin 'BEGIN { print 3 + m }')"
check "the last command applied was held for at most 3 controller periods (+$margin ms): $held ms" $?

# the RMS SMA over the outage: case 4 passive against case 2. Losing the
# command is a step in the force on the body, whose passive mode decays in
# 2 m_s / c_s = 0.37 s: over the whole outage the RMS depends on the force
# at the kill; from 0.5 s into it the passive runs must agree.
rms_after() {
    awk -F, -v lo="$2" 'NR > 1 && $1 > lo + 1e-9 { s += $2 * $2; n++ } END { if (n) printf "%.5f", sqrt(s / n) }' "$1"
}
settled=$(awk -v s="$start" 'BEGIN { printf "%.6f", s + 0.5 }')
for lo in "$start" "$settled"; do
    r4=$(rms_after "$out/case4_tau0ms_uemfon.csv" "$lo")
    r2=$(rms_after "$out/case2_tau0ms_uemfon.csv" "$lo")
    d=$(awk -v a="$r4" -v b="$r2" 'BEGIN { if (b > 0) printf "%.2f", 100 * (a - b) / b }')
    echo "  RMS SMA over $lo-3 s: case 4 passive $r4, case 2 $r2 m/s^2 ($d %)"
done
if timing_representative; then
    within "$d" -10 10; check "over the settled outage, case 4's RMS SMA is case 2's within 10 % ($d %)" $?
fi

# the later runs: case 2 needs no controller; case 3 is passive throughout
[ "$(jq_num "$j" '.runs[1].case')" = 2 ] && [ "$(jq_num "$j" '.runs[1].realtime.outages.count')" = 0 ] &&
    within "$(jq_num "$j" '.runs[1].rms.sma')" 0.01 100
check "run 2 (case 2) runs without the controller" $?
[ "$(jq_num "$j" '.runs[2].case')" = 3 ] && [ "$(jq_num "$j" '.runs[2].realtime.outages.count')" = 1 ] &&
    [ "$(jq_num "$j" '.runs[2].realtime.outages.windows[0].start_s')" = 0 ] &&
    [ "$(jq_num "$j" '.runs[2].realtime.outages.windows[0].end_s')" = null ] &&
    [ "$(jq_num "$j" '.runs[2].commands.applied')" = 0 ]
check "run 3 (case 3) is one outage from its start to its end, no command applied" $?
grep -q "^Real time, run 3: .*PASSIVE (u = 0) for 3.000 s in 1 outage: 0.000 s to the end (the controller was lost)" \
    "$tmp/rt.txt"
check "run 3's real-time line says it ran passive, the controller lost" $?
[ -z "$(lab_leftovers $id)" ]; check "nothing left running" $?

# lockstep: losing the controller stays a failure
id=ls-closs-$$
"$lab" run "$paper" --set run.duration_s=5 --set tables.table2_cases=4 --set tables.table3_cases= \
    --set tables.fig9_case=0 --run-id $id --logs "$tmp/ls" >/dev/null 2>"$tmp/ls.err" &
lab_pid=$!
log_wait "$tmp/ls/plant.log" "ready; running" "$lab_pid"
ctl=$(log_pid "$tmp/ls/controller.log" controller)
sleep 0.5
kill -9 "$ctl"
wait "$lab_pid"
rc=$?
[ $rc -eq 1 ] && grep -q "ives-controller (pid $ctl) was killed by signal 9; stopping the others" "$tmp/ls.err" &&
    [ -z "$(lab_leftovers $id)" ]
check "lockstep: a killed controller fails the lab (exit $rc), named, nothing left" $?
finish
