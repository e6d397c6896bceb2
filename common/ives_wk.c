/*
 * ives_wk: the ISO 2631-1 W_k weighting (ives_wk.h). Units: Hz, s.
 */
#include "ives_wk.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#define WK_F1 0.4
#define WK_F2 100.0
#define WK_F3 12.5
#define WK_F4 12.5
#define WK_Q4 0.63
#define WK_F5 2.37
#define WK_Q5 0.91
#define WK_F6 3.35
#define WK_Q6 0.91

/* A section b(s)/a(s) = (b0 + b1 s + b2 s^2) / (a0 + a1 s + a2 s^2). */
struct wk_analog {
    double b[3], a[3];
};

/* The four sections of W_k, in s. */
static void wk_sections(struct wk_analog sec[4])
{
    const double w1 = 2 * M_PI * WK_F1, w2 = 2 * M_PI * WK_F2, w3 = 2 * M_PI * WK_F3, w4 = 2 * M_PI * WK_F4;
    const double w5 = 2 * M_PI * WK_F5, w6 = 2 * M_PI * WK_F6, q12 = 1.0 / sqrt(2.0);
    sec[0] = (struct wk_analog){{0.0, 0.0, 1.0}, {w1 * w1, w1 / q12, 1.0}};            /* high-pass */
    sec[1] = (struct wk_analog){{w2 * w2, 0.0, 0.0}, {w2 * w2, w2 / q12, 1.0}};        /* low-pass */
    sec[2] = (struct wk_analog){{1.0, 1.0 / w3, 0.0}, {1.0, 1.0 / (WK_Q4 * w4), 1.0 / (w4 * w4)}};
    double k = (w5 / w6) * (w5 / w6);
    sec[3] = (struct wk_analog){{k, k / (WK_Q5 * w5), k / (w5 * w5)}, {1.0, 1.0 / (WK_Q6 * w6), 1.0 / (w6 * w6)}};
}

double ives_wk_gain(double f_hz)
{
    struct wk_analog sec[4];
    wk_sections(sec);
    double complex s = I * 2.0 * M_PI * f_hz, h = 1.0;
    for (int i = 0; i < 4; i++)
        h *= (sec[i].b[0] + sec[i].b[1] * s + sec[i].b[2] * s * s) /
             (sec[i].a[0] + sec[i].a[1] * s + sec[i].a[2] * s * s);
    return cabs(h);
}

/* The bilinear transform s = c (1 - 1/z) / (1 + 1/z), c = 2 / dt. */
static void wk_bilinear(const struct wk_analog *an, double dt_s, struct ives_biquad *d)
{
    const double c = 2.0 / dt_s, c2 = c * c;
    double B0 = an->b[0] + an->b[1] * c + an->b[2] * c2, B1 = 2.0 * an->b[0] - 2.0 * an->b[2] * c2,
           B2 = an->b[0] - an->b[1] * c + an->b[2] * c2;
    double A0 = an->a[0] + an->a[1] * c + an->a[2] * c2, A1 = 2.0 * an->a[0] - 2.0 * an->a[2] * c2,
           A2 = an->a[0] - an->a[1] * c + an->a[2] * c2;
    *d = (struct ives_biquad){.b0 = B0 / A0, .b1 = B1 / A0, .b2 = B2 / A0, .a1 = A1 / A0, .a2 = A2 / A0};
}

void ives_wk_init(struct ives_wk_filter *f, double dt_s)
{
    struct wk_analog sec[4];
    wk_sections(sec);
    memset(f, 0, sizeof *f);
    for (int i = 0; i < 4; i++)
        wk_bilinear(&sec[i], dt_s, &f->sec[i]);
}

double ives_wk_step(struct ives_wk_filter *f, double x)
{
    for (int i = 0; i < 4; i++) {
        struct ives_biquad *q = &f->sec[i];
        double y = q->b0 * x + q->z1;
        q->z1 = q->b1 * x - q->a1 * y + q->z2;
        q->z2 = q->b2 * x - q->a2 * y;
        x = y;
    }
    return x;
}
