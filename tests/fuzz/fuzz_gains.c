/*
 * fuzz_gains: the gains JSON loader (common/scenario/ives_gains.c, through
 * ives_gains_parse_text: what ives_gains_load does with the file's bytes).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ives_gains.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* an exact copy, without a terminating NUL: a read past the end is caught */
    char *text = malloc(size ? size : 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    struct controller_gains g;
    struct ives_err err = {{0}, 0};
    (void)ives_gains_parse_text("fuzz.json", text, size, &g, &err);
    free(text);
    return 0;
}
