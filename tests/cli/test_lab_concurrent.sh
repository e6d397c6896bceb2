# Two lab runs at once, with different road seeds: each gets its own DDS
# domain from the launcher and its own results, equal to ives-sim's for its
# seed, and the two differ.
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
finish
