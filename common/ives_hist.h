/*
 * ives_hist: a latency histogram in integer nanoseconds, fine where
 * latencies are small and coarser as they grow, so that one fixed layout
 * serves wake-up jitter (microseconds) and injected delays (tens of ms):
 *   [0, 1 ms) in 1 us bins, [1, 10 ms) in 10 us, [10, 100 ms) in 100 us,
 *   [100 ms, 1 s) in 1 ms, [1, 10 s) in 10 ms, and one bin beyond.
 * Quantiles are read to within half a bin; count, min, max and mean are
 * exact. Histograms of the same layout merge by adding bins, so that the
 * lab's processes can send theirs to the recorder.
 */
#ifndef IVES_HIST_H
#define IVES_HIST_H

#include <stdint.h>

#define IVES_HIST_BINS 4601

struct ives_hist {
    uint64_t count;
    int64_t min_ns, max_ns;          /* exact; meaningless while count = 0 */
    double sum_ns;
    uint32_t bin[IVES_HIST_BINS];
};

void ives_hist_reset(struct ives_hist *h);
/* Adds one value (a negative one counts in the first bin, and in min). */
void ives_hist_add(struct ives_hist *h, int64_t v_ns);
void ives_hist_merge(struct ives_hist *dst, const struct ives_hist *src);
/* Adds count to bin b (0 <= b < IVES_HIST_BINS), for a histogram sent as
 * its nonzero bins; min, max and sum come separately (ives_hist_set_extremes). */
void ives_hist_add_bin(struct ives_hist *h, int b, uint32_t count);
void ives_hist_set_extremes(struct ives_hist *h, int64_t min_ns, int64_t max_ns, double sum_ns);
/* The bin of a value, and the bounds [lo, hi) of bin b, ns. */
int ives_hist_bin_of(int64_t v_ns);
void ives_hist_bin_bounds(int b, int64_t *lo_ns, int64_t *hi_ns);
/* The q-quantile (0 <= q <= 1) by nearest rank: the middle of the bin that
 * holds it, kept within [min, max]; 0 for an empty histogram. */
int64_t ives_hist_quantile(const struct ives_hist *h, double q);
double ives_hist_mean(const struct ives_hist *h);

#endif
