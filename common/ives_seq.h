/*
 * ives_seq: one writer's sequence numbers as a reader sees them. Every
 * sample carries its writer's count (0, 1, 2, ...); a number skipped is a
 * sample lost, and a number at or below the highest one seen is a sample
 * that came late (or twice). No units: counts.
 */
#ifndef IVES_SEQ_H
#define IVES_SEQ_H

#include <stdbool.h>
#include <stdint.h>

struct ives_seq {
    bool from_first;   /* count gaps from the first number seen, not from 0 */
    bool seen;
    uint64_t next;     /* one past the highest number seen */
};

/* Accounts seq. Returns true when it is new (above every number seen), with
 * *gap the numbers skipped just before it; false when it is late, with
 * *gap = 0 and the highest number kept. Zeroed state counts from 0. */
bool ives_seq_take(struct ives_seq *s, uint64_t seq, uint64_t *gap);

#endif
