/* ives_test: summary and exit code of a unit-test executable. */
#include "ives_test.h"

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
