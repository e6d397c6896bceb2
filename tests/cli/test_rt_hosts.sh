# A lab across hosts (ives-lab --hosts, deploy/ives-hosts; docs/deploying.md):
# on the 3 network namespaces of `deploy/ives-hosts up 3`, the secure
# lockstep lab of deploy/hosts/three-netns gives ives-sim's JSON byte for
# byte, and each process runs in the namespace the file places it in; the
# same with unicast discovery and every service a process of its own; a bad
# hosts file is refused with its file, line, key and reason; in real time,
# with the controller on another host, tau_real is reported and agrees with
# the same-host run's within a printed bound; a service external
# (--external) placed on a host and run there by hand from external.env
# gives the same JSON. Needs root (namespaces):
# without it, or without namespaces, the test says so and is skipped (77).
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

hosts_tool="$IVES_SOURCE_DIR/deploy/ives-hosts"
three="$IVES_SOURCE_DIR/deploy/hosts/three-netns"
if [ "$(id -u)" != 0 ]; then
    echo "SKIPPED: network namespaces need root"
    exit 77
fi
# up unless they are (idempotent); down at the end only if this test made them
made_here=0
"$hosts_tool" status | grep -q "^ives-h1:" || made_here=1
"$hosts_tool" up 3 >"$tmp/up.txt" 2>&1
st=$?
if [ $st -eq 77 ]; then
    echo "SKIPPED: $(cat "$tmp/up.txt")"
    exit 77
fi
check_run "deploy/ives-hosts up 3" $st "$tmp/up.txt"
[ $st -eq 0 ] || { finish; exit 1; }
[ $made_here -eq 1 ] && trap '"$hosts_tool" down >/dev/null 2>&1; [ -n "${IVES_KEEP_TMP:-}" ] || rm -rf "$tmp"' EXIT
"$hosts_tool" up 3 >"$tmp/up2.txt" 2>&1 && [ "$(ip netns list | grep -c '^ives-h[0-9]')" -eq 3 ]
check "ives-hosts up 3 again: exit 0, still 3 hosts (idempotent)" $?
"$hosts_tool" up 2 >"$tmp/up3.txt" 2>&1
[ $? -eq 1 ] && grep -q "3 hosts are up, not 2" "$tmp/up3.txt"; check "ives-hosts up 2 beside 3: refused" $?

"$sim" "$paper" $short_sets --json "$tmp/sim.json" >"$tmp/sim.txt" 2>&1
check "ives-sim reference run" $?

# three-netns, secure (the build's test PKI), the physics composed on h1
"$lab" run "$paper" $short_sets --hosts "$three" --run-id hosts-$$ --logs "$tmp/three" --json "$tmp/three.json" \
    >"$tmp/three.txt" 2>"$tmp/three.err" &
lab_pid=$!
log_wait "$tmp/three/controller.log" "ready; running" $lab_pid
for s in controller road plant recorder; do
    p=$(log_pid "$tmp/three/$s.log" $s)
    eval "ns_$s=\$(ip netns identify \"\$p\" 2>/dev/null)"
done
wait $lab_pid
check_run "three-netns, secure lockstep: exit 0" $? "$tmp/three.err"
cmp "$tmp/sim.json" "$tmp/three.json"; check "three-netns: JSON == ives-sim JSON" $?
grep -q "DDS Security (PKI " "$tmp/three.err"; check "three-netns: under DDS Security" $?
grep -q "4 processes on 3 hosts (srm,tire,plant@h1 recorder@h1 controller@h2 road@h3, multicast discovery)" "$tmp/three.err"
check "the launcher names the placement" $?
[ "$ns_plant" = ives-h1 ] && [ "$ns_recorder" = ives-h1 ] && [ "$ns_controller" = ives-h2 ] && [ "$ns_road" = ives-h3 ]
check "each process in its namespace (plant $ns_plant, recorder $ns_recorder, controller $ns_controller, road $ns_road)" $?
grep -q 'NetworkInterface address="10.77.0.2"' "$tmp/three/cyclonedds-h2.xml"
check "h2's Cyclone configuration names its own interface" $?
[ -z "$(lab_leftovers hosts-$$)" ]; check "three-netns: nothing left running" $?

# unicast discovery, six processes, insecure
cat >"$tmp/uni.hosts" <<EOF
host a netns ives-h1   # the physics
host b netns ives-h2
host c netns ives-h3
place srm@a tire@a plant@a recorder@c
place controller@b road@c
EOF
"$lab" run "$paper" $short_sets --insecure --hosts "$tmp/uni.hosts" --run-id uni-$$ --json "$tmp/uni.json" \
    >"$tmp/uni.txt" 2>"$tmp/uni.err"
check_run "unicast, six processes: exit 0" $? "$tmp/uni.err"
cmp "$tmp/sim.json" "$tmp/uni.json"; check "unicast: JSON == ives-sim JSON" $?
grep -q "6 processes on 3 hosts (.*unicast discovery)" "$tmp/uni.err"; check "unicast: six processes named" $?

# the controller external, placed on b (ives-h2), run by hand there from
# external.env (its host's Cyclone configuration), secure: JSON == ives-sim
"$lab" run "$paper" $short_sets --hosts "$tmp/uni.hosts" --external controller --run-id ext-$$ --logs "$tmp/ext" \
    --json "$tmp/ext.json" >"$tmp/ext.txt" 2>"$tmp/ext.err" &
lab_pid=$!
log_wait "$tmp/ext/external.env" "^IVES_LAB_RUN_ID=" $lab_pid
check "external on a host: external.env written" $?
grep -q "^IVES_LAB_NETNS='ives-h2'$" "$tmp/ext/external.env" && grep -q "^IVES_LAB_HOST='b'$" "$tmp/ext/external.env"
check "external.env names its host b and namespace ives-h2" $?
(
    . "$tmp/ext/external.env"
    export CYCLONEDDS_URI IVES_DDS_MAX_PARTICIPANT_INDEX IVES_PKI IVES_DDS_SECURITY_LIBS IVES_IDENTITY=controller
    exec ip netns exec "$IVES_LAB_NETNS" "$IVES_BIN/ives-controller" "$paper" $short_sets --domain "$IVES_LAB_DOMAIN" \
        --run-id "$IVES_LAB_RUN_ID" --external "$IVES_LAB_EXTERNAL"
) >"$tmp/ext.ctl" 2>&1
check "the external controller in ives-h2 ended (exit $?)" $?
wait $lab_pid
check_run "--hosts --external controller, secure: exit 0" $? "$tmp/ext.err"
cmp "$tmp/sim.json" "$tmp/ext.json"; check "--hosts --external: JSON == ives-sim JSON" $?
grep -q "5 processes on 3 hosts" "$tmp/ext.err"; check "--hosts --external: the launcher started 5 processes" $?

# signalled SIG ID HOSTS PREFIX...: a 30-s insecure lockstep lab on the
# hosts file HOSTS, run id ID, started with PREFIX in front (and SIGINT's
# default restored: a background job starts with it ignored); SIG to the
# launcher once the controller runs; its exit status in st
signalled() {
    _sig=$1 _id=$2 _hf=$3
    shift 3
    env --default-signal=INT "$@" "$lab" run "$paper" --insecure --hosts "$_hf" --set run.duration_s=30 \
        --run-id "$_id" --logs "$tmp/$_id" >/dev/null 2>"$tmp/$_id.err" &
    lab_pid=$!
    log_wait "$tmp/$_id/controller.log" "ready; running" $lab_pid
    kill -"$_sig" $lab_pid
    wait $lab_pid
    st=$?
}

# ssh hosts: an sshd of the test's own in h2 (host and client keys in $tmp),
# the launcher in h1 (h1 a local host there), the controller over ssh;
# secure lockstep gives ives-sim's JSON; SIGTERM to the launcher ends the
# remote process too (its session's end)
if [ -x /usr/sbin/sshd ]; then
    mkdir -p /run/sshd "$tmp/ssh"
    ssh-keygen -q -t ed25519 -N "" -f "$tmp/ssh/host" && ssh-keygen -q -t ed25519 -N "" -f "$tmp/ssh/client" &&
        cp "$tmp/ssh/client.pub" "$tmp/ssh/authorized_keys"
    printf '%s\n' "ListenAddress 10.77.0.2" "HostKey $tmp/ssh/host" "AuthorizedKeysFile $tmp/ssh/authorized_keys" \
        "PidFile $tmp/ssh/sshd.pid" "PermitRootLogin prohibit-password" "PasswordAuthentication no" \
        "KbdInteractiveAuthentication no" "UsePAM no" "StrictModes no" >"$tmp/ssh/sshd_config"
    ip netns exec ives-h2 /usr/sbin/sshd -f "$tmp/ssh/sshd_config" -E "$tmp/ssh/sshd.log"
    check "an sshd in ives-h2" $?
    printf '%s\n' "host h1 local 10.77.0.1" "host h2 ssh root@10.77.0.2 10.77.0.2" \
        "place srm,tire,plant@h1 recorder@h1 road@h1" "place controller@h2" >"$tmp/ssh.hosts"
    ssh_env="IVES_SSH=ssh -i $tmp/ssh/client -o StrictHostKeyChecking=no -o UserKnownHostsFile=/dev/null -o LogLevel=ERROR"
    ip netns exec ives-h1 env "$ssh_env" "$lab" run "$paper" $short_sets --hosts "$tmp/ssh.hosts" --run-id ssh-$$ \
        --logs "$tmp/sshrun" --json "$tmp/ssh.json" >"$tmp/ssh.txt" 2>"$tmp/ssh.err" &
    lab_pid=$!
    log_wait "$tmp/sshrun/controller.log" "ready; running" $lab_pid
    ns_ssh=$(ip netns identify "$(log_pid "$tmp/sshrun/controller.log" controller)" 2>/dev/null)
    wait $lab_pid
    check_run "ssh: secure lockstep, the controller over ssh: exit 0" $? "$tmp/ssh.err"
    cmp "$tmp/sim.json" "$tmp/ssh.json"; check "ssh: JSON == ives-sim JSON" $?
    [ "$ns_ssh" = ives-h2 ]; check "ssh: the controller ran in ives-h2, through its sshd ($ns_ssh)" $?
    signalled TERM sshterm-$$ "$tmp/ssh.hosts" ip netns exec ives-h1 env "$ssh_env"
    [ $st -eq 143 ] && [ -z "$(lab_leftovers sshterm-$$)" ]
    check "ssh: SIGTERM to the launcher: exit 143, the remote controller ended too (exit $st)" $?
    kill "$(cat "$tmp/ssh/sshd.pid")" 2>/dev/null
else
    echo "(ssh hosts not tried: no /usr/sbin/sshd; deploy/setup.sh installs openssh-server)"
fi

# bad hosts files: refused with file, line, key and reason, nothing started
bad() {
    _name=$1 _want=$2
    printf '%b' "$3" >"$tmp/bad.hosts"
    check_refused "$_name" "$_want" "$lab" run "$paper" $short_sets --insecure --hosts "$tmp/bad.hosts" --run-id bad-$$
}
all="place road@a srm,tire,plant@a controller@a recorder@a\n"
bad "unknown key" "bad.hosts:2: hots: unknown key" "host a netns ives-h1\nhots b netns ives-h2\n$all"
bad "no such namespace" "bad.hosts:1: host: host a: there is no network namespace ives-none" "host a netns ives-none\n$all"
bad "a service placed twice" "bad.hosts:3: place: road@a: the road is placed twice (line 2 too)" "host a netns ives-h1\n${all}place road@a\n"
bad "a service placed nowhere" "place: not placed on any host: recorder" "host a netns ives-h1\nplace road@a srm,tire,plant@a controller@a\n"
bad "an unknown host" "bad.hosts:2: place: road@z: no host z in the file" "host a netns ives-h1\nplace road@z\n"
bad "an unknown service" "no service \"engine\"" "host a netns ives-h1\nplace engine@a\n"
bad "a bad discovery" "bad.hosts:2: discovery: expected" "host a netns ives-h1\ndiscovery broadcast\n$all"
"$lab" run "$paper" --insecure --hosts "$three" --compose all >"$tmp/hc.out" 2>"$tmp/hc.err"
[ $? -eq 2 ] && grep -q "exclude each other" "$tmp/hc.err"; check "--hosts with --compose: a bad command line (exit 2)" $?
[ -z "$(lab_leftovers bad-$$)" ]; check "bad hosts files: nothing started" $?

# h2's link deleted mid-run, in lockstep: a named failure, nothing left
# behind; `ives-hosts up 3` makes the link again
"$lab" run "$paper" --insecure --hosts "$three" --set run.duration_s=30 --run-id cut-$$ --logs "$tmp/cut" \
    >"$tmp/cut.txt" 2>"$tmp/cut.err" &
lab_pid=$!
log_wait "$tmp/cut/controller.log" "ready; running" $lab_pid
ip -n ives-sw link del p2
wait $lab_pid
st=$?
[ $st -eq 1 ] && grep -q "^ives-lab: lost host h2: controller (its interface eth0 in ives-h2 is gone)" "$tmp/cut.err"
check "lockstep, h2's link deleted: exit 1, \"lost host h2: controller\" (exit $st)" $?
[ -z "$(lab_leftovers cut-$$)" ]; check "lockstep, h2 lost: nothing left running" $?
"$hosts_tool" up 3 >/dev/null 2>&1 && ip -n ives-h2 -o link show eth0 | grep -q LOWER_UP
check "ives-hosts up 3 makes h2's link again" $?

# real time, the controller on h2: the lab's verdict first, then tau_real
rt2="$rt_sets $rt_case4 --set run.duration_s=2 --set tables.table2_cases=4"
run_local() {
    "$lab" run "$paper" $rt2 --run-id rtl-$$ --json "$tmp/rtl.json" >"$tmp/rtl.txt" 2>"$tmp/rtl.err"
    rc=$?
}
run_hosts() {
    "$lab" run "$paper" $rt2 --hosts "$three" --run-id rth-$$ --json "$tmp/rth.json" >"$tmp/rth.txt" 2>"$tmp/rth.err"
    rc=$?
}
rt_try run_local "$tmp/rtl.txt"
check_run "real time on one host: exit 0" $rc "$tmp/rtl.err"
rt_try run_hosts "$tmp/rth.txt"
check_run "real time, the controller on h2: exit 0" $rc "$tmp/rth.err"
l50=$(jq_num "$tmp/rtl.json" '.runs[0].realtime.tau_ms.p50')
h50=$(jq_num "$tmp/rth.json" '.runs[0].realtime.tau_ms.p50')
within "$h50" 0.01 1000; check "across hosts: tau_real p50 reported ($h50 ms)" $?
# a veth pair and a bridge add tens of microseconds to a hop; 1 ms is a
# plant period, the resolution of the loop's delay
d=$(awk -v a="$h50" -v b="$l50" 'BEGIN { d = a - b; print (d < 0 ? -d : d) }')
within "$d" 0 1; check "tau_real p50 across hosts $h50 ms, on one host $l50 ms: within 1 ms" $?
[ -z "$(lab_leftovers rth-$$)" ]; check "real time across hosts: nothing left running" $?
# the clocks: each host's offset from the plant's estimated (the namespaces
# share one clock: about 0, within a generous 1 ms), and the latency called
# corrected exactly when every uncertainty and drift is within the default
# bound, 0.25 ms
jq -e '.runs[0].realtime.clocks | (.plant.reference == true) and
    ([to_entries[] | select(.key != "plant") | .value | (.offset_ms | fabs) < 1 and .uncertainty_ms < 1] | length == 5 and all)' \
    "$tmp/rth.json" >/dev/null
check "across hosts: five clock offsets from the plant's host, each under 1 ms, known to 1 ms" $?
jq -e '.runs[0].realtime | .latency_corrected == ([.clocks[] | select(.reference | not) | .uncertainty_ms <= 0.25 and .drift_ms <= 0.25] | all)' \
    "$tmp/rth.json" >/dev/null
check "latency_corrected is $(jq_num "$tmp/rth.json" '.runs[0].realtime.latency_corrected'), as the clocks' bounds say" $?
grep -q "^controller *| *[+-][0-9.]* +- [0-9.]*" "$tmp/rth.txt"; check "the clocks are printed" $?

# the controller's host clock 50 ms ahead (the test-only IVES_TEST_CLOCK_OFFSET,
# docs/deploying.md): estimated within 1 ms, and tau_real as without it
run_offset() {
    IVES_TEST_CLOCK_OFFSET=controller:50 "$lab" run "$paper" $rt2 --hosts "$three" --run-id rto-$$ \
        --json "$tmp/rto.json" >"$tmp/rto.txt" 2>"$tmp/rto.err"
    rc=$?
}
rt_try run_offset "$tmp/rto.txt"
check_run "real time, the controller's clock 50 ms ahead: exit 0" $rc "$tmp/rto.err"
off=$(jq_num "$tmp/rto.json" '.runs[0].realtime.clocks.controller.offset_ms')
within "$off" 49 51; check "the controller's offset estimated at $off ms (50 given)" $?
o50=$(jq_num "$tmp/rto.json" '.runs[0].realtime.tau_ms.p50')
d=$(awk -v a="$o50" -v b="$h50" 'BEGIN { d = a - b; print (d < 0 ? -d : d) }')
within "$d" 0 1; check "corrected tau_real p50 $o50 ms against $h50 ms without the offset: within 1 ms" $?
c50=$(jq_num "$tmp/rto.json" '.runs[0].realtime.topics.ives_control.latency_ms.p50')
within "$c50" 0 1; check "the command's latency p50 across the offset clocks, corrected: $c50 ms (under 1 ms)" $?

# a bound on the clocks' uncertainty that no estimate meets: the run says
# that its latency figures are uncorrected (and is still trusted)
run_bound() {
    "$lab" run "$paper" $rt2 --hosts "$three" --set realtime.max_clock_uncertainty_ms=0.001 --run-id rtb-$$ \
        --json "$tmp/rtb.json" >"$tmp/rtb.txt" 2>"$tmp/rtb.err"
    rc=$?
}
rt_try run_bound "$tmp/rtb.txt"
check_run "real time, a clock bound of 1 us: exit 0" $rc "$tmp/rtb.err"
grep -q "^LATENCY UNCORRECTED: a host's clock offset" "$tmp/rtb.txt" &&
    [ "$(jq_num "$tmp/rtb.json" '.runs[0].realtime.latency_corrected')" = false ]
check "a clock bound of 1 us: LATENCY UNCORRECTED, in the tables and the JSON" $?

# cut NAME K: a 4-s real-time run of case 4 across the hosts (its output
# in $tmp/NAME.*), host K's link deleted 1 s after the run started
cut() {
    "$hosts_tool" up 3 >/dev/null 2>&1
    "$lab" run "$paper" $rt_scenario $rt_security $rt_physics_verdict $rt_case4 --set run.duration_s=4 \
        --set tables.table2_cases=4 --hosts "$three" --run-id $1-$$ --logs "$tmp/$1" --json "$tmp/$1.json" \
        >"$tmp/$1.txt" 2>"$tmp/$1.err" &
    lab_pid=$!
    log_wait "$tmp/$1/plant.log" "^ives-plant: run 0 \(case 4\) started" "$lab_pid"
    sleep 1
    ip -n ives-sw link del "p$2"
    wait "$lab_pid"
    rc=$?
}

# real time, h2 (the controller's host) cut off: a controller loss,
# survived: passive to the end, the run completes
cut_rt() { cut cutrt 2; }
rt_try cut_rt "$tmp/cutrt.txt"
check_run "real time, h2 lost: the lab completes, exit 0" $rc "$tmp/cutrt.err"
grep -q "^ives-lab: lost host h2: controller; in real time the lab goes on without it" "$tmp/cutrt.err"
check "real time, h2 lost: the launcher names the host and goes on" $?
head -n 1 "$tmp/cutrt.txt" | grep -q "^CONTROLLER OUTAGE, run 1 (case 4, " &&
    [ "$(jq_num "$tmp/cutrt.json" '.runs[0].realtime.outages.controller_lost')" = true ]
check "real time, h2 lost: the output's first line names the outage, the controller lost" $?
[ -z "$(lab_leftovers cutrt-$$)" ]; check "real time, h2 lost: nothing left running" $?

# real time, h1 (the physics and the recorder) cut off: NOT TRUSTED, naming
# the lost host; nothing left behind, on any host
cut cutph 1
[ $rc -eq 1 ] && grep -q "^NOT TRUSTED: lost host h1: srm, tire, plant, recorder" "$tmp/cutph.txt" &&
    grep -q "^ives-lab: lost host h1: srm, tire, plant, recorder" "$tmp/cutph.err"
check "real time, h1 (the physics) lost: exit 1, NOT TRUSTED naming the host (exit $rc)" $?
[ -z "$(lab_leftovers cutph-$$)" ]; check "real time, h1 lost: nothing left running" $?
"$hosts_tool" up 3 >/dev/null 2>&1

# Ctrl-C of a lab across hosts: every process stopped, exit 130
signalled INT int-$$ "$three"
[ $st -eq 130 ] && [ -z "$(lab_leftovers int-$$)" ]
check "SIGINT to a lab across hosts: exit 130, nothing left running on any host (exit $st)" $?

# the latency sweep across hosts (2 delays, 1 repeat, 1-s runs); skipped as
# tests/cli/test_rt_sweep.sh is when the machine could not keep real time
"$lab" sweep "$paper" $rt_security $rt_verdict --hosts "$three" --delays 0,15 --repeat 1 --cases 4 \
    --set run.duration_s=1.0 --set run.rms_start_s=0.3 --set run.rms_end_s=1.0 \
    --json "$tmp/sweep.json" >"$tmp/sweep.txt" 2>"$tmp/sweep.err"
st=$?
if [ $st -ne 0 ] && grep -q "^ives-lab sweep: repeat [0-9]* failed in 3 runs, the last NOT TRUSTED" "$tmp/sweep.err"; then
    echo "SKIPPED: the machine could not keep real time in 3 runs ($(grep -m 1 'failed in 3 runs' "$tmp/sweep.err" | head -c 300))"
    echo "$passes passed, $fails failed, 1 skipped"
    [ "$fails" -eq 0 ] || exit 1
    exit 77
fi
check_run "ives-lab sweep --hosts: exit 0" $st "$tmp/sweep.err"
grep -q "on 3 hosts" "$tmp/sweep.err"; check "the sweep's runs were placed on the 3 hosts" $?
[ "$(jq_num "$tmp/sweep.json" '.sweep.points | length')" = 2 ]; check "the sweep: two points" $?
within "$(jq_num "$tmp/sweep.json" '.sweep.points[1].tau_real_ms.p50')" 15 25
check "the sweep's 15 ms point measured tau_real above 15 ms, across hosts" $?
finish
