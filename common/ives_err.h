/*
 * ives_err: one error buffer passed down every call that can fail, so the
 * message that reaches the user names the file, line, key and reason of the
 * first failure. No module prints or exits on its own; main() does.
 */
#ifndef IVES_ERR_H
#define IVES_ERR_H

#include <stdbool.h>

#define IVES_ERR_LEN 768

struct ives_err {
    char msg[IVES_ERR_LEN];
    /* whom the failure is owed to, for a layer that has peers (the lab's
     * services: 1 + their enum ives_service); 0: its own */
    int culprit;
};

/* Formats into err->msg (if err is non-NULL), takes the failure for its
 * own (culprit 0) and returns -1, so that `return ives_err_set(err,
 * "...");` reads naturally. */
int ives_err_set(struct ives_err *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Prefixes the existing message with a context string ("road: ..."); the
 * culprit stays. */
int ives_err_prefix(struct ives_err *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* True when x is a finite double (not NaN, not +-Inf). */
bool ives_finite(double x);

#endif
