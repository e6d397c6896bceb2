#!/bin/sh
# A recorder killed in mid-run (SIGKILL, nothing flushed at exit) leaves in
# DIR/topics.incomplete/ CSVs of whole rows only: each file ends with a
# newline and every row has its header's number of columns
# (docs/reliability.md, "A killed recorder"). recorder_csv.c writes whole
# rows, but a SIGKILL can stop its last write(2) at a page's edge; the lab
# then cuts the file back to its last whole row. So that this path runs in
# every run, the recorder is first stopped (SIGSTOP) and the test leaves a
# cut row at the end of the road window's CSV, as that write would have.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

id=rkill-$$
"$lab" run "$paper" --set run.duration_s=20 --run-id $id --out "$tmp/rk" --insecure \
    >"$tmp/rk.txt" 2>"$tmp/rk.err" &
lab_pid=$!
inc="$tmp/rk/topics.incomplete"
# wait (up to 120 s) until the rows written exceed a few of the recorder's
# 64 KiB buffers, so that the files hold many rows when it is killed
for i in $(seq 1 1200); do
    bytes=$(cat "$inc"/*.csv 2>/dev/null | wc -c)
    [ "$bytes" -gt 600000 ] && break
    sleep 0.1
done
rec=$(log_pid "$tmp/rk/logs/recorder.log" recorder)
[ -n "$rec" ] && [ "$bytes" -gt 600000 ]
check_run "the recorder (pid $rec) has written $bytes bytes of rows" $? "$tmp/rk.err"
road_csv="$inc/ives_road_window.csv"
if [ -n "$rec" ]; then
    kill -STOP "$rec"
    printf '0,1.25,3' >>"$road_csv"
    kill -9 "$rec"
fi
wait "$lab_pid"
[ $? -eq 1 ]
check "the launcher exits 1" $?
grep -q "ives_road_window.csv: the recorder died in the middle of a row; its last 8 bytes" "$tmp/rk.err"
check_run "the lab cut the road window's CSV back to its last whole row, and says so" $? "$tmp/rk.err"

n=0
for f in "$inc"/*.csv; do
    [ -f "$f" ] || continue
    n=$((n + 1))
    name=${f##*/}
    [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" = '\n' ]
    check "$name ends with a newline ($(wc -l <"$f") lines)" $?
    awk -F, 'NR == 1 { n = NF } NF != n { bad++ } END { exit bad > 0 }' "$f"
    check "$name: every row has the header's column count" $?
done
[ $n -eq 5 ]
check "five topic CSVs in topics.incomplete/ ($n)" $?
rows=$(cat "$inc"/*.csv 2>/dev/null | wc -l)
[ "$rows" -gt 5000 ]
check "they hold rows beyond their headers ($rows lines)" $?
[ -z "$(lab_leftovers $id)" ]
check "nothing left running" $?
finish
