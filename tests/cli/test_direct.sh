# The direct design with the exact delay (ives-synth --method direct) and its
# shipped results (deploy/gains/direct-*.json, deploy/scenarios/direct*.ini):
#   - the design reproduces its shipped gains file bit for bit from the same
#     command (deploy/design.sh);
#   - every shipped design's plant delay margin, by --check, beyond the loop's
#     own delay, is at least its tau_d + 10 ms;
#   - each design run at tau_d + 20 % stays stable: RMS SMA below the passive
#     DVAS's, saturated less than 5 % of the time;
#   - ives-sim deploy/scenarios/direct.ini prints the 4 x 4 table;
#   - bad arguments are refused.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
synth="$IVES_BIN/ives-synth"
cd "$IVES_SOURCE_DIR" || exit 1
starts="--start deploy/gains/paper-kc.json --start deploy/gains/paper-kt.json \
--start deploy/gains/ours-kc.json --start deploy/gains/ours-kt.json"

# shellcheck disable=SC2086
"$synth" deploy/scenarios/paper.ini --method direct --tau-ms 15 --objective sma $starts --out "$tmp/g" \
    >"$tmp/design.txt" 2>"$tmp/design.err"
check "the direct design for 15 ms runs" $?
cmp "$tmp/g/direct-tau15.json" deploy/gains/direct-tau15.json
check "it reproduces deploy/gains/direct-tau15.json bit for bit" $?
grep -q "design at tau = 15 ms" "$tmp/design.txt" && grep -q "road seeds 5-8 (report)" "$tmp/design.txt"
check "it reports the design on seeds 5-8, which it did not see" $?
grep -q '"source":.*--method direct --tau-ms 15 --objective sma.*seeds 1-4.*seeds 5-8.*margin' \
    deploy/gains/direct-tau15.json
check "the file's source names the method, the delay, the objective, the seeds and the margin" $?

for f in deploy/gains/direct-*.json; do
    "$synth" --check "$f" deploy/scenarios/paper.ini --json "$tmp/c.json" >/dev/null 2>"$tmp/c.err"
    rc=$?
    tau=$(jq_num "$f" '.tau_max_ms')
    beyond=$(jq_num "$tmp/c.json" '.delay_margin_beyond_own_ms')
    # null: no gain crossover, an infinite margin
    [ $rc -eq 0 ] && { [ "$beyond" = null ] || within "$beyond" "$((tau + 10))" 1e9; }
    check "$(basename "$f"): plant margin beyond the loop's own delay $beyond ms >= $tau + 10 ms" $?
done

# each design at tau_d + 20 %: 0, 18, 36 and 48 ms
for sc in direct direct-wk; do
    "$sim" "deploy/scenarios/$sc.ini" --set tables.table2_cases=2 --set tables.table3_tau_ms=0,18,36,48 \
        --json "$tmp/$sc.json" >"$tmp/$sc.txt" 2>"$tmp/$sc.err"
    check "$sc.ini at tau_d + 20 % runs" $?
    dvas=$(jq_num "$tmp/$sc.json" '.runs[] | select(.case == 2) | .rms.sma')
    set -- 3 0 4 18 5 36 6 48
    while [ $# -ge 2 ]; do
        run=".runs[] | select(.case == $1 and .tau_ms == $2)"
        s=$(jq_num "$tmp/$sc.json" "$run | .rms.sma")
        sat=$(jq_num "$tmp/$sc.json" "$run | .saturated")
        name=$(jq -r "$run | .controller" "$tmp/$sc.json")
        awk -v s="$s" -v d="$dvas" -v f="$sat" 'BEGIN { exit !(s > 0 && s < d && f >= 0 && f < 0.05) }'
        check "$name at $2 ms: RMS SMA $s < case 2's $dvas, saturated $sat < 5 %" $?
        shift 2
    done
done

"$sim" deploy/scenarios/direct.ini >"$tmp/table.txt" 2>"$tmp/table.err"
check "ives-sim deploy/scenarios/direct.ini runs" $?
rows=$(sed -n '/^Table 3/,/^$/p' "$tmp/table.txt" | grep -cE '^[3-6] +direct-tau(0|15|30|40) +(0|15|30|40) \|')
[ "$rows" -eq 16 ]; check "it prints the 4 x 4 table: 16 rows of designs at delays ($rows)" $?
sed -n '/^Table 3/,/^$/p' "$tmp/table.txt" | head -2 | grep -q "SMA vs case 2"
check "each row against case 2" $?

"$synth" deploy/scenarios/paper.ini --method direct >/dev/null 2>"$tmp/e1"
[ $? -eq 2 ] && grep -q "needs --tau-ms" "$tmp/e1"; check "--method direct without --tau-ms is refused" $?
"$synth" deploy/scenarios/paper.ini --method direct --tau-ms 15.5 >/dev/null 2>"$tmp/e2"
[ $? -eq 2 ] && grep -q "not a whole multiple of the controller period" "$tmp/e2"
check "a delay that is not whole periods is refused" $?
"$synth" deploy/scenarios/paper.ini --method direct --tau-ms 15 --objective comfort >/dev/null 2>"$tmp/e3"
[ $? -eq 2 ] && grep -q "objective is sma" "$tmp/e3"; check "an unknown objective is refused" $?
"$synth" deploy/scenarios/paper.ini --tau-ms 15 >/dev/null 2>"$tmp/e4"
[ $? -eq 2 ] && grep -q "go with --method direct" "$tmp/e4"; check "--tau-ms without --method direct is refused" $?
"$synth" deploy/scenarios/paper.ini --method simplex >/dev/null 2>"$tmp/e5"
[ $? -eq 2 ] && grep -q "lmi (the paper's LMIs, the default) or direct" "$tmp/e5"; check "an unknown method is refused" $?
"$synth" deploy/scenarios/paper.ini --method direct --tau-ms 15 --start deploy/gains/ours-kt.json \
    --set plant.k_s=30000 >/dev/null 2>"$tmp/e6"
[ $? -eq 1 ] && grep -q "designed for the plant" "$tmp/e6"; check "a start designed for another plant is refused" $?
finish
