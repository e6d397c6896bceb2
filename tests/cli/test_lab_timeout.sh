# --timeout bounds a wait for a peer that is alive and silent, not the length
# of a run that is progressing. In lockstep the controller idles through the
# passive and DVAS runs (cases 1 and 2, 6 s each) waiting for the first
# controlled run, here with --timeout 3: the plant's samples of the earlier
# runs keep its wait alive, so the lab completes. (The controller's idle
# time is printed and must exceed the timeout, or the test proves nothing;
# the lab is --insecure, as the secure start can take more than 3 s in a
# sanitizer build, and the start is bounded by --timeout too.
# A peer that is gone or silent still ends a wait: tests/cli/test_lab_failures.sh.)
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

"$lab" run "$paper" --set run.duration_s=6.0 --set run.rms_start_s=1.0 --set run.rms_end_s=6.0 \
    --set tables.table2_cases=1,2,4 --set tables.table3_cases= --set tables.fig9_case=0 --timeout 3 --insecure \
    --run-id timeout-$$ --logs "$tmp/logs" --json "$tmp/t.json" >"$tmp/t.txt" 2>"$tmp/t.err"
check_run "a lockstep lab whose controller idles longer than --timeout exits 0" $? "$tmp/t.err"
[ "$(jq_num "$tmp/t.json" '.runs | length')" = 3 ]; check "three runs in the JSON" $?
# the recorder's "S s simulated in W s": the first two of three equal runs
idle=$(sed -n 's/.* \([0-9.]*\) s simulated in \([0-9.]*\) s .*/\2/p' "$tmp/logs/recorder.log" |
    awk '{ printf "%.2f", $1 * 2 / 3 }')
awk -v i="$idle" 'BEGIN { exit !(i > 3) }'
check "the controller idled about $idle s of wall time, more than --timeout 3" $?
finish
