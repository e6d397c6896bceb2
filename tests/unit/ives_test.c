/* ives_test: summary and exit code of a unit-test executable. */
#include "ives_test.h"

#include <stdlib.h>

#include "ives_scenario.h"

int ives_test_failures = 0;
int ives_test_checks = 0;

int ives_test_finish(const char *suite)
{
    printf("%s: %d checks, %d failed\n", suite, ives_test_checks, ives_test_failures);
    if (ives_test_checks == 0) {
        fprintf(stderr, "%s: no checks ran\n", suite);
        return 1;
    }
    return ives_test_failures == 0 ? 0 : 1;
}

const struct ives_scenario *ives_test_defaults(void)
{
    static struct ives_scenario s;
    static int loaded = 0;
    if (!loaded) {
        struct ives_err err;
        /* A failure leaves the zeroed struct, which every model refuses,
         * and counts as a failed check. */
        if (ives_scenario_load(&s, NULL, NULL, 0, &err) < 0) {
            fprintf(stderr, "scenario defaults: %s\n", err.msg);
            ives_test_failures++;
        }
        loaded = 1;
    }
    return &s;
}

char *ives_test_mkdtemp(char *buf, size_t len, const char *stem)
{
    const char *base = getenv("TMPDIR");
    if (!base || !base[0])
        base = "/tmp";
    int n = snprintf(buf, len, "%s/%s-XXXXXX", base, stem);
    if (n < 0 || (size_t)n >= len)
        return NULL;
    return mkdtemp(buf);
}

void ives_test_write_file(const char *path, const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL, "cannot write %s", path);
    if (!f)
        return;
    CHECK(fwrite(text, 1, len, f) == len, "short write %s", path);
    fclose(f);
}
