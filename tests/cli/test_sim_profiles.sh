#!/bin/sh
# ives-sim with the test profiles: a sine road drives the body at its own
# frequency, a tall bump lifts the tyre off the road (F_tz = 0) without
# breaking the run, and a CSV road is replayed (and refused once the run
# drives past its end).
set -u
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
only_table2="--set tables.table3_cases= --set tables.fig9_case=0"

# sine: 10 Hz at the set speed; the largest SMA amplitude of case 1 (after 1 Hz) is at 10 Hz
# shellcheck disable=SC2086
"$sim" "$paper" $only_table2 --set road.profile=sine --set road.sine_amplitude_m=0.002 \
    --set road.sine_frequency_hz=10 --set run.duration_s=1.5 --set run.rms_start_s=0.5 \
    --set run.rms_end_s=1.5 --out "$tmp/sine" >/dev/null 2>"$tmp/err"
check "sine road runs" $?
peak=$(awk -F, 'NR > 1 && $1 > 1 && $2 > best { best = $2; f = $1 } END { print f }' \
    "$tmp/sine/case1_tau0ms_uemfon_spectrum.csv")
awk -v f="$peak" 'BEGIN { exit !(f >= 9.5 && f <= 10.5) }'
check "sine road: SMA spectrum peaks at the road frequency 10 Hz (found $peak Hz)" $?

# bump: 3 cm high, 0.3 m long, at 12 m: the tyre leaves the road and lands again
# (at 40 m/s a 5 cm bump already closes the 0.8 mm air gap of the passive rotor)
# shellcheck disable=SC2086
"$sim" "$paper" $only_table2 --set road.profile=bump --set road.bump_height_m=0.03 \
    --set road.bump_length_m=0.3 --set road.bump_start_m=12 --set run.duration_s=0.6 \
    --set run.rms_start_s=0.1 --set run.rms_end_s=0.6 --out "$tmp/bump" >/dev/null 2>"$tmp/err"
check "bump road runs through a lift-off" $?
awk -F, 'NR > 1 { if ($7 < 0) neg = 1; if ($7 == 0) zero++ } END { exit !(zero > 0 && !neg) }' \
    "$tmp/bump/case1_tau0ms_uemfon.csv"
check "bump road: F_tz drops to exactly 0 during the lift-off and is never negative" $?
awk -F, 'NR > 1 && $1 > 0.55 { if ($7 > 0) ok = 1 } END { exit !ok }' "$tmp/bump/case1_tau0ms_uemfon.csv"
check "bump road: the tyre is back on the road at the end" $?

# csv: a 0..70 m file of a 5 mm sine with 1 m wavelength, replayed at 40 m/s for 1.5 s
awk 'BEGIN { print "distance_m,elevation_m"; for (i = 0; i <= 7000; i++) { x = i * 0.01; printf "%.2f,%.6f\n", x, 0.005 * sin(2 * 3.14159265358979 * x) } }' >"$tmp/road.csv"
# shellcheck disable=SC2086
"$sim" "$paper" $only_table2 --set road.profile=csv --set "road.csv_path=$tmp/road.csv" \
    --set run.duration_s=1.5 --set run.rms_start_s=0.5 --set run.rms_end_s=1.5 \
    --json "$tmp/csv.json" >/dev/null 2>"$tmp/err"
check "csv road runs" $?
head -n 1500 "$tmp/road.csv" >"$tmp/short.csv"
# shellcheck disable=SC2086
"$sim" "$paper" $only_table2 --set road.profile=csv --set "road.csv_path=$tmp/short.csv" \
    --set run.duration_s=1.5 --set run.rms_start_s=0.5 --set run.rms_end_s=1.5 \
    --json "$tmp/short.json" >/dev/null 2>"$tmp/err"
[ $? -ne 0 ] && grep -q "short.csv: the run needs the road at" "$tmp/err" && [ ! -e "$tmp/short.json" ]
check "a csv road shorter than the run is refused, naming the file, with no output" $?

finish
