# Lockstep over DDS reproduces ives-sim: the launcher's results JSON equals
# ives-sim's byte for byte (so every RMS to far better than 1e-9) for cases
# 1-4, case 4 at tau = 15 ms and case 1 without the UEMF; a service that
# starts 3 s late delays the run but changes nothing; the recorder sees no
# lost or late sample, and sees every sample whatever the size of the
# batches of its copies (recorder.batch_steps).
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

"$sim" "$paper" $short_sets --json "$tmp/sim.json" >"$tmp/sim.txt" 2>&1
check "ives-sim reference run" $?
grep -q '"tau_ms":	15' "$tmp/sim.json" && grep -q '"uemf":	false' "$tmp/sim.json"
check "the reference has case 4 at 15 ms and a UEMF-off run" $?

"$lab" run "$paper" $short_sets --run-id lockstep-$$ --json "$tmp/lab.json" --out "$tmp/out" \
    >"$tmp/lab.txt" 2>"$tmp/lab.err"
check_run "ives-lab run exits 0" $? "$tmp/lab.err"
cmp "$tmp/sim.json" "$tmp/lab.json"
check "lab JSON == ives-sim JSON" $?
# the same tables, then the recorder's topic counts
sed -n '/^Topics at the recorder/q;p' "$tmp/lab.txt" | diff - "$tmp/sim.txt" >/dev/null
check "lab tables == ives-sim tables" $?
awk -F'|' '/^ives_/ { if ($3 + 0 != 0 || $4 + 0 != 0 || $2 + 0 == 0) bad = 1 } END { exit bad }' "$tmp/lab.txt"
check "every topic received, none lost or late" $?
for t in plant_state road_window srm_block tire_block control; do
    [ "$(wc -l <"$tmp/out/topics/ives_$t.csv")" -gt 100 ]
    check "topic CSV ives_$t.csv written" $?
done
# ives-sim --print-runs: the samples it says each run has of each topic are
# the ones the recorder received (the plant state's and the control's topic
# CSVs have a row per sample, by run_index)
# shellcheck disable=SC2086
"$sim" "$paper" $short_sets --print-runs json >"$tmp/runs.json"
check "ives-sim --print-runs json" $?
python3 - "$tmp/runs.json" "$tmp/out/topics" <<'PYEOF' >"$tmp/runs.check"
import csv, json, sys
runs = json.load(open(sys.argv[1]))
bad = []
for t in ("ives_plant_state", "ives_control"):
    seen = {}
    with open(sys.argv[2] + "/" + t + ".csv") as f:
        for row in csv.DictReader(f):
            seen[int(row["run_index"])] = seen.get(int(row["run_index"]), 0) + 1
    for r in runs["runs"]:
        want, got = r["topics"][t]["samples"], seen.get(r["run_index"], 0)
        if want != got:
            bad.append("%s run %d: %d listed, %d received" % (t, r["run_index"], want, got))
print(len(runs["runs"]), "runs;", "; ".join(bad) if bad else "every count as listed")
sys.exit(1 if bad or len(runs["runs"]) < 2 else 0)
PYEOF
check "the samples per run of --print-runs are those the lab sent: $(cat "$tmp/runs.check")" $?
[ -z "$(lab_leftovers lockstep-$$)" ]
check "no process left after the run" $?

# The recorder's copies in batches of 7 base steps, which divide no run (a
# run has 1 + a multiple of 10 samples of each topic) and give the road's
# 10-step windows batches of one: the last, partial batch of every run is
# written at its end, and the recorder receives every sample, as with the
# default batches.
# shellcheck disable=SC2086
"$sim" "$paper" $short_sets --set recorder.batch_steps=7 --json "$tmp/sim7.json" >/dev/null 2>&1
check "ives-sim reference run, recorder.batch_steps = 7" $?
# shellcheck disable=SC2086
"$lab" run "$paper" $short_sets --set recorder.batch_steps=7 --run-id batch7-$$ --json "$tmp/lab7.json" \
    >"$tmp/lab7.txt" 2>"$tmp/lab7.err"
check_run "ives-lab run exits 0, recorder.batch_steps = 7" $? "$tmp/lab7.err"
cmp "$tmp/sim7.json" "$tmp/lab7.json"
check "batches of 7: lab JSON == ives-sim JSON" $?
counts() { awk -F'|' '/^ives_/ { print $1, $2 + 0, $3 + 0, $4 + 0 }' "$1"; }
[ -n "$(counts "$tmp/lab.txt")" ] && [ "$(counts "$tmp/lab.txt")" = "$(counts "$tmp/lab7.txt")" ]
check "batches of 7: every topic's received, lost and late counts as with the default batches" $?

# Late start: the srm comes up 3 s after the others.
d=$((200 + $$ % 20))
pids=""
for s in road tire controller plant recorder; do
    extra=""
    [ $s = recorder ] && extra="--json $tmp/late.json"
    "$IVES_BIN/ives-$s" "$paper" $short_sets --domain $d --run-id late-$$ $extra >"$tmp/late.$s.log" 2>&1 &
    pids="$pids $!"
done
sleep 3
"$IVES_BIN/ives-srm" "$paper" $short_sets --domain $d --run-id late-$$ >"$tmp/late.srm.log" 2>&1 &
pids="$pids $!"
ok=0
for p in $pids; do wait "$p" || ok=1; done
check "late start: every service exits 0" $ok
cmp "$tmp/sim.json" "$tmp/late.json"
check "late start: the same JSON as ives-sim" $?
finish
