#!/bin/sh
# The lab's verdict on real time, repeated (docs/reliability.md, "Real time
# that can be trusted"; issue 14's acceptance): N healthy 6-s real-time runs
# of case 4 (the paper's K_t, the reference run of the issue), then N runs
# for each physics producer (road, tire, srm) frozen with SIGSTOP 1.5 s
# after the run's common start and resumed 3 s later. Prints, as Markdown,
# one row per run: its exit status, the verdict's reason (the first line of
# it), the RMS SMA when it was trusted, and each process's share of missed
# periods; then the counts. The figures are this machine's, now: run it
# quiet, or beside a load, and say which.
# Usage: bench/rt_trust.sh [BUILD_DIR] [N] [ives-lab options: --insecure, --set section.key=value ...]
#   IVES_TRUST_KINDS (default "healthy road tire srm") chooses the rows, e.g.
#   IVES_TRUST_KINDS=healthy bench/rt_trust.sh build 10
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
n=${2:-10}
[ $# -ge 2 ] && shift 2 || shift $#
export IVES_BIN="$build/bin"
tmp=$(mktemp -d)
trap '[ -n "${IVES_KEEP_TMP:-}" ] || rm -rf "$tmp"' EXIT
: >"$tmp/counts"
sets="--set run.mode=realtime --set run.duration_s=6 --set run.rms_start_s=0.3 --set run.rms_end_s=6 \
--set tables.table2_cases=4 --set tables.table3_cases= --set tables.fig9_case=0"

# one KIND I: a run, with KIND frozen (or "healthy"); prints its row
one() {
    kind=$1 k=$2
    shift 2
    id=trust-$kind-$k-$$
    # shellcheck disable=SC2086
    "$root/deploy/ives-lab" run "$root/deploy/scenarios/paper.ini" $sets "$@" --run-id "$id" --logs "$tmp/$id" \
        >"$tmp/$id.txt" 2>"$tmp/$id.err" &
    lab=$!
    if [ "$kind" != healthy ]; then
        i=0
        until grep -q "^ives-plant: run 0 (case 4) started" "$tmp/$id/plant.log" 2>/dev/null; do
            i=$((i + 1)); [ $i -lt 12000 ] && kill -0 $lab 2>/dev/null || break; sleep 0.01
        done
        pid=$(pgrep -f -- "ives-$kind .*--run-id $id( |\$)" | head -n 1)
        sleep 1.5; kill -STOP "$pid"; sleep 3; kill -CONT "$pid"
    fi
    rc=0; wait $lab || rc=$?
    why=$(sed -n 's/^NOT TRUSTED: \(.*\); no --json or --out results were written$/\1/p' "$tmp/$id.txt" |
        sed 's/; the machine could not keep/ + could not keep/' | cut -c1-150)
    if [ -z "$why" ] && [ "$rc" = 0 ]; then
        why=trusted
    elif [ -z "$why" ]; then
        why="failed: $(grep -v '^  |' "$tmp/$id.err" | tail -n 1 | cut -c1-150)"
    fi
    sma=$(awk '$1 == 4 && $2 == "ass_dvas" { print $6; exit }' "$tmp/$id.txt")
    share=$(sed -n 's/^Real time, run 1: .* PERIODS MISSED (\(.*\)).*/\1/p; s/^Real time, run 1: .*no period missed.*/none/p' \
        "$tmp/$id.txt" | sed 's/([0-9]* of [0-9]* (/(/g; s/ of [0-9]* (/ (/g' | head -n 1 | cut -c1-160)
    echo "| $kind | $k | $rc | $why | ${sma:--} | $share |"
    [ "$rc" = 0 ] && [ "$why" = trusted ] && echo "$kind trusted" >>"$tmp/counts"
    case $why in trusted | failed:*) ;; *) [ "$rc" = 1 ] && echo "$kind untrusted" >>"$tmp/counts" ;; esac
    return 0
}

echo "| run | # | exit | verdict | RMS SMA m/s^2 | periods missed per process |"
echo "| --- | --- | --- | --- | --- | --- |"
kinds=${IVES_TRUST_KINDS:-"healthy road tire srm"}
for kind in $kinds; do
    for i in $(seq 1 "$n"); do
        one "$kind" "$i" "$@"
    done
done
echo
for kind in $kinds; do
    t=$(grep -c "^$kind trusted" "$tmp/counts" || true)
    u=$(grep -c "^$kind untrusted" "$tmp/counts" || true)
    echo "$kind: $t of $n trusted (exit 0), $u of $n NOT TRUSTED (exit 1), $((n - t - u)) failed otherwise"
done
