/*
 * ives_run_result: the records and RMS values of one run (ives_run_result.h).
 */
#include "ives_run_result.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ives_array.h"

void ives_run_result_init(struct ives_run_result *res, const struct ives_run_spec *spec,
                          const char *controller)
{
    memset(res, 0, sizeof *res);
    res->spec = *spec;
    snprintf(res->controller, sizeof res->controller, "%s", controller ? controller : "none");
}

int ives_run_result_append(struct ives_run_result *res, const struct ives_plant_record *rec, size_t n)
{
    if (n == 0)
        return 0;
    struct ives_plant_record *p =
        ives_array_reserve(res->rec, &res->cap_rec, res->n_rec + n, sizeof *p, 4096);
    if (!p)
        return -1;
    res->rec = p;
    memcpy(res->rec + res->n_rec, rec, n * sizeof *rec);
    res->n_rec += n;
    return 0;
}

void ives_run_result_free(struct ives_run_result *res)
{
    free(res->rec);
    res->rec = NULL;
    res->n_rec = 0;
    res->cap_rec = 0;
}

void ives_run_result_rms_window(const struct ives_scenario *s, const struct ives_run_result *res,
                                size_t *i0, size_t *i1)
{
    /* half a sample of slack so both window ends are included exactly */
    double slack = 0.5 * s->run.substep_us * 1e-6;
    size_t a = 0;
    while (a < res->n_rec && res->rec[a].t_s < s->run.rms_start_s - slack)
        a++;
    size_t b = a;
    while (b < res->n_rec && res->rec[b].t_s <= s->run.rms_end_s + slack)
        b++;
    *i0 = a;
    *i1 = b;
}

int ives_run_result_rms(const struct ives_scenario *s, struct ives_run_result *res,
                        struct ives_err *err)
{
    double sum[4] = {0, 0, 0, 0}, umax = 0.0;
    size_t i0, i1;
    ives_run_result_rms_window(s, res, &i0, &i1);
    size_t n = i1 - i0;
    for (size_t i = i0; i < i1; i++) {
        const struct ives_plant_record *r = &res->rec[i];
        sum[0] += r->sma * r->sma;
        sum[1] += r->ecc * r->ecc;
        sum[2] += r->rs * r->rs;
        sum[3] += r->td * r->td;
        umax = fmax(umax, fabs(r->u_n));
    }
    if (n == 0)
        return ives_err_set(err, "no sample in the RMS window [%g, %g] s", s->run.rms_start_s,
                            s->run.rms_end_s);
    double dn = (double)n;
    res->rms.sma = sqrt(sum[0] / dn);
    res->rms.ecc = sqrt(sum[1] / dn);
    res->rms.rs = sqrt(sum[2] / dn);
    res->rms.td = sqrt(sum[3] / dn);
    res->u_max_abs = umax;
    return 0;
}
