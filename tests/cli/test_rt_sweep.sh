# The latency sweep on a small grid (2 delays, 1 repeat, 1 s runs): it runs,
# prints a row per point, and writes its JSON and its PNG.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

"$lab" sweep "$paper" $rt_security $rt_verdict --delays 0,15 --repeat 1 --cases 4 --set run.duration_s=1.0 --set run.rms_start_s=0.3 \
    --set run.rms_end_s=1.0 --json "$tmp/sweep.json" --out "$tmp/sweep" >"$tmp/sweep.txt" 2>"$tmp/sweep.err"
st=$?
# the sweep reruns a repeat the lab did not trust for its timing, up to 3
# runs (deploy/ives-lab): after a third, this machine could not keep real
# time, and the test is skipped, as lib.sh's rt_try does
if [ $st -ne 0 ] && grep -q "^ives-lab sweep: repeat [0-9]* failed in 3 runs, the last NOT TRUSTED" "$tmp/sweep.err"; then
    echo "SKIPPED: the machine could not keep real time in 3 runs ($(grep -m 1 'failed in 3 runs' "$tmp/sweep.err" | head -c 300))"
    exit 77
fi
check_run "ives-lab sweep exits 0" $st "$tmp/sweep.err"
[ "$(jq_num "$tmp/sweep.json" '.sweep.points | length')" = 2 ]; check "two points in the JSON" $?
within "$(jq_num "$tmp/sweep.json" '.sweep.points[1].tau_real_ms.p50')" 15 25
check "the 15 ms point measured tau_real above 15 ms" $?
within "$(jq_num "$tmp/sweep.json" '.sweep.points[0].rms.sma.mean')" 0.01 100; check "a mean RMS SMA per point" $?
[ -s "$tmp/sweep/sweep.png" ]; check "sweep.png written" $?
[ "$(grep -c '^4 ' "$tmp/sweep.txt")" = 2 ]; check "a printed row per point" $?
"$lab" sweep "$paper" --delays 1,x >/dev/null 2>&1
[ $? -eq 2 ]; check "a bad --delays is refused with exit 2" $?
finish
