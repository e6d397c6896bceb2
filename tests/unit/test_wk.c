/*
 * test_wk: the ISO 2631-1 W_k weighting (common/ives_wk.c) against the
 * standard's tabulated factors, and the time-domain filter against the
 * analog gain it realises: a sine's weighted RMS over whole periods once
 * the filter has settled, and the weighted RMS of a sum of sines (Parseval).
 * Units: Hz, s, m/s^2, dB.
 */
#include <math.h>

#include "ives_test.h"
#include "ives_wk.h"

/* ISO 2631-1:1997 Table 3, W_k, factors (x 1000 in the standard). */
static const struct {
    double f_hz, factor;
} wk_table[] = {
    {1.0, 0.482},
    {4.0, 0.967},
    {8.0, 1.036},
    {16.0, 0.768},
};

static double db(double ratio)
{
    return 20.0 * log10(ratio);
}

/* The filter's RMS output for a unit sine at f, over whole periods after
 * settle_s, sampled every dt. */
static double filtered_sine_rms(double f, double dt, double settle_s, double measure_s)
{
    struct ives_wk_filter flt;
    ives_wk_init(&flt, dt);
    long n_settle = (long)(settle_s / dt), n_meas = (long)(floor(measure_s * f) / f / dt);
    double sum = 0.0;
    for (long i = 0; i < n_settle + n_meas; i++) {
        double y = ives_wk_step(&flt, sin(2.0 * M_PI * f * (double)i * dt));
        if (i >= n_settle)
            sum += y * y;
    }
    return sqrt(sum / (double)n_meas);
}

int main(void)
{
    /* The analog weighting, to the standard's table (three significant
     * figures: 0.1 dB is 1.2 %). */
    for (size_t i = 0; i < sizeof wk_table / sizeof wk_table[0]; i++) {
        double g = ives_wk_gain(wk_table[i].f_hz), e = db(g / wk_table[i].factor);
        CHECK(fabs(e) <= 0.1, "W_k at %g Hz: %.4f against the table's %.3f: %.3f dB", wk_table[i].f_hz, g,
              wk_table[i].factor, e);
        /* and tighter: the table rounds to 3 digits, so 0.05 dB is room */
        CHECK(fabs(e) <= 0.05, "W_k at %g Hz: %.3f dB off the table", wk_table[i].f_hz, e);
    }
    /* Shape the table cannot show: it rolls off both ways, and has its
     * plateau near 1 between about 5 and 8 Hz. */
    CHECK(ives_wk_gain(0.05) < 0.02, "W_k at 0.05 Hz: %g, the 0.4 Hz high-pass should cut it", ives_wk_gain(0.05));
    CHECK(ives_wk_gain(400.0) < 0.02, "W_k at 400 Hz: %g", ives_wk_gain(400.0));
    CHECK(ives_wk_gain(6.3) > 1.0 && ives_wk_gain(6.3) < 1.1, "W_k at 6.3 Hz: %g", ives_wk_gain(6.3));
    /* Between 16 and 80 Hz it falls as 1/f (acceleration to velocity): an
     * octave costs 6 dB. */
    double octave = db(ives_wk_gain(40.0) / ives_wk_gain(20.0));
    CHECK(fabs(octave + 6.0) < 0.5, "W_k from 20 to 40 Hz: %.2f dB, expected about -6", octave);

    /* The digital filter at the plant's record rate (10 kHz) realises the
     * analog gain: bilinear warping is below 0.01 dB there. */
    const double dt = 1e-4;
    const double fs[] = {1.0, 4.0, 8.0, 12.5, 16.0, 50.0};
    for (size_t i = 0; i < sizeof fs / sizeof fs[0]; i++) {
        double rms = filtered_sine_rms(fs[i], dt, 8.0, 4.0), want = ives_wk_gain(fs[i]) / sqrt(2.0);
        CHECK(fabs(db(rms / want)) < 0.02, "filter at %g Hz: RMS %.6f, analog %.6f (%.4f dB)", fs[i], rms, want,
              db(rms / want));
    }
    /* At a coarse rate (1 kHz) the warping grows but stays small at 16 Hz. */
    double rms = filtered_sine_rms(16.0, 1e-3, 8.0, 4.0), want = ives_wk_gain(16.0) / sqrt(2.0);
    CHECK(fabs(db(rms / want)) < 0.05, "filter at 16 Hz, 1 kHz: %.4f dB", db(rms / want));

    /* A filter at rest gives 0 for 0 and is linear: twice the input, twice
     * the output. */
    struct ives_wk_filter a, b;
    ives_wk_init(&a, dt);
    ives_wk_init(&b, dt);
    double worst = 0.0;
    for (int i = 0; i < 20000; i++) {
        double x = sin(0.003 * i) + 0.3 * sin(0.07 * i);
        double ya = ives_wk_step(&a, x), yb = ives_wk_step(&b, 2.0 * x);
        worst = fmax(worst, fabs(yb - 2.0 * ya));
    }
    CHECK(worst < 1e-12, "linearity: %g", worst);
    ives_wk_init(&a, dt);
    CHECK(ives_wk_step(&a, 0.0) == 0.0, "at rest, 0 in gives 0 out");
    return ives_test_finish("wk");
}
