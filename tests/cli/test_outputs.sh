#!/bin/sh
# Outputs go to regular files only (docs/reliability.md, "Inputs"): --json
# pointing at a symlink, at /dev/null or at a FIFO is refused before any run
# by ives-sim, ives-synth --check, ives-sweep-report and the launcher, and
# the symlink and its target are left as they were; --out as a symlink is
# refused; an --out that cannot be written after the runs leaves no JSON
# (nor a staging folder) behind. Issue 14: --json and --out onto one of the
# run's inputs (the scenario, a gains file, a file --out would write) are
# refused by each of them and the inputs left as they were; on a full disk
# the error names the file and ENOSPC, and no --out folder is left.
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

# --- outputs never replace inputs (issue 14) --------------------------------
# A scenario of its own, whose case 4 gains are a copy beside it, named by a
# relative path: --json onto either, by any spelling, is refused before any
# run, naming the input, and both are left as they were.
mkdir "$tmp/in"
sed 's#^gains = \.\./gains/paper-kt.json#gains = kt.json#; s#^gains = \.\./gains/#gains = '"$IVES_SOURCE_DIR"'/deploy/gains/#' \
    "$paper" >"$tmp/in/self.ini"
cp "$IVES_SOURCE_DIR/deploy/gains/paper-kt.json" "$tmp/in/kt.json"
ln "$tmp/in/kt.json" "$tmp/in/hard.json"
sums() { cksum "$tmp/in/self.ini" "$tmp/in/kt.json"; }
before=$(sums)
self="$tmp/in/self.ini"
# shellcheck disable=SC2086
{
check_refused "ives-sim --json onto its scenario" "--json $self: is the run's input scenario file (same file); refused" \
    "$sim" "$self" $short --json "$self"
check_refused "ives-sim --json onto a gains file" "--json $tmp/in/kt.json: is the run's input case4.gains (same file)" \
    "$sim" "$self" $short --json "$tmp/in/kt.json"
check_refused "ives-sim --json onto a hard link of a gains file" "--json $tmp/in/hard.json: is the run's input case4.gains" \
    "$sim" "$self" $short --json "$tmp/in/hard.json"
check_refused "ives-sim --json onto a gains file named by --set" "is the run's input case3.gains (same file as $tmp/in/hard.json)" \
    "$sim" "$self" $short --set "case3.gains=$tmp/in/hard.json" --json "$tmp/in/kt.json"
check_refused "ives-sim --print-scenario --json onto a gains file (the launcher's check)" "is the run's input case4.gains" \
    "$sim" "$self" $short --json "$tmp/in/kt.json" --print-scenario
check_refused "ives-sim --out onto the scenario" "--out $self: is the run's input scenario file" "$sim" "$self" $short --out "$self"
mkdir "$tmp/in/out"
ln "$tmp/in/kt.json" "$tmp/in/out/case4_tau0ms_uemfon.csv"
check_refused "ives-sim --out whose time series would replace a gains file" \
    "--out $tmp/in/out/case4_tau0ms_uemfon.csv: is the run's input case4.gains" "$sim" "$self" $short --out "$tmp/in/out"
check_refused "ives-recorder --json onto its scenario" "--json $self: is the run's input scenario file" \
    "$IVES_BIN/ives-recorder" "$self" $short --json "$self" --domain 231 --run-id outputs-$$
check_refused "ives-lab run --json onto the scenario, before anything starts" \
    "ives-lab: --json $self: is the run's input scenario file" "$lab" run "$self" $short --json "$self" --run-id outputs-$$ --insecure
check_refused "ives-lab run --json onto a gains file, before anything starts" \
    "ives-lab: --json $tmp/in/kt.json: is the run's input case4.gains" \
    "$lab" run "$self" $short --json "$tmp/in/kt.json" --run-id outputs-$$ --insecure
check_refused "ives-lab run --out whose file is a gains file" "is the run's input case4.gains" \
    "$lab" run "$self" $short --out "$tmp/in/out" --run-id outputs-$$ --insecure
check_refused "ives-synth --check G --json G" "--json $tmp/in/kt.json: is the run's input --check gains file" \
    "$IVES_BIN/ives-synth" --check "$tmp/in/kt.json" "$paper" --json "$tmp/in/kt.json"
ln "$tmp/in/kt.json" "$tmp/in/out/ours-kt.json"
check_refused "ives-synth --out whose gains file is the scenario's" "--out $tmp/in/out/ours-kt.json: is the run's input case4.gains" \
    "$IVES_BIN/ives-synth" "$self" --out "$tmp/in/out"
ln "$tmp/in/kt.json" "$tmp/in/out/direct-tau40.json"
check_refused "ives-synth --method direct --out onto its --start file" \
    "--out $tmp/in/out/direct-tau40.json: is the run's input --start file 1" \
    "$IVES_BIN/ives-synth" "$paper" --method direct --tau-ms 40 --start "$tmp/in/out/direct-tau40.json" --out "$tmp/in/out"
check_refused "ives-sweep-report --json onto its results file" "--json $tmp/r.json: is the run's input results file 1" \
    "$IVES_BIN/ives-sweep-report" "$tmp/r.json" --json "$tmp/r.json"
}
[ "$(sums)" = "$before" ] && [ "$(ls -A "$tmp/in/out" | sort | tr '\n' ' ')" = "case4_tau0ms_uemfon.csv direct-tau40.json ours-kt.json " ]
check "the scenario and the gains file are unchanged (cksum), --out holds only what it held" $?
[ -z "$(lab_leftovers outputs-$$)" ]
check "nothing left running" $?

# --- a full disk (issue 14) -------------------------------------------------
# A 64 KiB tmpfs cannot hold the runs' time series: the error names the file
# and ENOSPC, and the --out folder the run created is gone; one that existed
# stays. Only root can mount one.
if [ "$(id -u)" -eq 0 ] && mkdir "$tmp/full" && mount -t tmpfs -o size=64k tmpfs "$tmp/full" 2>/dev/null; then
    # shellcheck disable=SC2086
    {
    check_refused "--out on a full disk names the file and the reason" \
        "$tmp/full/new/out/.partial" "$sim" "$paper" $short --jobs 1 --out "$tmp/full/new/out"
    grep -qF "write failed: No space left on device" "$tmp/refused.err"
    check "... and says No space left on device" $?
    [ -z "$(ls -A "$tmp/full")" ]
    check "no --out folder is left of those the run created" $?
    mkdir "$tmp/full/mine"
    check_refused "--out (existing) on a full disk" "No space left on device" \
        "$sim" "$paper" $short --jobs 1 --out "$tmp/full/mine"
    [ -d "$tmp/full/mine" ] && [ -z "$(ls -A "$tmp/full/mine")" ]
    check "an --out folder that existed stays, empty" $?
    cat /dev/zero >"$tmp/full/fill" 2>/dev/null
    check_refused "--json on a full disk names the file and the reason" \
        "--json $tmp/full/r.json: write failed: No space left on device" "$sim" "$paper" $short --json "$tmp/full/r.json"
    [ ! -e "$tmp/full/r.json" ] && ! ls "$tmp/full" | grep -q 'r.json.tmp'
    check "no JSON, staged or not, is left" $?
    }
    umount "$tmp/full"
else
    echo "skipped: the full-disk checks need root to mount a 64 KiB tmpfs"
fi
finish
