#!/bin/sh
# bench/fuzz.sh [MINUTES]: fuzzes each input loader for MINUTES minutes
# (default 5): the scenario loader with --set overrides, the gains JSON
# loader and the CSV road loader (tests/fuzz/fuzz_<x>.c). It builds the
# harnesses with clang's libFuzzer (-fsanitize=fuzzer,address,undefined) in
# its own build folder ($IVES_FUZZ_BUILD_DIR, default build-fuzz/), starts
# each from the checked-in seed corpus and crashes (tests/fuzz/corpus/<x>/,
# tests/fuzz/crashes/<x>/), which it leaves as they are (new inputs go to a
# temporary copy), and prints per harness the executions, libFuzzer's
# coverage (cov: edges, ft: features) and the crashes found. A crash is kept
# in the build folder (fuzz-artifacts/<date>/<x>/): fix it, then add the input to
# tests/fuzz/crashes/<x>/ so that the sanitizer build's CTest replays it.
# Exit status: 0 when nothing was found, 1 when a harness crashed.
set -eu
minutes=${1:-5}
case $minutes in
    '' | *[!0-9]*) echo "usage: bench/fuzz.sh [MINUTES]" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
build=${IVES_FUZZ_BUILD_DIR:-"$root/build-fuzz"}
command -v clang >/dev/null || { echo "fuzz.sh: clang is not installed (apt-get install clang)" >&2; exit 1; }

CC=clang cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIVES_FUZZ=ON -DIVES_WERROR=OFF >/dev/null
nice cmake --build "$build" -j "$(nproc)" --target fuzz_scenario fuzz_gains fuzz_road_csv >/dev/null

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
artifacts="$build/fuzz-artifacts/$(date +%Y%m%d-%H%M%S)"
found=0
summary=""
for x in scenario gains road_csv; do
    corpus="$work/corpus-$x"
    mkdir -p "$corpus" "$artifacts/$x"
    cp "$root/tests/fuzz/corpus/$x"/* "$corpus/"
    seeds="$corpus"
    [ -d "$root/tests/fuzz/crashes/$x" ] && seeds="$seeds $root/tests/fuzz/crashes/$x"
    echo "== fuzz_$x: $minutes min" >&2
    # shellcheck disable=SC2086
    nice "$build/bin/fuzz_$x" -max_total_time=$((minutes * 60)) -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$artifacts/$x/" $seeds >"$work/$x.log" 2>&1 || true
    done_line=$(grep -E '^#[0-9]+[[:space:]]+(DONE|pulse|NEW|REDUCE|INITED)' "$work/$x.log" | tail -n 1)
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$x.log")
    cov=$(echo "$done_line" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
    ft=$(echo "$done_line" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
    units=$(ls "$corpus" | wc -l)
    crashes=$(ls "$artifacts/$x" | wc -l)
    if grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:' \
        "$work/$x.log"; then
        found=1
        grep -E 'ERROR:|runtime error:|SUMMARY:|Test unit written' "$work/$x.log" | head -n 8 >&2
    fi
    line=$(printf '%-10s %5s min  %12s executions  cov %6s  ft %7s  corpus %5s  crashes %s' \
        "$x" "$minutes" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$units" "$crashes")
    echo "$line"
    summary="$summary$line
"
done
printf '\nfuzz.sh summary (clang libFuzzer, -fsanitize=fuzzer,address,undefined):\n%s' "$summary"
[ $found -eq 0 ] || echo "fuzz.sh: a harness crashed: see $artifacts/ (add each input to tests/fuzz/crashes/<x>/ once fixed)"
exit $found
