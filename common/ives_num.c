/* ives_num: decimal numbers only (ives_num.h). */
#include "ives_num.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static int num_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Whether p starts with the word w, in any case, not followed by more of a
 * word ("inf" but not "info"). */
static int num_word(const char *p, const char *w)
{
    size_t n = strlen(w);
    return strncasecmp(p, w, n) == 0 && !isalnum((unsigned char)p[n]) && p[n] != '_';
}

const char *ives_num_refusal(const char *text)
{
    const char *p = text + (*text == '+' || *text == '-');
    if (p[0] == '0' && (p[1] == 'x' || p[1] == 'X'))
        return "is a hexadecimal number; only decimal numbers are read (write it in decimal)";
    if (num_word(p, "inf") || num_word(p, "infinity") || num_word(p, "nan") || strncasecmp(p, "nan(", 4) == 0)
        return "is not a finite number";
    return NULL;
}

int ives_num_scan(const char *text, const char **end, double *v)
{
    *end = text;
    if (ives_num_refusal(text))
        return -1;
    const char *p = text + (*text == '+' || *text == '-');
    size_t digits = 0;
    for (; num_digit(*p); p++)
        digits++;
    if (*p == '.')
        for (p++; num_digit(*p); p++)
            digits++;
    if (digits == 0)
        return -1;
    if (*p == 'e' || *p == 'E') {
        const char *q = p + 1 + (p[1] == '+' || p[1] == '-');
        if (num_digit(*q)) {
            while (num_digit(*q))
                q++;
            p = q;
        }
    }
    /* what was scanned is exactly strtod's decimal form, in the C locale */
    char *e = NULL;
    errno = 0;
    double x = strtod(text, &e);
    if (e != p)
        return -1;
    *v = x;
    *end = p;
    return 0;
}

int ives_num_parse(const char *text, double *v, const char **why)
{
    const char *end = text;
    if (*text == '\0') {
        *why = "is empty";
        return -1;
    }
    const char *refused = ives_num_refusal(text);
    if (refused) {
        *why = refused;
        return -1;
    }
    double x = 0.0;
    if (ives_num_scan(text, &end, &x) < 0 || *end != '\0') {
        *why = "is not a number";
        return -1;
    }
    if (!isfinite(x) || errno == ERANGE) {
        *why = "is not a finite number";
        return -1;
    }
    *v = x;
    return 0;
}
