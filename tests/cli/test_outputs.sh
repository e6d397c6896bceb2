#!/bin/sh
# Outputs go to regular files only (docs/reliability.md, "Inputs"): --json
# pointing at a symlink, at /dev/null or at a FIFO is refused before any run
# by ives-sim, ives-synth --check, ives-sweep-report and the launcher, and
# the symlink and its target are left as they were; --out as a symlink is
# refused; an --out that cannot be written after the runs leaves no JSON
# (nor a staging folder) behind.
set -u
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
short="--set run.duration_s=0.2 --set run.rms_start_s=0.1 --set run.rms_end_s=0.2 --set tables.table3_cases= \
--set tables.fig9_case=0"

echo keep >"$tmp/target"
ln -s "$tmp/target" "$tmp/link.json"
mkfifo "$tmp/fifo.json"
mkdir "$tmp/outdir"
ln -s "$tmp/outdir" "$tmp/outlink"

# shellcheck disable=SC2086
{
check_refused "ives-sim --json symlink" "--json $tmp/link.json: is a symbolic link; refused" \
    "$sim" "$paper" $short --json "$tmp/link.json"
check_refused "ives-sim --json /dev/null" "--json /dev/null: is a character device; refused" \
    "$sim" "$paper" $short --json /dev/null
check_refused "ives-sim --json FIFO" "--json $tmp/fifo.json: is a FIFO; refused" "$sim" "$paper" $short --json "$tmp/fifo.json"
check_refused "ives-sim --out symlink" "--out $tmp/outlink: is a symbolic link; refused" \
    "$sim" "$paper" $short --out "$tmp/outlink"
check_refused "ives-synth --check --json symlink" "--json $tmp/link.json: is a symbolic link" \
    "$IVES_BIN/ives-synth" --check "$IVES_SOURCE_DIR/deploy/gains/paper-kt.json" "$paper" --json "$tmp/link.json"
check_refused "ives-synth --out symlink" "--out $tmp/outlink: is a symbolic link" \
    "$IVES_BIN/ives-synth" "$paper" --out "$tmp/outlink"
check_refused "ives-lab run --json /dev/null, before anything starts" "ives-lab: --json /dev/null: is a character device" \
    "$lab" run "$paper" $short --json /dev/null --run-id outputs-$$ --insecure
check_refused "ives-lab run --out symlink" "ives-lab: --out $tmp/outlink: is a symbolic link" \
    "$lab" run "$paper" $short --out "$tmp/outlink" --run-id outputs-$$ --insecure
"$sim" "$paper" $short --json "$tmp/r.json" >/dev/null 2>&1
check "a short run for the sweep report" $?
check_refused "ives-sweep-report --json symlink" "--json $tmp/link.json: is a symbolic link" \
    "$IVES_BIN/ives-sweep-report" "$tmp/r.json" --json "$tmp/link.json"
check_refused "ives-sweep-report: a FIFO input" "$tmp/fifo.json: results file is a FIFO" \
    "$IVES_BIN/ives-sweep-report" "$tmp/fifo.json"
}
[ -L "$tmp/link.json" ] && [ "$(cat "$tmp/target")" = keep ] && [ -p "$tmp/fifo.json" ] && [ -L "$tmp/outlink" ]
check "the symlinks, their target and the FIFO are as they were" $?
[ -z "$(lab_leftovers outputs-$$)" ]
check "nothing left running" $?

# An --out that cannot be written at the end (a folder where a figure goes):
# no JSON is left, and no staging folder.
mkdir -p "$tmp/bad/fig11.png"
# shellcheck disable=SC2086
timeout 60 "$sim" "$paper" $short --set tables.fig9_case=1 --json "$tmp/late.json" --out "$tmp/bad" \
    >"$tmp/stdout" 2>"$tmp/stderr"
rc=$?
[ $rc -eq 1 ] && grep -qF -- "--out $tmp/bad/fig11.png: is a folder; refused" "$tmp/stderr" &&
    [ ! -e "$tmp/late.json" ] && [ -z "$(ls -A "$tmp/bad" | grep -v '^fig11.png$')" ]
check "an --out that fails at the end leaves no JSON and no partial files (exit $rc): $(head -c 200 "$tmp/stderr")" $?
ls "$tmp" | grep -q 'late.json.tmp'
[ $? -ne 0 ]
check "no staged JSON is left" $?
finish
