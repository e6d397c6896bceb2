# The floors of the source tree (README.md, "Source layout"), checked on the
# #include lines of every C file and on the CMake files of common/:
#   ground    common/*                 includes ground only
#   scenario  common/scenario/*        ground, scenario
#   lab       common/lab/*             ground, scenario, lab, the IDL header, DDS
#   model:x   services/x/x_model.*     ground and its own header only: no DDS,
#                                      no scenario, no other model
#   sim       services/sim/sim_runner* ground, scenario, lab (the in-process
#                                      transport), models, components, sim
#   synth     services/synth/* (lib)   ground, scenario, models, sim, synth
#   component:x services/x/x_service.* (and the recorder's other files)
#                                      ground, scenario, lab, its own model
#                                      and component: no other model
#   exe       the executables' sources anything below them (and
#             services/sim/sim_runs.*, ives-sim's --print-runs)
#   top       tests/, bench/           anything
# Only common/lab/, the services' main.c and the test tools of tests/tools/
# (ives-intruder, a DDS program by nature) include a DDS header.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
cd "$IVES_SOURCE_DIR" || exit 1

# floor_of PATH: the floor of a source file
floor_of() {
    case $1 in
        common/scenario/*) echo scenario ;;
        common/lab/*) echo lab ;;
        common/*/*) echo unknown ;;
        common/*) echo ground ;;
        services/sim/sim_runner.*) echo sim ;;
        services/sim/sim_runs.*) echo exe ;;
        services/synth/synth_main.c) echo exe ;;
        services/synth/*) echo synth ;;
        services/*/main.c | services/*/*_main.c) echo exe ;;
        services/*/*_service.[ch] | services/recorder/*)
            _x=${1#services/}; _x=${_x%%/*}
            echo "component:$_x" ;;
        services/*/*_model.[ch])
            _x=${1#services/}; _x=${_x%%/*}
            [ "$1" = "services/$_x/${_x}_model.c" ] || [ "$1" = "services/$_x/${_x}_model.h" ] &&
                echo "model:$_x" || echo unknown ;;
        tests/* | bench/*) echo top ;;
        *) echo unknown ;;
    esac
}

# allowed FROM TO: whether floor FROM may include a header of floor TO
allowed() {
    case "$1>$2" in
        *">ground" | "top>"* | "exe>"*) return 0 ;;
        "scenario>scenario" | "lab>scenario" | "lab>lab" | "lab>idl" | "lab>dds") return 0 ;;
        "sim>scenario" | "sim>lab" | "sim>model:"* | "sim>component:"* | "sim>sim") return 0 ;;
        "synth>scenario" | "synth>model:"* | "synth>sim" | "synth>synth") return 0 ;;
        "model:"*">model:"*) [ "${1#model:}" = "${2#model:}" ] ;;
        "component:"*">scenario" | "component:"*">lab") return 0 ;;
        "component:"*">model:"* | "component:"*">component:"*) [ "${1#component:}" = "${2#*:}" ] ;;
        *) return 1 ;;
    esac
}

headers=$(git ls-files -co --exclude-standard 'common/*.h' 'services/*.h' 'tests/*.h' 'bench/*.h' 2>/dev/null ||
          find common services tests bench -name '*.h')
sources=$(git ls-files -co --exclude-standard 'common/*.[ch]' 'services/*.[ch]' 'tests/*.[ch]' 'bench/*.[ch]' 2>/dev/null ||
          find common services tests bench -name '*.[ch]')

# the floor of every header, by file name (the names are unique)
for _h in $headers; do
    echo "${_h##*/} $(floor_of "$_h")"
done >"$tmp/floors"
[ "$(cut -d' ' -f1 "$tmp/floors" | sort | uniq -d)" = "" ]
check "header file names are unique" $?

# resolve NAME: the floor of an included header
resolve() {
    case $1 in
        dds/*) echo dds ;;
        ives.h) echo idl ;;
        *) awk -v n="$1" '$1 == n { print $2; found = 1; exit } END { if (!found) print "missing" }' "$tmp/floors" ;;
    esac
}

bad=0
for f in $sources; do
    from=$(floor_of "$f")
    if [ "$from" = unknown ]; then
        echo "  $f: no floor for this path (add it to tests/cli/test_layout.sh and README.md)"
        bad=$((bad + 1))
        continue
    fi
    for inc in $(sed -n -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*["<]([^">]+)[">].*/\1/p' "$f"); do
        case $inc in
            dds/*) ;;
            *.h) grep -q "^[[:space:]]*#[[:space:]]*include[[:space:]]*\"$inc\"" "$f" || continue ;;
        esac
        to=$(resolve "$inc")
        if [ "$to" = dds ]; then
            case $f in
                common/lab/* | services/*/main.c | tests/tools/*.c) ;;
                *) echo "  $f includes $inc: only common/lab/, the services' main.c and tests/tools/ talk DDS"; bad=$((bad + 1)) ;;
            esac
            continue
        fi
        if [ "$to" = missing ]; then
            echo "  $f includes \"$inc\", which is not a header of the tree"
            bad=$((bad + 1))
        elif ! allowed "$from" "$to"; then
            echo "  $f ($from) includes $inc ($to), which its floor may not include"
            bad=$((bad + 1))
        fi
    done
done
check "every #include stays on its floor or below" "$bad"

# No target in common/ puts a services/ folder on its include path.
hits=$(grep -n -v '^[[:space:]]*#' common/CMakeLists.txt common/*/CMakeLists.txt | grep 'services' || true)
[ -n "$hits" ] && echo "$hits"
check "no CMake file in common/ names a services/ folder" "$([ -z "$hits" ]; echo $?)"

# The rules catch what they are meant to: a model that includes the
# scenario, and the ground that includes a model.
allowed "model:road" scenario; check "a model may not include the scenario" "$([ $? -ne 0 ]; echo $?)"
allowed "model:plant" "model:srm"; check "a model may not include another model" "$([ $? -ne 0 ]; echo $?)"
allowed ground "model:road"; check "common/ may not include a model" "$([ $? -ne 0 ]; echo $?)"
allowed scenario lab; check "the scenario may not include the lab" "$([ $? -ne 0 ]; echo $?)"
[ "$(floor_of services/tire/tire_model.c)" = "model:tire" ]; check "tire_model.c is a model" $?
[ "$(resolve road_model.h)" = "model:road" ]; check "road_model.h resolves to the road model" $?
allowed "component:plant" "model:srm"; check "a component may not include another model" "$([ $? -ne 0 ]; echo $?)"
allowed lab "component:plant"; check "the lab may not include a component" "$([ $? -ne 0 ]; echo $?)"
[ "$(floor_of services/plant/plant_service.c)" = "component:plant" ]; check "plant_service.c is a component" $?
finish
