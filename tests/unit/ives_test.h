/* ives_test: a minimal check harness for the unit tests (CTest runs each file). */
#ifndef IVES_TEST_H
#define IVES_TEST_H

#include <stddef.h>
#include <stdio.h>

extern int ives_test_failures;
extern int ives_test_checks;

#define CHECK(cond, ...) do { \
    ives_test_checks++; \
    if (!(cond)) { \
        ives_test_failures++; \
        fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond); \
        fprintf(stderr, __VA_ARGS__); \
        fputc('\n', stderr); \
    } \
} while (0)

/* |a - b| <= tol */
#define CHECK_NEAR(a, b, tol, what) do { \
    double ca_ = (a), cb_ = (b), ct_ = (tol); \
    CHECK(fabs(ca_ - cb_) <= ct_, "%s: %.12g vs %.12g (tol %.3g)", what, ca_, cb_, ct_); \
} while (0)

/* The scenario defaults (ives_scenario.c): the one source of every default value. */
struct ives_scenario;
const struct ives_scenario *ives_test_defaults(void);

/* A new private folder under $TMPDIR (or /tmp) named stem-XXXXXX, into buf;
 * returns buf, or NULL on failure. */
char *ives_test_mkdtemp(char *buf, size_t len, const char *stem);

/* Writes len bytes of text as the whole of path (a failed check if it cannot). */
void ives_test_write_file(const char *path, const char *text, size_t len);

/* Prints the summary line and returns the exit code for main(). */
int ives_test_finish(const char *suite);

#endif
