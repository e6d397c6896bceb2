# rms_deviation A.json REF.json: prints the largest relative deviation
# |a - r| / |r| of the "rms" values of ives-sim JSON A from those of REF, with
# the run and key it is at ("4.2e-05 (run 3 sma_wk, 45 values)"). Both must
# hold the same runs in the same order; the count says how many were
# compared, and a different count is printed as an error. Sourced by
# tests/cli/test_accuracy.sh and bench/accuracy.sh.
rms_deviation() {
    awk 'FNR == 1 { f++; r = 0 }
        /"case":/ { r++ }
        /"rms":/ { inrms = 1; next }
        inrms && /}/ { inrms = 0 }
        inrms { k = $1; v = $2; gsub(/[":]/, "", k); gsub(/,/, "", v)
                n[f]++; val[f, n[f]] = v; name[n[f]] = "run " r " " k }
        END {
            if (n[1] != n[2] || n[1] == 0) { printf "error: %d values against %d\n", n[1], n[2]; exit 1 }
            m = 0; at = name[1]
            for (i = 1; i <= n[1]; i++) {
                d = val[1, i] - val[2, i]; if (d < 0) d = -d
                ref = val[2, i] < 0 ? -val[2, i] : val[2, i]
                rel = ref > 0 ? d / ref : (d > 0 ? 1e300 : 0)
                if (rel > m) { m = rel; at = name[i] }
            }
            printf "%.3g (%s, %d values)\n", m, at, n[1]
        }' "$1" "$2"
}
