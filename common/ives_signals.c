/* ives_signals: helpers to read the exchanged road windows and blocks. */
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
    double za, zb;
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

double ives_block_interp(const double *y, int count, double t0_s, double dt_s, double t_s)
{
    int j0, j1;
    double f;
    ives_block_locate(count, t0_s, dt_s, t_s, &j0, &j1, &f);
    return y[j0] + f * (y[j1] - y[j0]);
}

int ives_block_samples(int period_steps, int exchange_us, int substep_us)
{
    return period_steps * (exchange_us / substep_us) + 1;
}
