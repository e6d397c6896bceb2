# The accuracy rule of the plant and the drive (docs/model.md, "The plant's
# integrator"): at the defaults, every RMS value of the paper scenario's
# runs (Tables 2 and 3, Fig. 9's) is within 3e-4 relative of a tight
# reference (plant.rtol 1e-9, plant.atol_m 1e-12 m, srm.dt_us 1) integrated
# by the other integrator, CVODE's BDF, so that the reference does not share
# the default's method; and the check can fail: a run at plant.rtol 1e-3 and
# srm.dt_us 40 is outside the rule.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
. "$IVES_SOURCE_DIR/tests/cli/rms_deviation.sh"
sim="$IVES_BIN/ives-sim"

"$sim" "$paper" --set plant.integrator=bdf --set plant.rtol=1e-9 --set plant.atol_m=1e-12 --set srm.dt_us=1 \
    --json "$tmp/ref.json" --jobs 2 >/dev/null 2>"$tmp/ref.err"
check_run "the tight reference (CVODE BDF, rtol 1e-9, atol 1e-12 m, srm.dt_us 1) runs" $? "$tmp/ref.err"
"$sim" "$paper" --json "$tmp/default.json" --jobs 2 >/dev/null 2>"$tmp/default.err"
check_run "the defaults run" $? "$tmp/default.err"

dev=$(rms_deviation "$tmp/default.json" "$tmp/ref.json")
echo "     defaults against the reference: $dev"
within "${dev%% *}" 0 3e-4
check "every RMS value at the defaults within 3e-4 of the reference: $dev" $?

"$sim" "$paper" --set plant.rtol=1e-3 --set srm.dt_us=40 --json "$tmp/coarse.json" --jobs 2 \
    >/dev/null 2>"$tmp/coarse.err"
check_run "a coarse run (plant.rtol 1e-3, srm.dt_us 40) runs" $? "$tmp/coarse.err"
coarse=$(rms_deviation "$tmp/coarse.json" "$tmp/ref.json")
echo "     the coarse run against the reference: $coarse"
within "${coarse%% *}" 3e-4 1e300
check "the check sees the coarse run's error: $coarse, beyond 3e-4" $?
finish
