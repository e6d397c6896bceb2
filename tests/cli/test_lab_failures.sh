# Failures: a service killed in the middle of a run makes the launcher name
# it, show its log and exit 1 with nothing left running; without the
# launcher, the others notice through liveliness and stop with a message in
# bounded time; SIGTERM stops a service cleanly (exit 0) and the others stop;
# Ctrl-C (SIGINT) on the launcher stops every process.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

long="--set run.duration_s=20"

# 1. Kill the tire under the launcher.
"$lab" run "$paper" $long --run-id kill-a --out "$tmp/kill" >"$tmp/kill.txt" 2>"$tmp/kill.err" &
lab_pid=$!
tire=""
for i in $(seq 1 100); do
    tire=$(sed -n 's/^ives-tire: .* pid \([0-9]*\):.*/\1/p' "$tmp/kill/logs/tire.log" 2>/dev/null)
    [ -n "$tire" ] && grep -q . "$tmp/kill/logs/plant.log" 2>/dev/null && break
    sleep 0.1
done
sleep 1
kill -9 "$tire"
wait "$lab_pid"
[ $? -eq 1 ]
check "launcher exits 1 when a service is killed" $?
grep -q "ives-tire (pid $tire) was killed by signal 9" "$tmp/kill.err"
check "launcher names the killed service" $?
grep -q "last lines of .*tire.log" "$tmp/kill.err" && grep -q "  | ives-tire: run kill-a" "$tmp/kill.err"
check "launcher shows its last log lines" $?
[ ! -s "$tmp/kill.txt" ]
check "no results table from a failed run" $?
[ -z "$(lab_leftovers kill-a)" ]
check "nothing left running" $?

# 2. Without the launcher: kill -9 the srm; the others stop by themselves.
d=$((220 + $$ % 10))
lab_start $d live-b "$paper" $long
sleep 3
kill -9 "$lab_pid_srm"
start=$(date +%s)
ok=0
for s in road tire controller plant recorder; do
    eval "p=\$lab_pid_$s"
    wait "$p" && ok=1
done
took=$(( $(date +%s) - start ))
check "every other service exits non-zero" $ok
[ "$took" -le 15 ]
check "they stop within 15 s (took $took s)" $?
grep -q "lost the srm: its ives_srm_block writer is gone" "$tmp/live-b.plant.log"
check "the plant says it lost the srm" $?
grep -q "stopping: .*srm" "$tmp/live-b.road.log"
check "the road says why it stops" $?
[ -z "$(lab_leftovers live-b)" ]
check "nothing left running" $?

# 3. SIGTERM to one service: it exits 0, the others stop with a message.
lab_start $d term-c "$paper" $long
sleep 3
kill -TERM "$lab_pid_controller"
wait "$lab_pid_controller"
check "SIGTERM: the controller exits 0" $?
grep -q "ives-controller: stopped by a signal" "$tmp/term-c.controller.log"
check "SIGTERM: the controller logs it" $?
ok=0
for s in road srm tire plant recorder; do
    eval "p=\$lab_pid_$s"
    wait "$p" && ok=1
done
check "SIGTERM: the others exit non-zero" $ok
grep -q "stopping: the controller (pid $lab_pid_controller) was stopped by a signal" "$tmp/term-c.plant.log"
check "SIGTERM: the plant says why" $?

# 4. SIGINT to the launcher, as Ctrl-C. (A background job starts with SIGINT
# ignored, which a shell cannot undo: env restores the default.)
env --default-signal=INT "$lab" run "$paper" $long --run-id int-d >"$tmp/int.txt" 2>"$tmp/int.err" &
lab_pid=$!
for i in $(seq 1 100); do
    grep -q "on DDS domain" "$tmp/int.err" && break
    sleep 0.1
done
sleep 2
kill -INT "$lab_pid"
wait "$lab_pid"
[ $? -eq 130 ]
check "Ctrl-C: the launcher exits 130" $?
[ -z "$(lab_leftovers int-d)" ]
check "Ctrl-C: nothing left running" $?
finish
