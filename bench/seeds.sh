#!/bin/sh
# Spread of the Table 2 RMS values over road realisations: runs the paper's
# scenario with road seeds 1..N (default 8) and prints a Markdown table of
# SMA and ECC per case, then the mean and the min..max range (docs/results.md).
# Usage: bench/seeds.sh [BUILD_DIR] [N]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}
n=${2:-8}
sim="$build/bin/ives-sim"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

extract() { # FILE -> "sma1 ecc1 sma2 ecc2 ..." (ECC in 1e-5 m)
    awk '/"case":/ { gsub(/[^0-9]/, "", $2); c = $2 }
         $1 == "\"sma\":" { v = $2; gsub(/,/, "", v); s[c] = v }
         $1 == "\"ecc\":" { v = $2; gsub(/,/, "", v); e[c] = v * 1e5 }
         END { for (i = 1; i <= 4; i++) printf "%.4f %.4f ", s[i], e[i]; printf "\n" }' "$1"
}

echo "| road.seed | case 1 SMA | case 1 ECC | case 2 SMA | case 2 ECC | case 3 SMA | case 3 ECC | case 4 SMA | case 4 ECC |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
: >"$tmp/all"
i=1
while [ "$i" -le "$n" ]; do
    "$sim" "$root/deploy/scenarios/paper.ini" --set road.seed=$i --set tables.table3_cases= \
        --set tables.fig9_case=0 --json "$tmp/r.json" >/dev/null
    vals=$(extract "$tmp/r.json")
    echo "$vals" >>"$tmp/all"
    echo "| $i | $(echo "$vals" | sed 's/ *$//; s/ / | /g') |"
    i=$((i + 1))
done
awk '{ for (j = 1; j <= NF; j++) { s[j] += $j; if (NR == 1 || $j < lo[j]) lo[j] = $j; if (NR == 1 || $j > hi[j]) hi[j] = $j } }
     END { printf "| mean |"; for (j = 1; j <= 8; j++) printf " %.4f |", s[j] / NR; printf "\n";
           printf "| range |"; for (j = 1; j <= 8; j++) printf " %.3f..%.3f |", lo[j], hi[j]; printf "\n" }' "$tmp/all"
echo
echo "SMA in m/s², ECC in 1e-5 m, RMS over 1-2 s."
