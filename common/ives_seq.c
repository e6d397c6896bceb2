/*
 * ives_seq: sequence accounting of one writer's samples (ives_seq.h).
 */
#include "ives_seq.h"

bool ives_seq_take(struct ives_seq *s, uint64_t seq, uint64_t *gap)
{
    uint64_t expected = s->seen || !s->from_first ? s->next : seq;
    if (seq < expected) {
        *gap = 0;
        return false;
    }
    *gap = seq - expected;
    s->next = seq + 1;
    s->seen = true;
    return true;
}
