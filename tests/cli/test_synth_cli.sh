#!/bin/sh
# ives-synth and the gains files it writes: a gains file designed for another
# plant is refused by ives-sim, --check reports both models in its JSON, and
# bad arguments are refused.
set -u
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
synth="$IVES_BIN/ives-synth"
kt="$IVES_SOURCE_DIR/deploy/gains/ours-kt.json"
short="--set run.duration_s=0.4 --set run.rms_start_s=0.2 --set run.rms_end_s=0.4"

# shellcheck disable=SC2086
"$sim" "$paper" $short --set "case4.gains=$kt" >"$tmp/out" 2>"$tmp/err"
check "our K_t runs on the plant it was designed for" $?

# shellcheck disable=SC2086
"$sim" "$paper" $short --set "case4.gains=$kt" --set plant.k_s=30000 --json "$tmp/r.json" >"$tmp/out" 2>"$tmp/err"
[ $? -ne 0 ] && grep -q "was designed for the plant fnv1a64:" "$tmp/err" && [ ! -e "$tmp/r.json" ]
check "a gains file of another plant is refused: $(head -c 140 "$tmp/err")" $?

# shellcheck disable=SC2086
"$synth" --check "$kt" "$paper" $short --json "$tmp/check.json" >"$tmp/out" 2>"$tmp/err"
check "ives-synth --check runs" $?
for key in '"gains":' '"models":' '"design":' '"plant":' '"closed_loop_stable":' '"max_real_eig":' \
    '"delay_margin_ms":' '"crossover_hz":' '"hinf_norm":'; do
    grep -q "$key" "$tmp/check.json"
    check "check JSON has $key" $?
done

"$synth" --check "$kt" "$paper" --set plant.k_s=30000 >"$tmp/out" 2>"$tmp/err"
[ $? -ne 0 ] && grep -q "was designed for the plant" "$tmp/err"
check "--check refuses a gains file of another plant" $?

"$synth" "$paper" --check "$kt" --out "$tmp/g" >"$tmp/out" 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "goes with a synthesis" "$tmp/err"
check "--out with --check is refused" $?

printf '{"name": "x", "K": [1,2,3,4,5,6,7,8,9], "plant_hash": 5}\n' >"$tmp/bad.json"
"$synth" --check "$tmp/bad.json" "$paper" >"$tmp/out" 2>"$tmp/err"
[ $? -ne 0 ] && grep -q "plant_hash" "$tmp/err"
check "a malformed plant_hash is refused: $(head -c 120 "$tmp/err")" $?

finish
