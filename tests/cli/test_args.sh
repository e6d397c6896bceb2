# The one command-line parser (common/scenario/ives_args.c), as every
# executable that takes a scenario uses it: any number of --set, applied in
# order (the 300th is the one that counts); -h gives the usage and exit 0;
# an unknown option or a --set without a value gives exit 2 and names it.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

exes="ives-sim ives-synth ives-srm-sweep ives-bench ives-model-facts \
ives-road ives-srm ives-tire ives-controller ives-plant ives-recorder"

many=""
i=1
while [ $i -lt 300 ]; do many="$many --set road.seed=$i"; i=$((i + 1)); done

for e in $exes; do
    # shellcheck disable=SC2086
    "$IVES_BIN/$e" "$paper" $many --set road.seed=-5 >"$tmp/out" 2>"$tmp/err"
    st=$?
    [ $st -eq 1 ] && grep -q "^$e: --set key 'road.seed': value '-5' is below the minimum 0" "$tmp/err"
    check "$e applies the 300th --set (and refuses it)" $?
    [ ! -s "$tmp/out" ]; check "$e writes nothing on stdout when it refuses the scenario" $?

    "$IVES_BIN/$e" "$paper" --bogus >"$tmp/out" 2>"$tmp/err"
    [ $? -eq 2 ] && grep -q "^$e: unknown option --bogus" "$tmp/err" && grep -q "^usage: $e" "$tmp/err"
    check "$e: an unknown option gives exit 2, its name and the usage" $?

    "$IVES_BIN/$e" "$paper" --set >"$tmp/out" 2>"$tmp/err"
    [ $? -eq 2 ] && grep -q "^$e: --set needs a value" "$tmp/err"
    check "$e: --set without a value gives exit 2" $?

    "$IVES_BIN/$e" --help >"$tmp/out" 2>"$tmp/err"
    [ $? -eq 0 ] && grep -q "^usage: $e" "$tmp/out"
    check "$e --help prints the usage on stdout, exit 0" $?
done

# shellcheck disable=SC2086
"$sim" "$paper" $many --set road.seed=300 --print-scenario >"$tmp/print" 2>&1
grep -q "^seed = 300 " "$tmp/print"; check "ives-sim takes the last of 300 --set" $?
"$sim" "$paper" "$paper" >"$tmp/out" 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "more than one scenario file" "$tmp/err"; check "two scenario files: exit 2" $?
finish
