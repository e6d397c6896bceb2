#!/bin/sh
# Lockstep benchmark (docs/performance.md): in one go on this machine,
#   1. Cyclone DDS's own latency: ddsperf ping / pong over the lab's
#      loopback configuration (one-way = round trip / 2);
#   2. ives-sim on the scenario, one run at a time (--jobs 1) and on every CPU;
#   3. the lockstep lab (deploy/ives-lab) on the same scenario, timed by the
#      recorder from the end of the start handshake to the last sample;
#   4. the datagrams the lab sends per exchange step (/proc/net/snmp) and the
#      CPU time of each process;
#   5. the cost of DDS Security (docs/security.md): how long deploy/ives-pki
#      takes to make a PKI, and the lab of 3. (secure, the default, with that
#      PKI) against the same lab with --insecure, in turn for
#      IVES_BENCH_SECURITY_ROUNDS rounds (3): the medians and ranges of the
#      time after the handshake and of the whole ives-lab command
#      (authentication included);
#   6. the deployments of docs/architecture.md ("Components and
#      deployments"), under DDS Security and --insecure: six processes,
#      --compose srm,tire,plant and --compose all, each once: time after the
#      handshake, us per step, datagrams per step, the CPU of each process,
#      and the JSON against ives-sim's;
#   7. the recorder's copies (docs/topics.md): six processes under DDS
#      Security with recorder.batch_steps = 1 (a batch per sample: what the
#      recorder cost when it read the topics) against the default batches,
#      in turn for IVES_BENCH_SECURITY_ROUNDS rounds: the medians and ranges
#      of the time after the handshake and of the datagrams per step;
# then prints the ratios as Markdown tables. The critical path of a step is
# counted two ways (docs/performance.md): the 2 hops of its causal chain
# (state out, block back), and the 8 messages the plant handles one after the
# other (its state to 5 readers without multicast, 3 blocks back).
# Usage: bench/lab_bench.sh [BUILD_DIR] [SCENARIO.ini]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
scenario=${2:-"$root/deploy/scenarios/paper.ini"}
bin="$build/bin"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds-lab.xml"
domain=${IVES_BENCH_DOMAIN:-190}  # outside the tests' domains

# 1. ddsperf: 10 s of ping-pong; the mean round trip of the last 5 reports.
ddsperf -i "$domain" -D 12 pong >"$tmp/pong.txt" 2>&1 &
pong=$!
sleep 1
ddsperf -i "$domain" -D 10 ping >"$tmp/ping.txt" 2>&1 || true
wait "$pong" || true
rtt_us=$(awk '/ mean / { for (i = 1; i <= NF; i++) if ($i == "mean") { v = $(i + 1); sub(/us/, "", v); a[n++] = v } }
    END { if (n == 0) exit 1; s = 0; k = 0; for (i = (n > 5 ? n - 5 : 0); i < n; i++) { s += a[i]; k++ } printf "%.2f", s / k }' "$tmp/ping.txt")
oneway_us=$(echo "$rtt_us" | awk '{ printf "%.2f", $1 / 2 }')

# 2. ives-sim
t0=$(date +%s.%N)
"$bin/ives-sim" "$scenario" --jobs 1 --json "$tmp/sim.json" >/dev/null
t1=$(date +%s.%N)
"$bin/ives-sim" "$scenario" --json "$tmp/simj.json" >/dev/null
t2=$(date +%s.%N)
sim1_s=$(echo "$t0 $t1" | awk '{ printf "%.3f", $2 - $1 }')
simj_s=$(echo "$t1 $t2" | awk '{ printf "%.3f", $2 - $1 }')

# 3. and 4. the lab (secure: 5. makes its PKI first, and times it)
t0=$(date +%s.%N)
IVES_BIN="$bin" "$root/deploy/ives-pki" "$tmp/pki" 2>/dev/null
t1=$(date +%s.%N)
pki_s=$(echo "$t0 $t1" | awk '{ printf "%.3f", $2 - $1 }')
udp() { awk '/^Udp: [0-9]/ { print $5 }' /proc/net/snmp; }
# lab_round NAME OPTIONS...: one lab run into $tmp/NAME/, and its whole
# time and its time after the handshake appended to $tmp/NAME.times
lab_round() {
    _n=$1; shift
    rm -rf "$tmp/$_n"
    _t0=$(date +%s.%N)
    IVES_BIN="$bin" "$root/deploy/ives-lab" run "$scenario" "$@" --json "$tmp/$_n.json" --logs "$tmp/$_n/logs" \
        >/dev/null 2>"$tmp/$_n.err"
    _t1=$(date +%s.%N)
    echo "$_t0 $_t1 $(sed -n 's/.* in \([0-9.]*\) s after the start handshake.*/\1/p' "$tmp/$_n/logs/recorder.log")" |
        awk '{ printf "%.3f %.3f\n", $2 - $1, $3 }' >>"$tmp/$_n.times"
}
u0=$(udp)
lab_round lab --pki "$tmp/pki"
u1=$(udp)
# 5. rounds of the same lab without and with security, in turn
lab_round open --insecure
cmp -s "$tmp/lab.json" "$tmp/open.json" && open_same=yes || open_same=NO
for r in $(seq 2 "${IVES_BENCH_SECURITY_ROUNDS:-3}"); do
    lab_round secure --pki "$tmp/pki"
    cat "$tmp/secure.times" >>"$tmp/lab.times" && rm "$tmp/secure.times"
    lab_round open --insecure
done
cmp -s "$tmp/sim.json" "$tmp/lab.json" && same=yes || same=NO
line=$(grep "after the start handshake" "$tmp/lab/logs/recorder.log")
sim_seconds=$(echo "$line" | sed 's/^ives-recorder: \([0-9.e+]*\) s simulated.*/\1/')
lab_s=$(echo "$line" | sed 's/.* in \([0-9.]*\) s after.*/\1/')
steps=$(echo "$line" | sed 's/.*(\([0-9]*\) steps).*/\1/')

awk -v sims="$sim_seconds" -v lab="$lab_s" -v sim1="$sim1_s" -v simj="$simj_s" -v steps="$steps" \
    -v ow="$oneway_us" -v rtt="$rtt_us" -v dg=$((u1 - u0)) -v same="$same" 'BEGIN {
    lab_step = lab / steps * 1e6; sim_step = sim1 / steps * 1e6; over = lab_step - sim_step
    crit = 2; budget = 3 * crit * ow
    printf "| quantity | value |\n| --- | --- |\n"
    printf "| simulated time (runs x duration) | %g s, %d exchange steps |\n", sims, steps
    printf "| ddsperf round trip, mean | %.2f us (one-way %.2f us) |\n", rtt, ow
    printf "| ives-sim --jobs 1 | %.3f s wall: %.1f x real time, %.1f us per step |\n", sim1, sims / sim1, sim_step
    printf "| ives-sim, every CPU | %.3f s wall: %.1f x real time |\n", simj, sims / simj
    printf "| lockstep lab, DDS Security (after the handshake) | %.3f s wall: %.2f x real time, %.1f us per step |\n", lab, sims / lab, lab_step
    printf "| lab JSON equal to ives-sim JSON | %s |\n", same
    printf "| per-step overhead (lab - ives-sim --jobs 1) | %.1f us |\n", over
    printf "| overhead budget: 3 x %d hops of the causal chain x one-way | %.1f us (%s) |\n", crit, budget, (over <= budget) ? "met" : "not met"
    serial = 8; budget8 = 3 * serial * ow
    printf "| overhead budget: 3 x %d messages the plant handles in turn x one-way | %.1f us (%s) |\n", serial, budget8, (over <= budget8) ? "met" : "not met"
    printf "| speed target: 10 x real time | %s |\n", (sims / lab >= 10) ? "met" : "not met"
    printf "| UDP datagrams sent during the lab run | %d (%.1f per step) |\n", dg, dg / steps
}'
echo
# med FILE COLUMN: "median (min-max)" of a column of a .times file
med() {
    awk -v c="$2" '{ print $c }' "$1" | sort -n | awk '{ v[NR] = $1 } END {
        m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.3f %.3f %.3f", m, v[1], v[NR] }'
}
awk -v sims="$sim_seconds" -v steps="$steps" -v pki="$pki_s" -v n="$(wc -l <"$tmp/lab.times")" \
    -v sa="$(med "$tmp/lab.times" 2)" -v oa="$(med "$tmp/open.times" 2)" \
    -v sw="$(med "$tmp/lab.times" 1)" -v ow="$(med "$tmp/open.times" 1)" -v same="$open_same" 'BEGIN {
    split(sa, s); split(oa, o); split(sw, S); split(ow, O)
    printf "| security (median of %d rounds, range) | value |\n| --- | --- |\n", n
    printf "| deploy/ives-pki, a new PKI (CA, 6 identities, governance, 6 permissions) | %.3f s |\n", pki
    printf "| lockstep lab, DDS Security, after the handshake | %.3f s (%.3f-%.3f): %.2f x real time, %.1f us per step |\n", s[1], s[2], s[3], sims / s[1], s[1] / steps * 1e6
    printf "| lockstep lab, --insecure, after the handshake | %.3f s (%.3f-%.3f): %.2f x real time, %.1f us per step |\n", o[1], o[2], o[3], sims / o[1], o[1] / steps * 1e6
    printf "| DDS Security after the handshake: secure / insecure | %.2f (%+.1f us per step) |\n", s[1] / o[1], (s[1] - o[1]) / steps * 1e6
    printf "| whole ives-lab command, DDS Security | %.3f s (%.3f-%.3f) |\n", S[1], S[2], S[3]
    printf "| whole ives-lab command, --insecure | %.3f s (%.3f-%.3f) |\n", O[1], O[2], O[3]
    printf "| whole command: secure / insecure | %.2f (%+.3f s) |\n", S[1] / O[1], S[1] - O[1]
    printf "| secure JSON equal to insecure JSON | %s |\n", same
}'
echo
echo "| process | CPU user s | CPU system s |"
echo "| --- | --- | --- |"
for s in road srm tire controller plant recorder; do
    sed -n "s/^ives-$s: done; CPU time \([0-9.]*\) s user, \([0-9.]*\) s system/| $s | \1 | \2 |/p" "$tmp/lab/logs/$s.log"
done

# 6. the deployments, secure (the PKI of 5.; a composition's identity is
# added to it on first use) and --insecure
echo
echo "| deployment | after the handshake | x real time | us per step | datagrams per step | JSON == ives-sim | CPU s (user + system) per process |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
for sec in secure insecure; do
for dep in six srm,tire,plant all; do
    opts=""
    [ "$dep" = six ] || opts="--compose $dep"
    secopt="--pki $tmp/pki"
    [ "$sec" = insecure ] && secopt=--insecure
    u0=$(udp)
    # shellcheck disable=SC2086
    lab_round "dep-$dep" $secopt $opts
    u1=$(udp)
    wall=$(awk '{ print $2 }' "$tmp/dep-$dep.times")
    rm -f "$tmp/dep-$dep.times"
    cmp -s "$tmp/sim.json" "$tmp/dep-$dep.json" && js=yes || js=NO
    # a container's components each report the CPU of their one process
    cpu=$(for s in road srm tire controller plant recorder; do
        sed -n "s/^ives-$s: done; CPU time \([0-9.]*\) s user, \([0-9.]*\) s system/$s \1 \2/p" "$tmp/dep-$dep/logs/$s.log"
    done | awk -v dep="$dep" '{ c = $2 + $3
        if (dep == "all" || index("," dep ",", "," $1 ",")) { if (c > cmax) cmax = c } else out = out sprintf("%s %.2f; ", $1, c) }
        END { if (cmax > 0) out = sprintf("container %.2f; ", cmax) out; print out }')
    awk -v dep="$dep, $sec" -v w="$wall" -v sims="$sim_seconds" -v steps="$steps" -v dg=$((u1 - u0)) -v js="$js" -v cpu="$cpu" 'BEGIN {
        printf "| %s | %.3f s | %.2f | %.1f | %.1f | %s | %s |\n", dep, w, sims / w, w / steps * 1e6, dg / steps, js, cpu }'
done
done

# 7. the recorder's copies: a batch per sample against the default batches
echo
rounds=${IVES_BENCH_SECURITY_ROUNDS:-3}
batch=$("$bin/ives-sim" "$scenario" --print-scenario 2>/dev/null |
    awk '/^\[/ { sec = $1 } sec == "[recorder]" && $1 == "batch_steps" { print $3 }')
for r in $(seq 1 "$rounds"); do
    for b in 1 default; do
        set --
        [ "$b" = default ] || set -- --set recorder.batch_steps="$b"
        u0=$(udp)
        lab_round "copy-$b" --pki "$tmp/pki" "$@"
        u1=$(udp)
        echo "$(tail -n 1 "$tmp/copy-$b.times") $((u1 - u0))" >>"$tmp/copy-$b.rounds"
        cmp -s "$tmp/sim.json" "$tmp/copy-$b.json" || echo NO >>"$tmp/copy-$b.differs"
    done
done
echo "| the recorder's copies, DDS Security (median of $rounds rounds, range) | after the handshake | datagrams per step | JSON == ives-sim |"
echo "| --- | --- | --- | --- |"
for b in 1 default; do
    name="recorder.batch_steps = $b (a batch per sample)"
    [ "$b" = default ] && name="recorder.batch_steps = ${batch:-the default} (the default)"
    awk -v s="$(med "$tmp/copy-$b.rounds" 2)" -v d="$(awk -v n="$steps" '{ print $3 / n }' "$tmp/copy-$b.rounds" |
        sort -n | awk '{ v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
        printf "%.2f %.2f %.2f", m, v[1], v[NR] }')" -v name="$name" -v js="$([ -e "$tmp/copy-$b.differs" ] && echo NO || echo yes)" \
        'BEGIN { split(s, a); split(d, g)
        printf "| %s | %.3f s (%.3f-%.3f) | %.2f (%.2f-%.2f) | %s |\n", name, a[1], a[2], a[3], g[1], g[2], g[3], js }'
done
