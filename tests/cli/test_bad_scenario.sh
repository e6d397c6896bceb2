#!/bin/sh
# Bad scenario input must be refused with a message naming the file, line,
# key and reason, a non-zero exit, and no output files.
set -u
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

# expect_error NAME EXPECTED_SUBSTRING ives-sim-args...
expect_error() {
    name=$1; want=$2; shift 2
    rm -rf "$tmp/out" "$tmp/r.json"
    "$sim" "$@" --json "$tmp/r.json" --out "$tmp/out" >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    if [ "$rc" -eq 0 ]; then
        echo "FAIL $name: exit 0"; fails=$((fails + 1)); return
    fi
    if ! grep -qF -- "$want" "$tmp/stderr"; then
        echo "FAIL $name: stderr lacks '$want':"; cat "$tmp/stderr"; fails=$((fails + 1)); return
    fi
    if [ -e "$tmp/r.json" ] || [ -e "$tmp/out" ] || [ -s "$tmp/stdout" ]; then
        echo "FAIL $name: partial output written"; fails=$((fails + 1)); return
    fi
    echo "ok   $name: $(head -c 200 "$tmp/stderr")"
    passes=$((passes + 1))
}

# scenario FILE LINES...: writes a scenario file
scenario() {
    f=$1; shift
    printf '%s\n' "$@" >"$f"
}

scenario "$tmp/unknown_key.ini" "[run]" "duration_s = 1.0" "[road]" "sead = 3"
expect_error unknown_key "$tmp/unknown_key.ini:4: key 'road.sead': unknown key" "$tmp/unknown_key.ini"

scenario "$tmp/unknown_section.ini" "[run]" "duration_s = 1.0" "[roads]" "seed = 3"
expect_error unknown_section "$tmp/unknown_section.ini:4: unknown section [roads]" "$tmp/unknown_section.ini"

scenario "$tmp/range.ini" "[run]" "" "; a comment" "speed_mps = 500"
expect_error out_of_range "$tmp/range.ini:4: key 'run.speed_mps': value '500' is above the maximum 80 m/s" "$tmp/range.ini"

scenario "$tmp/negative.ini" "[plant]" "m_s = -3"
expect_error below_minimum "$tmp/negative.ini:2: key 'plant.m_s': value '-3' is below the minimum" "$tmp/negative.ini"

scenario "$tmp/nan.ini" "[road]" "dx_m = nan"
expect_error nan_value "$tmp/nan.ini:2: key 'road.dx_m': value 'nan' is not a finite number" "$tmp/nan.ini"

scenario "$tmp/inf.ini" "[run]" "duration_s = 1e999"
expect_error inf_value "$tmp/inf.ini:2: key 'run.duration_s': value '1e999' is not a finite number" "$tmp/inf.ini"

scenario "$tmp/malformed.ini" "[run]" "duration_s = 1.0" "this line has no equals sign"
expect_error malformed "$tmp/malformed.ini:3: malformed line" "$tmp/malformed.ini"

scenario "$tmp/notint.ini" "[road]" "seed = 1.5"
expect_error not_integer "$tmp/notint.ini:2: key 'road.seed': value '1.5' is not an integer" "$tmp/notint.ini"

scenario "$tmp/enum.ini" "[tire]" "model = brush"
expect_error bad_enum "$tmp/enum.ini:2: key 'tire.model': value 'brush' is not one of: spring, rrm, fct" "$tmp/enum.ini"

scenario "$tmp/twice.ini" "[run]" "duration_s = 1.0" "duration_s = 2.0"
expect_error set_twice "$tmp/twice.ini:3: key 'run.duration_s': set twice" "$tmp/twice.ini"

scenario "$tmp/window.ini" "[run]" "duration_s = 1.0" "rms_end_s = 2.0"
expect_error cross_check "$tmp/window.ini:3: key 'run.rms_end_s': 2 s is beyond run.duration_s = 1 s" "$tmp/window.ini"

scenario "$tmp/tau.ini" "[controller]" "tau_ms = 15.5"
expect_error tau_multiple "$tmp/tau.ini:2: key 'controller.tau_ms': 15.5 ms is not a whole multiple of the controller period 1 ms" "$tmp/tau.ini"

scenario "$tmp/nosection.ini" "seed = 3"
expect_error key_before_section "$tmp/nosection.ini:1: key 'seed' appears before any [section]" "$tmp/nosection.ini"

scenario "$tmp/unterminated.ini" "[run" "duration_s = 1.0"
expect_error unterminated_section "$tmp/unterminated.ini:1: malformed line" "$tmp/unterminated.ini"

expect_error window_too_short "key 'road.window_ahead_m': 0 m is shorter than the tyre's reach" "$paper" \
    --set road.window_ahead_m=0

expect_error set_not_integer "--set key 'run.exchange_us': value 'abc' is not an integer" "$paper" --set run.exchange_us=abc
expect_error set_unknown "--set road.nope=1: key 'road.nope': unknown key" "$paper" --set road.nope=1
expect_error set_syntax "--set runduration: expected section.key=value" "$paper" --set runduration
expect_error missing_file "$tmp/none.ini: cannot open" "$tmp/none.ini"
expect_error missing_gains "nope.json" "$paper" --set "case3.gains=$tmp/nope.json" --set run.duration_s=0.1 \
    --set run.rms_start_s=0 --set run.rms_end_s=0.1

printf '{"name": "x", "K": [1, 2, 3]}\n' >"$tmp/short.json"
expect_error short_gains "'K'" "$paper" --set "case4.gains=$tmp/short.json" --set run.duration_s=0.1 \
    --set run.rms_start_s=0 --set run.rms_end_s=0.1

# a line longer than the INI reader's 4096 bytes is refused, not split in two
long=$(printf 'name = %05000d' 0)
scenario "$tmp/long.ini" "[run]" "$long"
expect_error long_line "$tmp/long.ini:2: line longer than 4096 characters" "$tmp/long.ini"
# an indented line continues a list, and nothing else
scenario "$tmp/cont.ini" "[run]" "duration_s = 1.0" "    2.0"
expect_error continued_scalar "$tmp/cont.ini:3: key 'run.duration_s': an indented line continues the previous value, and only a list" "$tmp/cont.ini"
scenario "$tmp/contlist.ini" "[tables]" "table3_tau_ms = 0, 15," "    30, 45.5"
expect_error continued_list "$tmp/contlist.ini:2: key 'tables.table3_tau_ms': 45.5 ms is not a whole multiple" "$tmp/contlist.ini"
scenario "$tmp/comma.ini" "[tables]" "table3_tau_ms = 0, 15," "[run]" "duration_s = 1.0"
expect_error list_open "$tmp/comma.ini:2: key 'tables.table3_tau_ms': the list ends with a comma" "$tmp/comma.ini"

# the delay schedule: its items, and its keys together
sched="--set run.duration_s=0.1 --set run.rms_start_s=0 --set run.rms_end_s=0.1"
# shellcheck disable=SC2086
expect_error schedule_fixed "key 'controller.gains_schedule': is used only with controller.schedule = measured" \
    "$paper" $sched --set "controller.gains_schedule=0:a.json, 15:b.json"
# shellcheck disable=SC2086
expect_error schedule_one "controller.schedule = measured needs at least two designs" \
    "$paper" $sched --set controller.schedule=measured --set "controller.gains_schedule=0:a.json"
# shellcheck disable=SC2086
expect_error schedule_order "item '10:b.json': 10 is not above the previous item's 15 (the list is ascending)" \
    "$paper" $sched --set controller.schedule=measured --set "controller.gains_schedule=15:a.json, 10:b.json"
# shellcheck disable=SC2086
expect_error schedule_item "item 'a.json' is not NUMBER:PATH" \
    "$paper" $sched --set controller.schedule=measured --set "controller.gains_schedule=a.json, 10:b.json"
# shellcheck disable=SC2086
expect_error schedule_nan "item 'nan:a.json': 'nan' is not a finite number" \
    "$paper" $sched --set controller.schedule=measured --set "controller.gains_schedule=nan:a.json, 10:b.json"
# shellcheck disable=SC2086
expect_error schedule_unused "key 'controller.schedule': no ass_dvas case that runs is without its own gains file" \
    "$paper" $sched --set controller.schedule=measured --set "controller.gains_schedule=0:a.json, 10:b.json"
# shellcheck disable=SC2086
expect_error schedule_missing_file "controller.gains_schedule: $tmp/none.json" \
    "$paper" $sched --set controller.schedule=measured --set "controller.gains_schedule=0:$tmp/none.json, 10:b.json" \
    --set case4.gains=
# shellcheck disable=SC2086
expect_error case_without_gains "key 'case4.gains': an ass_dvas case needs a gains file (or controller.schedule = measured" \
    "$paper" $sched --set case4.gains=
# shellcheck disable=SC2086
expect_error step_without_step "key 'latency.control_step_at_s': a step time without a step" \
    "$paper" $sched --set run.mode=realtime --set latency.control_step_at_s=1

# an output that cannot be written is refused before any run
rm -f "$tmp/stdout"
"$sim" "$paper" --json "$tmp/no/such/dir/r.json" >"$tmp/stdout" 2>"$tmp/stderr"
[ $? -ne 0 ] && grep -qF -- "--json $tmp/no/such/dir/r.json: cannot write into" "$tmp/stderr" && [ ! -s "$tmp/stdout" ]
check "unwritable --json refused before the runs: $(head -c 120 "$tmp/stderr")" $?

finish
