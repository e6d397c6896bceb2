#!/bin/sh
# Inputs that cannot hang or mislead (docs/reliability.md, "Inputs"): a key
# inside a 4000-byte comment is not applied and the next line's error names
# its own line; a 5000-byte line and a NUL byte are refused naming the line;
# a FIFO or /dev/zero as the scenario, a gains file or the CSV road is
# refused at once, with a message, by ives-sim, by every lab service and by
# the launcher before it starts anything; a CSV road larger than its cap is
# refused before it is read. Every command runs under `timeout 20`, so that
# a regression fails here instead of hanging CTest.
set -u
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

# --- long lines and NUL bytes --------------------------------------------
pad=$(printf '%03990d' 0)
printf '[run]\n; %s speed_mps = 3\nbogus = 1\n' "$pad" >"$tmp/comment.ini"
check_refused "a key after a 4000-byte comment: its own line" "$tmp/comment.ini:3: key 'run.bogus': unknown key" \
    "$sim" "$tmp/comment.ini"
printf '[run]\n; %s speed_mps = 3\n' "$pad" >"$tmp/hidden.ini"
timeout 20 "$sim" "$tmp/hidden.ini" --print-scenario >"$tmp/print" 2>&1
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
check_refused "a sparse CSV road over 64 MiB, not read" "big.csv: road.csv_path is larger than 67108864 bytes" \
    "$sim" "$paper" --set road.profile=csv --set "road.csv_path=$tmp/big.csv"
{ echo "[run]"; head -c 1100000 /dev/zero | tr '\0' ';'; echo; } >"$tmp/big.ini"
check_refused "a scenario over 1 MiB" "big.ini: is larger than 1048576 bytes" "$sim" "$tmp/big.ini"
finish
