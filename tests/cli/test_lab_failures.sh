# Failures: a service killed in the middle of a run makes the launcher name
# it, show its log and exit 1 with nothing left running; without the
# launcher, the others notice through liveliness and stop with a message in
# bounded time, each exiting 10 + the service it owes its failure to (the
# contract of docs/architecture.md, "How a service ends"); SIGTERM stops a
# service cleanly (exit 3) and the others stop, blaming it (13 for the
# controller); SIGTERM to every process stops each with exit 3; a pause of 3 s (SIGSTOP)
# is survived; Ctrl-C (SIGINT) and SIGTERM on the launcher stop every process.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

long="--set run.duration_s=20"
id=$$

# 1. Kill the tire under the launcher.
"$lab" run "$paper" $long --run-id kill-$id --out "$tmp/kill" >"$tmp/kill.txt" 2>"$tmp/kill.err" &
lab_pid=$!
log_wait "$tmp/kill/logs/tire.log" "ready; running"
tire=$(log_pid "$tmp/kill/logs/tire.log" tire)
sleep 1
kill -9 "$tire"
wait "$lab_pid"
[ $? -eq 1 ]
check "launcher exits 1 when a service is killed" $?
grep -q "ives-tire (pid $tire) was killed by signal 9" "$tmp/kill.err"
check "launcher names the killed service" $?
grep -q "last lines of .*tire.log" "$tmp/kill.err" && grep -q "  | ives-tire: run kill-$id" "$tmp/kill.err"
check "launcher shows its last log lines" $?
[ ! -s "$tmp/kill.txt" ]
check "no results table from a failed run" $?
[ -z "$(lab_leftovers kill-$id)" ]
check "nothing left running" $?

# 1b. SIGTERM to the srm under the launcher: the others end first, but the
# launcher names the srm, the cause.
"$lab" run "$paper" $long --run-id blame-$id --logs "$tmp/blame" >/dev/null 2>"$tmp/blame.err" &
lab_pid=$!
log_wait "$tmp/blame/plant.log" "ready; running"
srm=$(log_pid "$tmp/blame/srm.log" srm)
kill -TERM "$srm"
wait "$lab_pid"
[ $? -eq 1 ]
check "a stopped srm: the launcher exits 1" $?
grep -q "ives-srm (pid $srm) was stopped by a signal before the run ended" "$tmp/blame.err"
check "a stopped srm: the launcher names the srm" $?
[ -z "$(lab_leftovers blame-$id)" ]
check "a stopped srm: nothing left running" $?

# 2. Without the launcher: kill -9 the srm; the others stop by themselves.
d=$((220 + $$ % 10))
lab_start $d live-$id "$paper" $long
lab_wait_running live-$id $lab_services
check "hand-started lab is running" $?
kill -9 "$lab_pid_srm"
start=$(date +%s)
ok=0
statuses=""
for s in road tire controller plant recorder; do
    eval "p=\$lab_pid_$s"
    wait "$p"
    st=$?
    statuses="$statuses $s:$st"
    [ $st -eq 0 ] && ok=1
done
took=$(( $(date +%s) - start ))
# the plant and the tire read the srm: they blame it (10 + 1); the others
# blame it or the first that stopped because of it, named in its status
case "$statuses" in *" plant:11"*) st_ok=0 ;; *) st_ok=1 ;; esac
check "the plant exits 11, failed because of the srm ($statuses)" $st_ok
check "every other service exits non-zero" $ok
[ "$took" -le 20 ]
check "they stop within 20 s (took $took s)" $?
grep -q "lost the srm: its ives_srm_block writer" "$tmp/live-$id.plant.log"
check "the plant says it lost the srm" $?
grep -q "stopping: .*srm" "$tmp/live-$id.road.log"
check "the road says why it stops" $?
[ -z "$(lab_leftovers live-$id)" ]
check "nothing left running" $?

# 3. SIGTERM to one service: it exits 0, the others stop with a message.
lab_start $d term-$id "$paper" $long
lab_wait_running term-$id $lab_services
kill -TERM "$lab_pid_controller"
wait "$lab_pid_controller"
st=$?
[ $st -eq 3 ]; check "SIGTERM: the controller exits 3, stopped (exit $st)" $?
grep -q "ives-controller: stopped by a signal" "$tmp/term-$id.controller.log"
check "SIGTERM: the controller logs it" $?
ok=0
for s in road srm tire plant recorder; do
    eval "p=\$lab_pid_$s"
    wait "$p"
    st=$?
    # 13: failed because of the controller (the chain passes its name on)
    [ $st -eq 13 ] || { ok=1; echo "     ives-$s exited $st"; }
done
check "SIGTERM: the others exit 13, failed because of the controller" $ok
grep -q "stopping: the controller (pid $lab_pid_controller) was stopped by a signal" "$tmp/term-$id.plant.log"
check "SIGTERM: the plant says why" $?

# 4. SIGTERM to every process at once (as a Ctrl-C to the group): all exit 0.
lab_start $d all-$id "$paper" $long
lab_wait_running all-$id $lab_services
pids=""
for s in $lab_services; do
    eval "pids=\"\$pids \$lab_pid_$s\""
done
kill -TERM $pids
ok=0
for p in $pids; do wait "$p"; st=$?; [ $st -eq 3 ] || ok=1; done
check "SIGTERM to all: every process exits 3, stopped" $ok
n=$(cat "$tmp"/all-$id.*.log | grep -c ": stopped by a signal")
[ "$n" -eq 6 ]
check "SIGTERM to all: every process logs that it was stopped ($n of 6)" $?

# 5. A pause of 3 s (SIGSTOP, SIGCONT) of the recorder is survived.
short="--set run.duration_s=0.5 --set run.rms_start_s=0.1 --set run.rms_end_s=0.5 \
--set tables.table3_cases= --set tables.fig9_case=0"
lab_start $d pause-$id "$paper" $short
lab_wait_running pause-$id $lab_services
kill -STOP "$lab_pid_recorder"
sleep 3
kill -CONT "$lab_pid_recorder"
ok=0
for s in $lab_services; do
    eval "p=\$lab_pid_$s"
    wait "$p" || ok=1
done
check "a 3 s pause of the recorder: every process exits 0" $ok

# 6. SIGINT (Ctrl-C) and SIGTERM to the launcher. (A background job starts
# with SIGINT ignored, which a shell cannot undo: env restores the default.)
for sig in INT TERM; do
    env --default-signal=INT "$lab" run "$paper" $long --run-id sig$sig-$id --logs "$tmp/sig$sig" \
        >"$tmp/sig.txt" 2>"$tmp/sig.err" &
    lab_pid=$!
    log_wait "$tmp/sig$sig/plant.log" "ready; running"
    kill -$sig "$lab_pid"
    wait "$lab_pid"
    st=$?
    want=130
    [ $sig = TERM ] && want=143
    [ $st -eq $want ]
    check "SIG$sig: the launcher exits $want (got $st)" $?
    [ -z "$(lab_leftovers sig$sig-$id)" ]
    check "SIG$sig: nothing left running" $?
done
finish
