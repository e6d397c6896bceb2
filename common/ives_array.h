/*
 * ives_array: the one growth rule of the project's dynamic arrays (records,
 * queues, LMI terms): capacity doubled as needed, never shrunk.
 */
#ifndef IVES_ARRAY_H
#define IVES_ARRAY_H

#include <stddef.h>

/* Room for at least need (>= 1) elements of elem bytes in buf, whose
 * capacity is *cap elements. Returns the buffer, moved if it had to grow (to
 * at least `first` elements, doubling), or NULL when out of memory, with buf
 * and *cap unchanged. */
void *ives_array_reserve(void *buf, size_t *cap, size_t need, size_t elem, size_t first);

#endif
