/* ives_err: error-message helpers shared by every module (see ives_err.h). */
#include "ives_err.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int ives_err_set(struct ives_err *err, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->culprit = 0;
    }
    return -1;
}

int ives_err_prefix(struct ives_err *err, const char *fmt, ...)
{
    if (err) {
        char head[IVES_ERR_LEN];
        char tail[IVES_ERR_LEN];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(head, sizeof head, fmt, ap);
        va_end(ap);
        memcpy(tail, err->msg, sizeof tail);
        tail[sizeof tail - 1] = '\0';
        /* head, then as much of the old message as still fits */
        size_t lh = strnlen(head, sizeof err->msg - 1);
        size_t lt = strnlen(tail, sizeof err->msg - 1 - lh);
        memcpy(err->msg, head, lh);
        memcpy(err->msg + lh, tail, lt);
        err->msg[lh + lt] = '\0';
    }
    return -1;
}

bool ives_finite(double x)
{
    return isfinite(x) != 0;
}
