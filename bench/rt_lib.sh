# The real-time run the benchmarks measure, and the CPU it used (sourced by
# bench/rt_bench.sh and bench/rt_compare.sh; POSIX sh, needs $root).
# The lab's verdict is relaxed (realtime.max_miss_pct = 100,
# realtime.max_stale_periods = 1000000), so that a run the lab would not
# trust still gives its figures: these measure, bench/rt_trust.sh judges.

# rt_measure BIN DURATION DIR [ives-lab options]: one real-time run of case 4
# of the paper scenario for DURATION s, nothing injected, with the
# executables in BIN; its JSON in DIR/rt.json, its logs in DIR/logs, its
# tables in DIR/rt.txt. Exit 1 (its stderr shown) when the lab fails.
rt_measure() {
    _bin=$1 _d=$2 _dir=$3
    shift 3
    rm -rf "$_dir/logs"
    IVES_BIN="$_bin" "$root/deploy/ives-lab" run "$root/deploy/scenarios/paper.ini" --set run.mode=realtime \
        --set run.duration_s="$_d" --set run.rms_start_s=1 --set run.rms_end_s="$_d" \
        --set tables.table2_cases=4 --set tables.table3_cases= --set tables.fig9_case=0 \
        --set realtime.max_miss_pct=100 --set realtime.max_stale_periods=1000000 "$@" \
        --logs "$_dir/logs" --json "$_dir/rt.json" >"$_dir/rt.txt" 2>"$_dir/rt.err" || { cat "$_dir/rt.err" >&2; return 1; }
}

# lab_cpu DIR: "TOTAL NAME S NAME S ...", each process's CPU time (user +
# system, over its whole life, the handshake included) from the line it logs
# at exit ("ives-plant: done; CPU time 2.429 s user, 0.431 s system")
lab_cpu() {
    awk '/: done; CPU time / { n = $1; sub(/:$/, "", n); c[n] = $(NF - 5) + $(NF - 2); t += c[n] }
        END { printf "%.2f", t; for (k in c) printf " %s %.2f", k, c[k]; print "" }' "$1"/logs/*.log
}
