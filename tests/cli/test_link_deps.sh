# The lab's light services link only what they call: ives-road, ives-srm,
# ives-tire and ives-controller carry no CVODE and no ARKODE (the plant's
# integrators), no CSDP and no LAPACK (the offline synthesis), neither as a shared library
# (ldd) nor linked in statically (nm). ives-plant and ives-synth, which do
# call them, are checked the other way, so that the test can tell. Each
# service also carries only its own model (nm).
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"

# links EXE LIB SYMBOL: whether EXE needs the shared LIB or holds SYMBOL
links() {
    ldd "$IVES_BIN/$1" | grep -q "$2" && return 0
    nm "$IVES_BIN/$1" 2>/dev/null | grep -q " [TtU] $3\$"
}

for exe in ives-road ives-srm ives-tire ives-controller; do
    ! links "$exe" libsundials_cvode CVodeCreate; check "$exe does not link CVODE" $?
    ! links "$exe" libsundials_arkode ERKStepCreate; check "$exe does not link ARKODE" $?
    ! links "$exe" libsdp easy_sdp; check "$exe does not link CSDP" $?
    ! links "$exe" liblapack dgeev_; check "$exe does not link LAPACK" $?
done
# Each service carries its own model and no other, and not the reference runner.
for svc in road srm tire controller plant; do
    syms=$(nm "$IVES_BIN/ives-$svc" 2>/dev/null | awk '$2 == "T" { print $3 }')
    echo "$syms" | grep -q "^${svc}_model_create\$"; check "ives-$svc holds its own model" $?
    for other in road srm tire controller plant; do
        [ "$other" = "$svc" ] && continue
        ! echo "$syms" | grep -q "^${other}_model_create\$"; check "ives-$svc holds no $other model" $?
    done
    ! echo "$syms" | grep -q "^sim_run"; check "ives-$svc holds no part of the reference runner" $?
done
links ives-plant libsundials_cvode CVodeCreate; check "ives-plant links CVODE (the check can see it)" $?
links ives-plant libsundials_arkode ERKStepCreate; check "ives-plant links ARKODE (the check can see it)" $?
links ives-synth libsdp easy_sdp; check "ives-synth links CSDP (the check can see it)" $?
links ives-synth liblapack dgeev_; check "ives-synth links LAPACK (the check can see it)" $?
finish
