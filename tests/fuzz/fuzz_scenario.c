/*
 * fuzz_scenario: the scenario loader (common/ives_config.c through
 * ives_scenario_load_text) with --set overrides, from one input: the INI
 * text, then, after a line "@@", one override per line (at most 8). What
 * loads is also listed as a run would (ives_scenario_runs) and printed as
 * --print-scenario prints it, into memory. Nothing is written to a file;
 * the loader only stat()s the paths a scenario names.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ives_scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_MAX_SETS 8

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* an exact copy, without a terminating NUL: a read past the end is caught */
    char *text = malloc(size ? size : 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    size_t ini_len = size;
    char *sets_text = NULL;
    for (size_t i = 0; i + 4 <= size; i++) {
        if (memcmp(text + i, "\n@@\n", 4) == 0) {
            ini_len = i + 1;
            sets_text = malloc(size - (i + 4) + 1);
            if (sets_text) {
                memcpy(sets_text, text + i + 4, size - (i + 4));
                sets_text[size - (i + 4)] = '\0';
            }
            break;
        }
    }
    const char *sets[FUZZ_MAX_SETS];
    int n_sets = 0;
    for (char *p = sets_text, *save = NULL, *tok = p ? strtok_r(p, "\n", &save) : NULL;
         tok && n_sets < FUZZ_MAX_SETS; tok = strtok_r(NULL, "\n", &save))
        sets[n_sets++] = tok;

    static struct ives_scenario s;
    struct ives_err err = {{0}, 0};
    if (ives_scenario_load_text(&s, "fuzz.ini", text, ini_len, sets, n_sets, &err) == 0) {
        static struct ives_run_spec runs[IVES_MAX_RUNS];
        (void)ives_scenario_runs(&s, runs, IVES_MAX_RUNS, &err);
        char *dump = NULL;
        size_t dump_len = 0;
        FILE *fp = open_memstream(&dump, &dump_len);
        if (fp) {
            cfg_dump(ives_scenario_table(), &s, s.origins, fp);
            fclose(fp);
        }
        free(dump);
        ives_scenario_free(&s);
    }
    free(sets_text);
    free(text);
    return 0;
}
