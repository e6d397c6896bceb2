# deploy/ives-lab under DDS Security (docs/security.md): secure by default,
# with a PKI made on first use in the per-user folder; its JSON is byte-
# identical to the insecure lab's and to ives-sim's; --insecure says so in
# the first line on stderr (run and sweep); a secure real-time run (plain build) gets every
# service's statistics over ives_run_stats; a PKI whose permissions no longer
# match the executables' topics is refused when named with --pki, and made
# anew when it is the default one; bad combinations are refused (exit 2).
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
sets="--set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 \
--set tables.table2_cases=1,4 --set tables.table3_cases= --set tables.fig9_case=0"
# this test's domains: above the other security test's
d=$((160 + $$ % 28))
# the per-user PKI folder of this test alone
export XDG_CACHE_HOME="$tmp/cache"
cache="$tmp/cache/ives-lab/pki"

"$sim" "$paper" $sets --json "$tmp/sim.json" >/dev/null 2>&1
check "ives-sim reference run" $?

"$lab" run "$paper" $sets --domain "$d" --run-id sec-$$ --json "$tmp/sec.json" >"$tmp/sec.txt" 2>"$tmp/sec.err"
check_run "a secure lab run (the default) exits 0" $? "$tmp/sec.err"
[ -s "$cache/ca.pem" ] && [ -s "$cache/plant.permissions.p7s" ]
check "it made the PKI in the per-user folder" $?
grep -q "DDS Security (PKI $cache)" "$tmp/sec.err"
check "it says it runs under DDS Security, with which PKI" $?

"$lab" run "$paper" $sets --insecure --domain "$d" --run-id open-$$ --json "$tmp/open.json" \
    >"$tmp/open.txt" 2>"$tmp/open.err"
check_run "an --insecure lab run exits 0" $? "$tmp/open.err"
cmp "$tmp/sec.json" "$tmp/open.json"
check "secure JSON == insecure JSON, byte for byte" $?
cmp "$tmp/sim.json" "$tmp/sec.json"
check "secure JSON == ives-sim JSON" $?
head -n 1 "$tmp/open.err" | grep -q "^ives-lab: INSECURE: "
check "--insecure says so in its first line on stderr" $?
! grep -q "INSECURE" "$tmp/sec.err"
check "a secure run does not" $?
"$lab" sweep "$paper" --insecure --delays bad >/dev/null 2>"$tmp/sweep.err"
st=$?
[ $st -eq 2 ] && head -n 1 "$tmp/sweep.err" | grep -q "^ives-lab: INSECURE: "
check "sweep takes --insecure, and says so first" $?

# real time: the run statistics, a topic of that mode only, are granted too
# (its timing is not what is tested: on this machine the secure lab cannot
# keep real time, lib.sh says why, and the run may be NOT TRUSTED for it;
# the statistics must arrive all the same. A sanitizer build runs it
# --insecure: there the encryption's cost overloads the two cores until the
# recorder loses samples)
sec_rt=""
[ "${IVES_SANITIZED:-0}" = 0 ] || sec_rt="--insecure"
"$lab" run "$paper" $rt_scenario $sec_rt $rt_verdict --set realtime.sched_fifo=10 --set tables.table2_cases=4 \
    $rt_case4 --domain "$d" --run-id rt-$$ >"$tmp/rt.txt" 2>"$tmp/rt.err"
rc=$?
[ $rc -eq 0 ] || { [ $rc -eq 1 ] && rt_untimely "$tmp/rt.txt"; }
check_run "a ${sec_rt:+sanitizer build's --insecure (not secure) }real-time run completes (exit $rc: $(rt_reason "$tmp/rt.txt"))" \
    $? "$tmp/rt.err"
n=$(awk '/^service +\| +misses/ { on = 1; next } on && /^(tire|srm|controller|road|plant) +\|/ { n++ } /^(tau_real|clock) / { on = 0 }
    END { print n + 0 }' "$tmp/rt.txt")
[ "$n" = 5 ]; check "with the statistics of all 5 periodic services ($n)" $?

# permissions that no longer match the topics the executables print
echo "publish ives_control" >>"$cache/road.topics"
cp "$cache/ca.pem" "$tmp/ca.before"
"$lab" run "$paper" $sets --pki "$cache" --domain "$d" --run-id stale-$$ >/dev/null 2>"$tmp/stale.err"
st=$?
[ $st -eq 1 ] && grep -q "out of date (the topics of ives-road changed)" "$tmp/stale.err" &&
    cmp -s "$tmp/ca.before" "$cache/ca.pem"
check "a stale PKI named with --pki is refused (exit 1), and left alone" $?
"$lab" run "$paper" $sets --domain "$d" --run-id remade-$$ --json "$tmp/remade.json" >/dev/null 2>"$tmp/remade.err"
check_run "the default PKI, stale, is made anew and the run exits 0" $? "$tmp/remade.err"
grep -q "out of date (the topics of ives-road changed): making it anew" "$tmp/remade.err" && ! cmp -s "$tmp/ca.before" "$cache/ca.pem"
check "it says so, with a new CA" $?
cmp "$tmp/sec.json" "$tmp/remade.json"
check "and the same JSON" $?

"$lab" run "$paper" --insecure --pki "$tmp/p" >/dev/null 2>&1; st=$?
[ $st -eq 2 ]; check "--insecure with --pki: exit 2" $?
"$lab" run "$paper" --domain 231 >/dev/null 2>"$tmp/d.err"; st=$?
[ $st -eq 2 ] && grep -q "0 to 230 (a secure lab" "$tmp/d.err"
check "a secure lab refuses domain 231 (exit 2)" $?
"$lab" env nobody >/dev/null 2>&1; st=$?
[ $st -eq 2 ]; check "env of an unknown service: exit 2" $?
[ -z "$(lab_leftovers sec-$$)$(lab_leftovers open-$$)$(lab_leftovers remade-$$)$(lab_leftovers rt-$$)" ]
check "no process left" $?
finish
