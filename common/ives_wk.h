/*
 * ives_wk: the ISO 2631-1 frequency weighting W_k of vertical whole-body
 * acceleration (seated, z axis), as ISO 2631-1:1997 Annex A and ISO 8041
 * define it: H(s) = H_h(s) H_l(s) H_t(s) H_s(s), with
 *   band-limiting high-pass  H_h = s^2 / (s^2 + w1 s / Q1 + w1^2),  f1 = 0.4 Hz, Q1 = 1/sqrt 2
 *   band-limiting low-pass   H_l = w2^2 / (s^2 + w2 s / Q2 + w2^2), f2 = 100 Hz, Q2 = 1/sqrt 2
 *   acceleration-velocity transition
 *                            H_t = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2),
 *                            f3 = f4 = 12.5 Hz, Q4 = 0.63
 *   upward step              H_s = (1 + s / (Q5 w5) + s^2 / w5^2) / (1 + s / (Q6 w6) + s^2 / w6^2) (w5 / w6)^2,
 *                            f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91,
 * and gain K = 1. The time-domain filter is the same four sections, each
 * mapped by the bilinear transform at the record rate (the warping is below
 * 0.04 % at 100 Hz for 10 kHz). Units: Hz, s, and the weighted signal in the
 * unit of its input (m/s^2).
 */
#ifndef IVES_WK_H
#define IVES_WK_H

/* |W_k(j 2 pi f)|, 1. */
double ives_wk_gain(double f_hz);

/* One second-order section in direct form II transposed. */
struct ives_biquad {
    double b0, b1, b2, a1, a2;
    double z1, z2;
};

struct ives_wk_filter {
    struct ives_biquad sec[4];
};

/* The filter for samples dt_s apart, at rest. */
void ives_wk_init(struct ives_wk_filter *f, double dt_s);
/* The weighted value of the next sample. */
double ives_wk_step(struct ives_wk_filter *f, double x);

#endif
