# Intruders against a secure lab (docs/security.md), with tests/tools'
# ives-intruder in the lab's domain and partition for the whole run:
#   - one without a certificate discovers no writer of the lab and receives
#     nothing, its forged status matches no reader, and the lab's JSON equals
#     that of a run without it (ives-sim's, which test_security_lab.sh shows
#     a secure lab's to be) (the same intruder against an insecure
#     lab does receive, and its forged status makes that run NOT TRUSTED:
#     the check can fail); nor does one that holds the
#     road's identity from another lab's CA;
#   - one holding the road's valid certificate is refused an ives_control
#     writer (exit 3) by the road's permissions, and the lab's JSON is again
#     unchanged (with the controller's identity the writer is granted).
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
intruder="$IVES_BIN/ives-intruder"
# case 4 alone (1 s): the controlled case, the one with ives_control
sets="--set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 \
--set tables.table2_cases=4 --set tables.table3_cases= --set tables.fig9_case=0"
# this test's domains: above those ives-lab picks for itself, below the
# other security test's
d=$((120 + $$ % 38))

"$sim" "$paper" $sets --json "$tmp/ref.json" >"$tmp/ref.txt" 2>&1
check "the reference run (ives-sim)" $?

# listen_during NAME ENV LAB_OPTIONS...: ives-intruder listens, and forges
# the plant's FAILED, from the moment the launcher has taken the domain and
# started the lab's processes (one already in the domain would make it
# refuse the domain as in use) until the lab has ended; its report in
# $tmp/NAME.intruder. ENV: a file of the environment it runs in (ives-lab
# env), "": none, so no certificate (the plain configuration).
# (One intruder per run: the launcher leaves two spare participant indices,
# of which Cyclone 0.10.2 can take one: docs/architecture.md.)
listen_during() {
    _n=$1; _env=$2; shift 2
    "$lab" run "$paper" $sets "$@" --domain "$d" --run-id "$_n-$$" --json "$tmp/$_n.json" \
        >"$tmp/$_n.txt" 2>"$tmp/$_n.err" &
    _lpid=$!
    lab_wait_started "$tmp/$_n.err" "$_lpid"
    (if [ -n "$_env" ]; then . "$_env"; fi
     exec "$intruder" --domain "$d" --partition "$_n-$$" --run-id "$_n-$$" --seconds 300 --listen \
        --forge-status plant:FAILED) >"$tmp/$_n.intruder" 2>&1 &
    _ipid=$!
    wait "$_lpid"
    _lab_st=$?
    kill -TERM "$_ipid"
    wait "$_ipid"
    _intruder_st=$?
}

listen_during listen "" --pki "$tmp/pki"
check_run "the secure lab run beside an intruder exits 0" $_lab_st "$tmp/listen.err"
cat "$tmp/listen.intruder"
grep -q "discovered [0-9]* participants, 0 writers; received plant_state 0, control 0, status 0$" "$tmp/listen.intruder"
check "the intruder without a certificate discovers no writer and receives nothing" $?
[ $_intruder_st -eq 4 ] && grep -q "no ives_status reader matched" "$tmp/listen.intruder"
check "its forged status matches no reader (exit 4)" $?
cmp "$tmp/ref.json" "$tmp/listen.json"
check "the lab's JSON is unchanged" $?

# the road's identity from another lab's CA (ives-lab env makes the PKI)
"$lab" env road --pki "$tmp/other" >"$tmp/other.env"
check "ives-lab env gives the road's identity from another CA" $?
listen_during foreign "$tmp/other.env" --pki "$tmp/pki"
check_run "the secure lab run beside it exits 0" $_lab_st "$tmp/foreign.err"
cat "$tmp/foreign.intruder"
[ $_intruder_st -eq 4 ] &&
    grep -q "discovered [0-9]* participants, 0 writers; received plant_state 0, control 0, status 0$" "$tmp/foreign.intruder"
check "the road's identity from another CA discovers no writer, receives nothing, forges to nobody" $?
cmp "$tmp/ref.json" "$tmp/foreign.json"
check "the lab's JSON is unchanged" $?

listen_during open "" --insecure
[ $_lab_st -eq 1 ] && grep -q "^NOT TRUSTED: foreign writers were in the lab: [1-9][0-9]* met" "$tmp/open.txt"
check "the insecure lab sees its forged status: NOT TRUSTED, exit 1 (exit $_lab_st)" $?
cat "$tmp/open.intruder"
awk '/received plant_state/ { found = 1; w = $5; p = $9; sub(/,/, "", p); ok = w + 0 > 0 && p + 0 > 0; exit }
    END { exit !(found && ok) }' "$tmp/open.intruder"
check "against an insecure lab the same intruder discovers writers and receives plant states" $?

# the road's own certificate and permissions (ives-lab env)
eval "$("$lab" env road --pki "$tmp/pki")"
"$lab" run "$paper" $sets --pki "$tmp/pki" --domain "$d" --run-id road-$$ --json "$tmp/road.json" \
    >"$tmp/road.txt" 2>"$tmp/road.err" &
lab_pid=$!
lab_wait_started "$tmp/road.err" "$lab_pid"
"$intruder" --domain "$d" --partition road-$$ --run-id road-$$ --seconds 5 --publish-control 2500 \
    >"$tmp/road.intruder" 2>&1
st=$?
wait $lab_pid
check_run "the secure lab run beside the road's intruder exits 0" $? "$tmp/road.err"
cat "$tmp/road.intruder"
[ $st -eq 3 ] && grep -q "^intruder: writer refused: Not Allowed By Security$" "$tmp/road.intruder"
check "with the road's certificate an ives_control writer is refused (exit 3)" $?
cmp "$tmp/ref.json" "$tmp/road.json"
check "the lab's JSON is unchanged" $?
# the controller's identity, in a domain with no lab: granted, nothing to copy
IVES_IDENTITY=controller "$intruder" --domain "$d" --partition none-$$ --run-id none-$$ --seconds 1 \
    --publish-control 2500 >"$tmp/ctl.intruder" 2>&1
st=$?
[ $st -eq 4 ] && grep -q "no ives_plant_state sample" "$tmp/ctl.intruder"
check "with the controller's certificate the writer is granted (the check can see it)" $?
[ -z "$(lab_leftovers road-$$)$(lab_leftovers listen-$$)$(lab_leftovers foreign-$$)$(lab_leftovers open-$$)" ]
check "no process left" $?
finish
