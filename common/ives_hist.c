/*
 * ives_hist: the latency histogram (ives_hist.h). Units: ns.
 */
#include "ives_hist.h"

#include <math.h>
#include <string.h>

/* The layout: each segment starts where the previous ends. */
static const struct {
    int64_t lo_ns, width_ns;
    int bins;
} hist_segments[] = {
    {0, 1000, 1000},                  /* [0, 1 ms) */
    {1000000, 10000, 900},            /* [1, 10 ms) */
    {10000000, 100000, 900},          /* [10, 100 ms) */
    {100000000, 1000000, 900},        /* [100 ms, 1 s) */
    {1000000000, 10000000, 900},      /* [1, 10 s) */
};
#define HIST_NSEG (int)(sizeof hist_segments / sizeof hist_segments[0])
#define HIST_OVERFLOW (IVES_HIST_BINS - 1)
_Static_assert(1000 + 4 * 900 + 1 == IVES_HIST_BINS, "the segments fill the bins, plus one beyond");

void ives_hist_reset(struct ives_hist *h)
{
    memset(h, 0, sizeof *h);
}

int ives_hist_bin_of(int64_t v_ns)
{
    if (v_ns <= 0)
        return 0;
    int base = 0;
    for (int i = 0; i < HIST_NSEG; i++) {
        int64_t hi = hist_segments[i].lo_ns + hist_segments[i].width_ns * hist_segments[i].bins;
        if (v_ns < hi)
            return base + (int)((v_ns - hist_segments[i].lo_ns) / hist_segments[i].width_ns);
        base += hist_segments[i].bins;
    }
    return HIST_OVERFLOW;
}

void ives_hist_bin_bounds(int b, int64_t *lo_ns, int64_t *hi_ns)
{
    int base = 0;
    for (int i = 0; i < HIST_NSEG; i++) {
        if (b < base + hist_segments[i].bins) {
            *lo_ns = hist_segments[i].lo_ns + (int64_t)(b - base) * hist_segments[i].width_ns;
            *hi_ns = *lo_ns + hist_segments[i].width_ns;
            return;
        }
        base += hist_segments[i].bins;
    }
    *lo_ns = hist_segments[HIST_NSEG - 1].lo_ns +
             hist_segments[HIST_NSEG - 1].width_ns * hist_segments[HIST_NSEG - 1].bins;
    *hi_ns = INT64_MAX;
}

static void hist_extremes(struct ives_hist *h, int64_t lo, int64_t hi)
{
    if (h->count == 0 || lo < h->min_ns)
        h->min_ns = lo;
    if (h->count == 0 || hi > h->max_ns)
        h->max_ns = hi;
}

void ives_hist_add(struct ives_hist *h, int64_t v_ns)
{
    hist_extremes(h, v_ns, v_ns);
    h->count++;
    h->sum_ns += (double)v_ns;
    h->bin[ives_hist_bin_of(v_ns)]++;
}

void ives_hist_merge(struct ives_hist *dst, const struct ives_hist *src)
{
    if (src->count == 0)
        return;
    hist_extremes(dst, src->min_ns, src->max_ns);
    dst->count += src->count;
    dst->sum_ns += src->sum_ns;
    for (int b = 0; b < IVES_HIST_BINS; b++)
        dst->bin[b] += src->bin[b];
}

void ives_hist_add_bin(struct ives_hist *h, int b, uint32_t count)
{
    if (b < 0 || b >= IVES_HIST_BINS)
        return;
    h->bin[b] += count;
    h->count += count;
}

void ives_hist_set_extremes(struct ives_hist *h, int64_t min_ns, int64_t max_ns, double sum_ns)
{
    h->min_ns = min_ns;
    h->max_ns = max_ns;
    h->sum_ns = sum_ns;
}

int64_t ives_hist_quantile(const struct ives_hist *h, double q)
{
    if (h->count == 0)
        return 0;
    if (q <= 0.0)
        return h->min_ns;
    if (q >= 1.0)
        return h->max_ns;
    uint64_t rank = (uint64_t)ceil(q * (double)h->count);
    if (rank < 1)
        rank = 1;
    uint64_t seen = 0;
    for (int b = 0; b < IVES_HIST_BINS; b++) {
        seen += h->bin[b];
        if (seen >= rank) {
            int64_t lo, hi;
            ives_hist_bin_bounds(b, &lo, &hi);
            int64_t mid = b == HIST_OVERFLOW ? lo : lo + (hi - lo) / 2;
            return mid < h->min_ns ? h->min_ns : mid > h->max_ns ? h->max_ns : mid;
        }
    }
    return h->max_ns;
}

double ives_hist_mean(const struct ives_hist *h)
{
    return h->count ? h->sum_ns / (double)h->count : 0.0;
}
