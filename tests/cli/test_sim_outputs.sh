#!/bin/sh
# ives-sim on a shortened paper scenario: the JSON has the documented shape
# and finite values, --out writes the CSVs, spectra and PNG figures, and the
# numbers do not depend on how many runs go in parallel or on the order.
set -u
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
short="--set run.duration_s=0.4 --set run.rms_start_s=0.2 --set run.rms_end_s=0.4"

# shellcheck disable=SC2086
"$sim" "$paper" $short --json "$tmp/a.json" --out "$tmp/out" --jobs 2 >"$tmp/a.txt" 2>"$tmp/a.err"
check "runs and exits 0" $?
grep -q "Table 2" "$tmp/a.txt" && grep -q "Table 3" "$tmp/a.txt" && grep -q "Fig. 9" "$tmp/a.txt"
check "prints Tables 2 and 3 and the Fig. 9 comparison" $?

runs=$(grep -c '"case":' "$tmp/a.json")
[ "$runs" -eq 9 ]
check "JSON holds the 9 distinct runs (got $runs)" $?
for key in '"scenario":' '"structure":' '"controller":' '"tau_ms":' '"uemf":' '"rms":' '"sma":' '"ecc":' '"rs":' '"td":' '"u_max_abs":'; do
    grep -q "$key" "$tmp/a.json"
    check "JSON has $key" $?
done
! grep -qiE 'nan|inf' "$tmp/a.json"
check "JSON values are finite" $?

n_csv=$(ls "$tmp/out"/case*_uemf*.csv 2>/dev/null | grep -vc spectrum)
n_spec=$(ls "$tmp/out"/*_spectrum.csv 2>/dev/null | wc -l)
[ "$n_csv" -eq 9 ] && [ "$n_spec" -eq 9 ]
check "one time series and one spectrum per run ($n_csv, $n_spec)" $?
for png in fig9.png fig11.png; do
    [ -s "$tmp/out/$png" ] && head -c 4 "$tmp/out/$png" | grep -q PNG
    check "$png is a PNG" $?
done
bins=$(wc -l <"$tmp/out/case1_tau0ms_uemfon_spectrum.csv")
[ "$bins" -eq 1002 ]
check "spectrum covers the 0.2-0.4 s window only: 2001 samples, 1001 bins ($bins lines)" $?
rows=$(wc -l <"$tmp/out/case1_tau0ms_uemfon.csv")
[ "$rows" -eq 4001 ]
check "time series has one row per 100 us ($rows lines)" $?

# shellcheck disable=SC2086
"$sim" "$paper" $short --json "$tmp/b.json" --jobs 1 >"$tmp/b.txt" 2>&1
cmp -s "$tmp/a.json" "$tmp/b.json"
check "same JSON with --jobs 1 and --jobs 2" $?
cmp -s "$tmp/a.txt" "$tmp/b.txt"
check "same tables with --jobs 1 and --jobs 2" $?

# A different road seed gives different numbers; the same seed the same.
# shellcheck disable=SC2086
"$sim" "$paper" $short --set road.seed=7 --json "$tmp/c.json" >/dev/null 2>&1
! cmp -s "$tmp/a.json" "$tmp/c.json"
check "another road seed changes the results" $?

finish
