# Two lab runs at once, with different road seeds: each gets its own DDS
# domain from the launcher and its own results, equal to ives-sim's for its
# seed, and the two differ. A domain that is taken, by another run however
# it is written, or by another program's sockets, is refused ("in use").
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

short="--set run.duration_s=0.6 --set run.rms_start_s=0.2 --set run.rms_end_s=0.6 \
--set tables.table3_cases= --set tables.fig9_case=0"
for seed in 3 4; do
    "$lab" run "$paper" $short --set road.seed=$seed --run-id "conc-$seed-$$" --json "$tmp/lab$seed.json" \
        >"$tmp/lab$seed.txt" 2>"$tmp/lab$seed.err" &
    eval "pid$seed=$!"
done
wait "$pid3"
check "run with seed 3 exits 0" $?
wait "$pid4"
check "run with seed 4 exits 0" $?
d3=$(lab_domain "$tmp/lab3.err")
d4=$(lab_domain "$tmp/lab4.err")
[ -n "$d3" ] && [ -n "$d4" ] && [ "$d3" != "$d4" ]
check "the two runs got different domains ($d3, $d4)" $?
for seed in 3 4; do
    "$sim" "$paper" $short --set road.seed=$seed --json "$tmp/sim$seed.json" >/dev/null 2>&1
    cmp "$tmp/sim$seed.json" "$tmp/lab$seed.json"
    check "seed $seed: lab JSON == ives-sim JSON" $?
done
! cmp -s "$tmp/lab3.json" "$tmp/lab4.json"
check "the two seeds give different results" $?

# An explicit domain is a number: --domain 0$d is domain $d, which a run
# holds, so it is refused at once ("in use"), and nothing starts. (Domains
# below 102, whose ports lie below the kernel's ephemeral range, and above
# those the launcher picks for itself.)
d=$((60 + $$ % 40))
"$lab" run "$paper" $short --domain "$d" --run-id hold-$$ >/dev/null 2>"$tmp/hold.err" &
hold=$!
lab_wait_started "$tmp/hold.err" "$hold"
check "a run holds domain $d" $?
check_refused "--domain 0$d beside the run on $d is refused" "DDS domain $d is in use" \
    "$lab" run "$paper" $short --domain "0$d" --run-id again-$$ --logs "$tmp/again-logs"
[ ! -e "$tmp/again-logs" ] && [ -z "$(lab_leftovers again-$$)" ]
check "the refused run started nothing" $?
wait "$hold"
check_run "the run on $d exits 0" $? "$tmp/hold.err"

# A domain whose ports another program binds (here a DDS participant of
# ives-intruder, not a lab run: it takes no lock) is refused as well.
d=$((60 + ($$ + 20) % 40))
"$IVES_BIN/ives-intruder" --domain "$d" --partition busy-$$ --run-id busy-$$ --seconds 60 --listen \
    >"$tmp/busy.intruder" 2>&1 &
busy=$!
udp_wait_bound $((7400 + 250 * d + 10)) && udp_wait_bound $((7400 + 250 * d + 11))
check "ives-intruder holds domain $d's first participant ports" $?
check_refused "--domain $d, whose ports are bound, is refused" "DDS domain $d is in use on this host" \
    "$lab" run "$paper" $short --domain "$d" --run-id busy-lab-$$ --logs "$tmp/busy-logs"
[ ! -e "$tmp/busy-logs" ] && [ -z "$(lab_leftovers busy-lab-$$)" ]
check "the refused run started nothing" $?
kill -TERM "$busy"
wait "$busy"
finish
