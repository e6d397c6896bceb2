#!/bin/sh
# Inputs that cannot hang or mislead (docs/reliability.md, "Inputs"): a key
# inside a 4000-byte comment is not applied and the next line's error names
# its own line; a 5000-byte line and a NUL byte are refused naming the line;
# a FIFO or /dev/zero as the scenario, a gains file or the CSV road is
# refused at once, with a message, by ives-sim, by every lab service and by
# the launcher before it starts anything; a CSV road larger than its cap is
# refused before it is read. Issue 14: a hexadecimal float, inf or nan is
# refused wherever a number is read from text (a scenario, --set, a list,
# a jitter, a CSV road, ives-synth --tau-ms), and a CSV road's header is
# known by its column names only. Every command runs under `timeout 20`, so
# that a regression fails here instead of hanging CTest.
set -u
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

# --- long lines and NUL bytes --------------------------------------------
pad=$(printf '%03990d' 0)
printf '[run]\n; %s speed_mps = 3\nbogus = 1\n' "$pad" >"$tmp/comment.ini"
check_refused "a key after a 4000-byte comment: its own line" "$tmp/comment.ini:3: key 'run.bogus': unknown key" \
    "$sim" "$tmp/comment.ini"
printf '[run]\n; %s speed_mps = 3\n' "$pad" >"$tmp/hidden.ini"
# (--print-scenario validates the runs as a run does: the cases need gains)
timeout 20 "$sim" "$tmp/hidden.ini" --set "case3.gains=$IVES_SOURCE_DIR/deploy/gains/paper-kc.json" \
    --set "case4.gains=$IVES_SOURCE_DIR/deploy/gains/paper-kt.json" --print-scenario >"$tmp/print" 2>&1
grep -q "^speed_mps = .*default" "$tmp/print" && ! grep -q "^speed_mps = 3 " "$tmp/print"
check "the key inside a 4000-byte comment is not applied" $?
printf '[run]\nname = %05000d\n' 0 >"$tmp/long.ini"
check_refused "a 5000-byte line" "$tmp/long.ini:2: line longer than 4096 characters" "$sim" "$tmp/long.ini"
printf '[run]\nduration_s = 1.0\nspeed\000_mps = 3\n' >"$tmp/nul.ini"
check_refused "a NUL byte" "$tmp/nul.ini:3: a NUL byte at column 6" "$sim" "$tmp/nul.ini"

# --- named inputs: a FIFO, /dev/zero --------------------------------------
mkfifo "$tmp/fifo"
check_refused "ives-sim: a FIFO scenario" "$tmp/fifo: is a FIFO, not a regular file" "$sim" "$tmp/fifo"
check_refused "ives-sim: gains from /dev/zero" "--set key 'case3.gains': /dev/zero: is a character device" \
    "$sim" "$paper" --set case3.gains=/dev/zero
check_refused "ives-sim: gains from a FIFO" "--set key 'case4.gains': $tmp/fifo: is a FIFO" \
    "$sim" "$paper" --set "case4.gains=$tmp/fifo"
check_refused "ives-sim: a CSV road from /dev/zero" "--set key 'road.csv_path': /dev/zero: is a character device" \
    "$sim" "$paper" --set road.profile=csv --set road.csv_path=/dev/zero
check_refused "ives-sim --print-scenario: gains from /dev/zero" "/dev/zero: is a character device" \
    "$sim" "$paper" --set case3.gains=/dev/zero --print-scenario
for s in $lab_services; do
    check_refused "ives-$s: gains from /dev/zero" "/dev/zero: is a character device" \
        "$IVES_BIN/ives-$s" "$paper" --set case3.gains=/dev/zero --domain 231 --run-id inputs-$$
    check_refused "ives-$s: a FIFO CSV road" "$tmp/fifo: is a FIFO" "$IVES_BIN/ives-$s" "$paper" \
        --set road.profile=csv --set "road.csv_path=$tmp/fifo" --domain 231 --run-id inputs-$$
done
check_refused "ives-lab run: gains from /dev/zero, before anything starts" \
    "ives-lab: the scenario is refused: --set key 'case3.gains': /dev/zero" \
    "$lab" run "$paper" --set case3.gains=/dev/zero --run-id inputs-$$ --insecure
[ -z "$(lab_leftovers inputs-$$)" ]
check "nothing left running" $?

# --- sizes: a CSV road over its 64 MiB cap, a scenario over 1 MiB -----------
truncate -s 65M "$tmp/big.csv"
check_refused "a sparse CSV road over 64 MiB, not read" "big.csv: is larger than 67108864 bytes" \
    "$sim" "$paper" --set road.profile=csv --set "road.csv_path=$tmp/big.csv"
{ echo "[run]"; head -c 1100000 /dev/zero | tr '\0' ';'; echo; } >"$tmp/big.ini"
check_refused "a scenario over 1 MiB" "big.ini: is larger than 1048576 bytes" "$sim" "$tmp/big.ini"

# --- numbers are decimal, a CSV header is its column names (issue 14) ------
short="--set run.duration_s=0.2 --set run.rms_start_s=0.1 --set run.rms_end_s=0.2 --set tables.table2_cases=1 \
--set tables.table3_cases= --set tables.fig9_case=0"
check_refused "--set run.duration_s=0x1p1 (strtod reads 2)" \
    "--set key 'run.duration_s': value '0x1p1' is a hexadecimal number" "$sim" "$paper" --set run.duration_s=0x1p1
printf '[run]\nname = hex\nduration_s = 0X1P1\n' >"$tmp/hex.ini"
check_refused "a hexadecimal float in a scenario" "$tmp/hex.ini:3: key 'run.duration_s': value '0X1P1' is a hexadecimal" \
    "$sim" "$tmp/hex.ini" --print-scenario
for v in inf -Infinity nan NAN; do
    check_refused "--set run.speed_mps=$v" "--set key 'run.speed_mps': value '$v' is not a finite number" \
        "$sim" "$paper" --set "run.speed_mps=$v" --print-scenario
done
check_refused "a hexadecimal item of a list" "key 'tables.table3_tau_ms': item '0x0' is a hexadecimal number" \
    "$sim" "$paper" --set tables.table3_tau_ms=0,0x0
check_refused "a hexadecimal jitter" "key 'latency.control_jitter': 'uniform:0x1p1'" \
    "$sim" "$paper" --set run.mode=realtime --set latency.control_jitter=uniform:0x1p1 --print-scenario
timeout 20 "$IVES_BIN/ives-synth" "$paper" --method direct --tau-ms 0x1p1 >"$tmp/out" 2>"$tmp/err"
[ $? -eq 2 ] && grep -qF -- "--tau-ms: expected a delay in ms" "$tmp/err" && [ ! -s "$tmp/out" ]
check "ives-synth --tau-ms 0x1p1 is refused: $(head -c 100 "$tmp/err")" $?
# csv_refused NAME TEXT WANT: a CSV road of TEXT (printf %b) is refused by
# ives-sim with "FILE:WANT"
csv_refused() {
    printf '%b' "$2" >"$tmp/road.csv"
    # shellcheck disable=SC2086
    check_refused "$1" "$tmp/road.csv:$3" "$sim" "$paper" $short --set road.profile=csv --set "road.csv_path=$tmp/road.csv"
}
csv_refused "a CSV road's first line that is not its header" 'hello garbage line\n0,0\n100,0.001\n' \
    "1: 'hello garbage line' is neither the header 'distance_m,elevation_m'"
csv_refused "a CSV header of other names" 'x,z\n0,0\n100,0\n' "1: 'x,z' is neither the header"
csv_refused "a CSV header after a row" 'distance_m,elevation_m\n0,0\ndistance_m,elevation_m\n100,0\n' \
    "3: the header 'distance_m,elevation_m' may come only once"
csv_refused "a hexadecimal elevation" '0,0\n100,0x1p-10\n' "2: elevation 0x1p-10 is a hexadecimal number"
csv_refused "an infinite elevation" '0,0\n100,inf\n' "2: elevation inf is not a finite number"
printf ' distance_m , elevation_m \r\n0,0\r\n100,0.001\r\n' >"$tmp/header.csv"
# shellcheck disable=SC2086
timeout 20 "$sim" "$paper" $short --set road.profile=csv --set "road.csv_path=$tmp/header.csv" >/dev/null 2>"$tmp/err"
check_run "the header by its column names, with spaces and CRLF, is read" $? "$tmp/err"
finish
