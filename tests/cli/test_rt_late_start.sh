# A process started 2 s after the others joins the common start: the others
# wait at the handshake, the plant then chooses the start instant and every
# process runs from it. The run completes and its results are right (RMS SMA
# of case 2, which the late srm drives, within 5 % of the lockstep
# reference).
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

sets="--set run.mode=realtime --set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 \
--set tables.table2_cases=2 --set tables.table3_cases= --set tables.fig9_case=0"
"$sim" "$paper" $(echo "$sets" | sed 's/run.mode=realtime/run.mode=lockstep/') --json "$tmp/ls.json" >/dev/null 2>&1
check "the lockstep reference" $?
sets="$sets --set realtime.sched_fifo=10 $rt_verdict"
n=0
late_start() {
    n=$((n + 1))
    id=rt-late-$$-$n
    lab_services="road tire controller plant" lab_start 227 $id "$paper" $sets
    "$IVES_BIN/ives-recorder" "$paper" $sets --domain 227 --run-id $id --json "$tmp/rt.json" >"$tmp/$id.recorder.log" 2>&1 &
    lab_pid_recorder=$!
    sleep 2
    "$IVES_BIN/ives-srm" "$paper" $sets --domain 227 --run-id $id >"$tmp/$id.srm.log" 2>&1 &
    srm_pid=$!
    st=0
    for s in road tire controller plant recorder; do
        eval "wait \$lab_pid_$s" || { echo "  ives-$s exited $?"; st=1; }
    done
    wait $srm_pid || { echo "  ives-srm exited $?"; st=1; }
    cp "$tmp/$id.recorder.log" "$tmp/recorder.log"
}
rt_try late_start "$tmp/recorder.log"
check "every process, the late srm too, exits 0" $st
grep -q "^ives-srm: all 6 services ready" "$tmp/$id.srm.log"; check "the late srm joined the start" $?
grep -q "done;" "$tmp/$id.plant.log"; check "the plant finished the run" $?
a=$(jq_num "$tmp/ls.json" '.runs[0].rms.sma'); b=$(jq_num "$tmp/rt.json" '.runs[0].rms.sma')
awk -v a="$a" -v b="$b" 'BEGIN { d = (b - a) / a; if (d < 0) d = -d; exit !(d <= 0.05) }'
check "the run is right: RMS SMA $b within 5 % of lockstep $a" $?
finish
