/*
 * ives_signals: reading the exchanged road windows and blocks, the eq. 22
 * state names, and eq. 9's vertical UEMF from an SRM block's numerators.
 * Units: m, s, N, N*m*rad.
 */
#include "ives_signals.h"

#include <math.h>
#include <stddef.h>

int ives_road_window_elevation(const struct ives_road_window *w, double x_m,
                               double *z_m, struct ives_err *err)
{
    if (w->count < 2 || !(w->dx_m > 0.0))
        return ives_err_set(err, "road window is empty");
    double s = (x_m - w->x0_m) / w->dx_m;
    double last = (double)(w->count - 1);
    if (!(s >= 0.0 && s <= last))
        return ives_err_set(err,
            "road position %.6f m is outside the road window [%.6f, %.6f] m",
            x_m, w->x0_m, w->x0_m + last * w->dx_m);
    int i = (int)floor(s);
    if (i >= w->count - 1)
        i = w->count - 2;
    double f = s - (double)i;
    *z_m = w->z_m[i] + f * (w->z_m[i + 1] - w->z_m[i]);
    return 0;
}

int ives_road_window_slope(const struct ives_road_window *w, double x_m,
                           double *slope, struct ives_err *err)
{
    double za = 0.0, zb = 0.0;
    double h = w->dx_m;
    if (ives_road_window_elevation(w, x_m - h, &za, NULL) < 0 ||
        ives_road_window_elevation(w, x_m + h, &zb, NULL) < 0)
        return ives_err_set(err,
            "road slope at %.6f m needs samples outside the road window [%.6f, %.6f] m",
            x_m, w->x0_m, w->x0_m + (double)(w->count - 1) * w->dx_m);
    *slope = (zb - za) / (2.0 * h);
    return 0;
}

void ives_block_locate(int count, double t0_s, double dt_s, double t_s, int *j0, int *j1,
                       double *frac)
{
    double s = count > 1 && dt_s > 0.0 ? (t_s - t0_s) / dt_s : 0.0;
    /* !(s > 0) also catches a NaN time, which must not reach the cast */
    if (!(s > 0.0)) {
        *j0 = *j1 = 0;
        *frac = 0.0;
    } else if (s >= (double)(count - 1)) {
        *j0 = *j1 = count - 1;
        *frac = 0.0;
    } else {
        *j0 = (int)s;
        *j1 = *j0 + 1;
        *frac = s - (double)*j0;
    }
}

int ives_block_samples(int period_steps, int exchange_us, int substep_us)
{
    return period_steps * (exchange_us / substep_us) + 1;
}

static const char *const signals_state22_names[IVES_NSTATE22] = {
    "zdot_s", "zdot_mr", "zdot_ms", "zdot_ax", "zdot_t",
    "z_ax - z_s", "z_ms - z_mr", "z_ax - z_ms", "z_ax - z_t",
};

const char *ives_state22_name(int i)
{
    return i >= 0 && i < IVES_NSTATE22 ? signals_state22_names[i] : "?";
}

/* cos(beta_k) of eq. 9 exactly, so that the third phase (90 deg) contributes nothing */
static const double signals_cos_beta[IVES_NPHASE] = { 1.0, 0.70710678118654752440, 0.0,
                                                      -0.70710678118654752440 };
/* The gap counts as closed at this fraction of l_g: eq. 9 diverges at 1. */
#define SIGNALS_GAP_CLOSED_FRAC 0.95

int ives_uemf_vertical(const double radial_nm[IVES_NPHASE], double eps_m, double air_gap_m,
                       double *fu_n, double *dfu_deps, struct ives_err *err)
{
    if (!radial_nm || !fu_n)
        return ives_err_set(err, "srm uemf: radial_nm or fu_n is NULL");
    if (!ives_finite(eps_m))
        return ives_err_set(err, "srm uemf: eccentricity eps = %g m is not finite", eps_m);
    if (!ives_finite(air_gap_m) || air_gap_m <= 0.0)
        return ives_err_set(err, "srm uemf: air gap l_g = %g m must be finite and positive",
                            air_gap_m);
    double fu = 0.0, dfu = 0.0;
    for (int k = 0; k < IVES_NPHASE; k++) {
        double n = radial_nm[k];
        if (!ives_finite(n))
            return ives_err_set(err, "srm uemf: radial numerator N_%d = %g N*m*rad is not finite",
                                k, n);
        if (n == 0.0)
            continue;
        double cb = signals_cos_beta[k];
        double e = eps_m * cb;
        if (fabs(e) >= SIGNALS_GAP_CLOSED_FRAC * air_gap_m)
            return ives_err_set(err, "srm uemf: rotor-stator gap closed: phase %d, "
                                "|eps cos beta| = %g m >= %g l_g = %g m (eps = %g m)",
                                k, fabs(e), SIGNALS_GAP_CLOSED_FRAC, SIGNALS_GAP_CLOSED_FRAC * air_gap_m,
                                eps_m);
        double closing = air_gap_m - e;  /* gap under the pole at beta_k + 180 deg */
        double opening = air_gap_m + e;  /* gap under the pole at beta_k */
        fu += (-n / closing + n / opening) * cb;
        dfu += -n * cb * cb / (closing * closing) - n * cb * cb / (opening * opening);
    }
    *fu_n = fu;
    if (dfu_deps)
        *dfu_deps = dfu;
    return 0;
}
