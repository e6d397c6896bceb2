# A real-time run of case 4 (2 s, the direct design for 15 ms) completes through the launcher, and reports
# for every topic its rate and latency (p50, p90, p99, max, from the wall
# stamps), the services' pacing, and the distribution of tau_real; --out
# holds the tau_real histogram and the topic CSVs carry the wall stamps.
# Bounds are wide: the machine may be loaded; the figures are measured, not
# expected.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

run_case4() {
    "$lab" run "$paper" $rt_sets $rt_case4 --set run.duration_s=2 --set tables.table2_cases=4 --run-id rt-run-$$ \
        --json "$tmp/rt.json" --out "$tmp/out" >"$tmp/rt.txt" 2>"$tmp/rt.err"
    rc=$?
}
rt_try run_case4 "$tmp/rt.txt"
check_run "a 2-s real-time run of case 4 exits 0" $rc "$tmp/rt.err"
j="$tmp/rt.json"
[ "$(jq_num "$j" '.runs | length')" = 1 ]; check "one run in the JSON" $?
for t in ives_plant_state ives_road_window ives_srm_block ives_tire_block ives_control; do
    ok=0
    for k in p50 p90 p99 max; do
        within "$(jq_num "$j" ".runs[0].realtime.topics.$t.latency_ms.$k")" 0.000001 1000 || ok=1
    done
    for k in lost stale deadline_misses rate_hz; do
        [ "$(jq_num "$j" ".runs[0].realtime.topics.$t.$k")" != null ] || ok=1
    done
    check "$t: latency p50..max, lost, stale, misses and rate in the JSON" $ok
    grep -q "^$t " "$tmp/rt.txt"; check "$t in the printed real-time table" $?
done
within "$(jq_num "$j" '.runs[0].realtime.topics.ives_plant_state.rate_hz')" 900 1100
check "the plant state came at about 1 kHz" $?
within "$(jq_num "$j" '.runs[0].realtime.topics.ives_road_window.rate_hz')" 90 110
check "the road window at about 100 Hz" $?
for k in min p50 p99 max; do
    within "$(jq_num "$j" ".runs[0].realtime.tau_ms.$k")" 0.01 1000; check "tau_real $k in the JSON" $?
done
# (a command past its bound is not applied, and has no tau_real: in a
# sanitizer build, where most periods are missed, that is most of them)
lo=1000
timing_representative || lo=1
within "$(jq_num "$j" '.runs[0].realtime.tau_ms.count')" $lo 2000; check "tau_real measured on most steps" $?
# with nothing injected, the loop's delay is about one plant period: the
# command from the state sampled at slot k is applied at slot k + 1
within "$(jq_num "$j" '.runs[0].realtime.tau_ms.p50')" 0.5 10; check "tau_real p50 is of the order of a period" $?
grep -q "^tau_real, sensing to actuation" "$tmp/rt.txt"; check "the tau_real distribution is printed" $?
[ -s "$tmp/out/case4_tau0ms_uemfon_tau.png" ]; check "the tau_real histogram PNG is written" $?
head -1 "$tmp/out/topics/ives_control.csv" | grep -q "wall_ns,arrival_ns,state_wall_ns"
check "the control CSV carries the wall stamps" $?
[ "$(jq_num "$j" '.runs[0].realtime.services | length')" = 5 ]; check "five services report their pacing" $?
[ -z "$(lab_leftovers rt-run-$$)" ]; check "no process left after the run" $?

# SCHED_FIFO and memory locking are asked for, and what was obtained is
# reported, granted or not (a sanitizer build reserves terabytes of shadow
# memory, which mlockall cannot lock: it asks for SCHED_FIFO only)
lock="--set realtime.lock_memory=true"
timing_representative || lock=""
run_fifo() {
    "$lab" run "$paper" $rt_sets --set tables.table2_cases=2 --set realtime.sched_fifo=10 $lock \
        --run-id rt-fifo-$$ --json "$tmp/fifo.json" >"$tmp/fifo.txt" 2>"$tmp/fifo.err"
    rc=$?
}
rt_try run_fifo "$tmp/fifo.txt"
check_run "a real-time run asking for SCHED_FIFO 10 exits 0" $rc "$tmp/fifo.err"
sched=$(jq_num "$tmp/fifo.json" '.runs[0].realtime.services.plant.scheduling')
echo "  the plant's scheduling: $sched"
case $sched in "SCHED_FIFO 10"* | "SCHED_OTHER (SCHED_FIFO 10 refused:"*) r=0 ;; *) r=1 ;; esac
check "the scheduling obtained is reported, granted or refused" $r
if [ -n "$lock" ]; then
    case $sched in *", memory locked" | *", memory not locked ("*) r=0 ;; *) r=1 ;; esac
    check "memory locking is reported, done or refused" $r
fi
finish
