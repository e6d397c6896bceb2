# A bad scenario is refused by every service, by the recorder, by ives-sim
# and by the launcher with the same message (file, line, key, reason) and a
# non-zero exit, before any DDS entity exists. And processes started by hand
# with different scenarios refuse to run together.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

printf '[run]\nduration_s = 3\n[plant]\nk_s = -5\n' >"$tmp/neg.ini"
printf '[run]\nduration_s = 3\nmode = warp\n' >"$tmp/mode.ini"
printf '[run]\nspeed_mps = inf\n' >"$tmp/inf.ini"

# refused NAME FILE [ARGS]: every executable prints one identical message
refused() {
    name=$1; file=$2; shift 2
    ref=""
    ok=0
    for exe in sim road srm tire controller plant recorder; do
        # (a timeout, so that a service that would wait for its peers ends)
        lab_opts="--domain 231 --run-id bad --timeout 10"
        [ $exe = sim ] && lab_opts=""
        out=$("$IVES_BIN/ives-$exe" "$file" "$@" $lab_opts 2>&1 >/dev/null)
        st=$?
        [ $st -eq 1 ] || { echo "  ives-$exe exited $st"; ok=1; }
        msg=${out#ives-$exe: }
        [ "$msg" != "$out" ] || { echo "  ives-$exe: no 'ives-$exe: ' prefix: $out"; ok=1; }
        [ -n "$ref" ] || ref=$msg
        [ "$msg" = "$ref" ] || { echo "  ives-$exe: '$msg' != '$ref'"; ok=1; }
    done
    lab_out=$("$lab" run "$file" "$@" 2>&1 >/dev/null)
    [ $? -eq 1 ] && [ "$lab_out" = "ives-lab: the scenario is refused: $ref" ] ||
        { echo "  ives-lab: $lab_out"; ok=1; }
    echo "  message: $ref"
    check "$name: refused everywhere with one message" $ok
}

refused "negative stiffness" "$tmp/neg.ini"
msg=$("$IVES_BIN/ives-plant" "$tmp/neg.ini" 2>&1)
case $msg in *"neg.ini:4"*"plant.k_s"*) r=0 ;; *) r=1 ;; esac
check "the message names file, line and key ($msg)" $r
refused "unknown run.mode" "$tmp/mode.ini"
refused "infinite speed" "$tmp/inf.ini"
refused "NaN override" "$paper" --set plant.c_s=nan
refused "unknown key" "$paper" --set run.not_a_key=1
# checks of what the scenario asks for and names, which ives-sim
# --print-scenario (the launcher's check) once skipped: a delay schedule that
# no case that runs uses; a gains file that is not JSON, which every service
# refuses, not the controller alone
sched="$IVES_SOURCE_DIR/deploy/scenarios/scheduled.ini"
refused "a schedule no case uses" "$sched" --set tables.table2_cases=3,4 --set tables.table3_cases=3,4
printf '{"name": "x", "K": [1, 2\n' >"$tmp/bad-gains.json"
refused "a gains file that is not JSON" "$paper" --set "case3.gains=$tmp/bad-gains.json"

# The launcher refuses them before it starts anything: no log, no process.
# So too what a service checks only as a run begins (the models' own
# parameters: a chopping band wider than the current limit).
# expect_nothing_started NAME WANT ARGS...: ives-lab run ARGS is refused with
# WANT, and neither its --logs folder nor a process of its run id appeared
expect_nothing_started() {
    _n=$1; _want=$2; shift 2
    check_refused "ives-lab: $_n" "$_want" "$lab" run "$@" --run-id "pre-$$" --logs "$tmp/pre-logs"
    [ ! -e "$tmp/pre-logs" ] && [ -z "$(lab_leftovers "pre-$$")" ]
    check "ives-lab: $_n: nothing started" $?
}
expect_nothing_started "a schedule no case uses" "key 'controller.schedule': no ass_dvas case that runs" \
    "$sched" --set tables.table2_cases=3,4 --set tables.table3_cases=3,4
expect_nothing_started "a chopping band wider than the current limit" "srm.i_band_a = 50 A: wider than srm.i_max_a" \
    "$paper" --set srm.i_band_a=50 --set srm.i_max_a=40

# Bad launcher options are refused before anything starts.
for opt in "--run-id a/b" "--run-id $(printf 'x%.0s' $(seq 1 48))" "--timeout 0" "--timeout abc" "--domain 233" "--domain +5"; do
    "$lab" run "$paper" $opt >/dev/null 2>"$tmp/opt.err"
    st=$?
    [ $st -eq 2 ] && grep -q "^ives-lab: ${opt%% *} " "$tmp/opt.err" && ! grep -q "DDS domain" "$tmp/opt.err"
    check "ives-lab $opt: usage error, nothing started (exit $st)" $?
done

# One service with another road seed: every process stops at the start.
sets="--set run.duration_s=0.2 --set run.rms_start_s=0.1 --set run.rms_end_s=0.2"
pids=""
for s in $lab_services; do
    extra=""
    [ $s = tire ] && extra="--set road.seed=9"
    "$IVES_BIN/ives-$s" "$paper" $sets $extra --domain 232 --run-id mixed-$$ --timeout 30 \
        >"$tmp/mixed.$s.log" 2>&1 &
    pids="$pids $!"
done
ok=0
for p in $pids; do wait "$p" && ok=1; done
check "mixed scenarios: every process exits non-zero" $ok
grep -q "the tire (pid [1-9][0-9]*) runs another scenario (hash [0-9a-f]*[1-9a-f][0-9a-f]*," "$tmp/mixed.plant.log"
check "mixed scenarios: the plant names the tire" $?
finish
