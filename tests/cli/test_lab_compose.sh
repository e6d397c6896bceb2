# Composition (ives-lab --compose, ives-container; docs/architecture.md,
# "Components and deployments"): the physics in one process, or all six,
# give ives-sim's JSON and tables byte for byte; the launcher says which
# processes it runs; a failure in or beside a container is named by the exit
# statuses, with nothing left running; a bad --compose or --components is
# refused. Under DDS Security the composition's identity is added to the
# PKI on first use and the JSON is the same; a PKI without its CA key is
# refused, naming the command that adds it.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

"$sim" "$paper" $short_sets --json "$tmp/sim.json" >"$tmp/sim.txt" 2>&1
check "ives-sim reference run" $?

# srm,tire,plant under DDS Security (a PKI of its own, with its CA key, to
# which the composition's identity is added), all --insecure
IVES_BIN="$IVES_BIN" "$IVES_SOURCE_DIR/deploy/ives-pki" "$tmp/pki" 2>/dev/null
check "a PKI for the secure composition" $?
for c in srm,tire,plant all; do
    sec="--pki $tmp/pki"
    [ $c = all ] && sec=--insecure
    "$lab" run "$paper" $short_sets $sec --compose $c --run-id compose-$$ --json "$tmp/$c.json" \
        >"$tmp/$c.txt" 2>"$tmp/$c.err"
    check_run "--compose $c: exit 0" $? "$tmp/$c.err"
    cmp "$tmp/sim.json" "$tmp/$c.json"; check "--compose $c: JSON == ives-sim JSON" $?
    sed -n '/^Topics at the recorder/q;p' "$tmp/$c.txt" | diff - "$tmp/sim.txt" >/dev/null
    check "--compose $c: tables == ives-sim tables" $?
    awk -F'|' '/^ives_/ { if ($3 + 0 != 0 || $4 + 0 != 0 || $2 + 0 == 0) bad = 1 } END { exit bad }' "$tmp/$c.txt"
    check "--compose $c: every topic received, none lost or late" $?
    [ -z "$(lab_leftovers compose-$$)" ]; check "--compose $c: nothing left running" $?
done
grep -q "adding compose-srm-tire-plant" "$tmp/srm,tire,plant.err" &&
    grep -q "CN=ives-compose-srm-tire-plant" "$tmp/pki/compose-srm-tire-plant.permissions.xml" &&
    grep -q "publish ives_srm_block" "$tmp/pki/compose-srm-tire-plant.topics" &&
    grep -q "publish ives_plant_state" "$tmp/pki/compose-srm-tire-plant.topics" &&
    ! grep -q "publish ives_road_window" "$tmp/pki/compose-srm-tire-plant.topics"
check "secure: the composition's identity added to the PKI, with its services' topics only" $?
grep -q "DDS Security (PKI " "$tmp/srm,tire,plant.err"; check "secure: the composed run ran under DDS Security" $?
grep -q " 4 processes (ives-container: srm,tire,plant)" "$tmp/srm,tire,plant.err"
check "the launcher says it runs 4 processes, the container's components named" $?
grep -q " 1 processes (ives-container: road,srm,tire,controller,plant,recorder)" "$tmp/all.err"
check "--compose all: one process" $?

# Every shipped scenario, 0.5-s runs, all six composed: ives-sim's JSON,
# byte for byte (in a sanitizer build, two of them: the time)
n=0
for f in "$IVES_SOURCE_DIR"/deploy/scenarios/*.ini; do
    n=$((n + 1))
    timing_representative || [ $n -le 2 ] || break
    b=$(basename "$f" .ini)
    half="--set run.duration_s=0.5 --set run.rms_start_s=0.1 --set run.rms_end_s=0.5"
    "$sim" "$f" $half --json "$tmp/sim-$b.json" >/dev/null 2>"$tmp/sim-$b.err"
    "$lab" run "$f" $half --insecure --compose all --json "$tmp/all-$b.json" >/dev/null 2>"$tmp/all-$b.err"
    check_run "$b.ini, --compose all: exit 0" $? "$tmp/all-$b.err"
    cmp -s "$tmp/sim-$b.json" "$tmp/all-$b.json"; check "$b.ini, --compose all: JSON == ives-sim JSON" $?
done

# A service beside the container killed: named by the launcher (the
# container's components blame it by their exit statuses, not their logs).
long="--set run.duration_s=20"
"$lab" run "$paper" $long --insecure --compose srm,tire,plant --run-id ckill-$$ --logs "$tmp/ckill" \
    >"$tmp/ckill.txt" 2>"$tmp/ckill.err" &
lab_pid=$!
log_wait "$tmp/ckill/plant.log" "ready; running" $lab_pid
road=$(log_pid "$tmp/ckill/road.log" road)
kill -9 "$road"
wait $lab_pid
st=$?
[ $st -eq 1 ] && grep -q "ives-road (pid $road) was killed by signal 9" "$tmp/ckill.err"
check "the road killed beside the container: exit 1, the road named (exit $st)" $?
[ -z "$(lab_leftovers ckill-$$)" ]; check "the road killed: nothing left running" $?

# The container stopped (SIGTERM): the launcher names it, stopped.
"$lab" run "$paper" $long --insecure --compose srm,tire,plant --run-id cterm-$$ --logs "$tmp/cterm" \
    >"$tmp/cterm.txt" 2>"$tmp/cterm.err" &
lab_pid=$!
log_wait "$tmp/cterm/plant.log" "ready; running" $lab_pid
cpid=$(log_pid "$tmp/cterm/plant.log" plant)
kill -TERM "$cpid"
wait $lab_pid
st=$?
# (a component of it, blamed first by a peer's exit status, or the container)
[ $st -eq 1 ] && grep -q -E "ives-(srm|tire|plant) \(in ives-container, pid $cpid\) was stopped by a signal before the run ended|ives-container \(pid $cpid: srm,tire,plant\) was stopped by a signal" "$tmp/cterm.err"
check "the container stopped: exit 1, a component of it named as stopped (exit $st): $(grep -m 1 'was stopped' "$tmp/cterm.err")" $?
n=$(grep -l "stopped by a signal" "$tmp/cterm/srm.log" "$tmp/cterm/tire.log" "$tmp/cterm/plant.log" | wc -l)
[ "$n" -eq 3 ]; check "each of its components logs that it was stopped ($n of 3)" $?
[ -z "$(lab_leftovers cterm-$$)" ]; check "the container stopped: nothing left running" $?

# a PKI whose CA key is kept elsewhere cannot get the composition's identity
mkdir -p "$tmp/nokey" && chmod 700 "$tmp/nokey" && cp -p "$tmp/pki"/* "$tmp/nokey/" && rm -f "$tmp/nokey/ca.key"
"$lab" run "$paper" $short_sets --pki "$tmp/nokey" --compose tire,plant >"$tmp/sec.out" 2>"$tmp/sec.err"; st=$?
[ $st -eq 1 ] && grep -q "no identity for the composition tire,plant .*deploy/ives-pki $tmp/nokey --add-composition tire,plant" "$tmp/sec.err" &&
    [ ! -s "$tmp/sec.out" ] && [ ! -e "$tmp/nokey/compose-tire-plant.pem" ]
check "--compose with a PKI without its CA key: exit 1, naming the command" $?
"$lab" run "$paper" --insecure --compose srm,wheel >/dev/null 2>"$tmp/bad.err"; st=$?
[ $st -eq 2 ] && grep -q 'no service "wheel"' "$tmp/bad.err"
check "--compose srm,wheel: exit 2, the name refused" $?
"$lab" run "$paper" --insecure --compose srm,srm >/dev/null 2>"$tmp/bad.err"; st=$?
[ $st -eq 2 ] && grep -q '"srm" twice' "$tmp/bad.err"
check "--compose srm,srm: exit 2" $?
# a component that fails before it joins DDS (the recorder, its --json in
# a folder that does not exist) stops its siblings at once, not after
# --timeout, and the container's status names it (15: the recorder)
d=$((120 + $$ % 20))
t0=$(date +%s)
timeout 60 "$IVES_BIN/ives-container" --components all "$paper" --domain $d --run-id early-$$ --timeout 40 \
    --json "$tmp/no/such/folder/r.json" >/dev/null 2>"$tmp/early.err"; st=$?
took=$(( $(date +%s) - t0 ))
[ $st -eq 15 ] && [ $took -lt 30 ] && [ "$(grep -c "stopping: the recorder, in this process, failed" "$tmp/early.err")" -eq 5 ]
check "a component failing at its start: the container exits 15 (the recorder) in $took s, its 5 siblings stopped because of it (exit $st)" $?
"$IVES_BIN/ives-container" --components wheel "$paper" >/dev/null 2>"$tmp/bad.err"; st=$?
[ $st -eq 2 ] && grep -q 'no component "wheel"' "$tmp/bad.err"
check "ives-container --components wheel: exit 2" $?
"$IVES_BIN/ives-container" "$paper" >/dev/null 2>"$tmp/bad.err"; st=$?
[ $st -eq 2 ] && grep -q -- "--components is required" "$tmp/bad.err"
check "ives-container without --components: exit 2" $?
finish
