/*
 * ives_array: capacity doubling for dynamic arrays (ives_array.h).
 */
#include "ives_array.h"

#include <stdint.h>
#include <stdlib.h>

void *ives_array_reserve(void *buf, size_t *cap, size_t need, size_t elem, size_t first)
{
    if (need <= *cap && buf)
        return buf;
    size_t ncap = *cap ? *cap : (first ? first : 1);
    while (ncap < need) {
        if (ncap > SIZE_MAX / 2 / elem)
            return NULL;
        ncap *= 2;
    }
    void *p = realloc(buf, ncap * elem);
    if (!p)
        return NULL;
    *cap = ncap;
    return p;
}
