/*
 * ives_latency: parsing and drawing the injected latency (ives_latency.h).
 */
#include "ives_latency.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ives_num.h"

int ives_latency_parse_jitter(const char *text, int *kind, double *ms, struct ives_err *err)
{
    static const struct {
        const char *name;
        int kind;
    } kinds[] = {{"uniform", IVES_JITTER_UNIFORM}, {"normal", IVES_JITTER_NORMAL}, {"exp", IVES_JITTER_EXP}};
    if (strcmp(text, "none") == 0) {
        *kind = IVES_JITTER_NONE;
        *ms = 0.0;
        return 0;
    }
    const char *colon = strchr(text, ':');
    for (size_t i = 0; colon && i < sizeof kinds / sizeof kinds[0]; i++) {
        if (strlen(kinds[i].name) != (size_t)(colon - text) || strncmp(text, kinds[i].name, strlen(kinds[i].name)) != 0)
            continue;
        double v = 0.0;
        const char *why = NULL;
        if (ives_num_parse(colon + 1, &v, &why) < 0 || !(v > 0.0) || v > 1000.0)
            return ives_err_set(err, "'%s': the %s jitter needs a number of ms in (0, 1000] after the colon%s%s",
                                text, kinds[i].name, why ? "; it " : "", why ? why : "");
        *kind = kinds[i].kind;
        *ms = v;
        return 0;
    }
    return ives_err_set(err, "'%s' is not none, uniform:W, normal:SD or exp:MEAN (ms)", text);
}

int ives_latency_active(const struct ives_link_latency *l, double extra_delay_ms)
{
    return l->delay_ms + extra_delay_ms > 0.0 || l->jitter != IVES_JITTER_NONE || l->loss_pct > 0.0 ||
           l->step_ms > 0.0;
}

double ives_latency_base_ms(const struct ives_link_latency *l, double extra_delay_ms, int64_t t_ns)
{
    return l->delay_ms + extra_delay_ms + (t_ns >= l->step_at_ns ? l->step_ms : 0.0);
}

int64_t ives_latency_draw(const struct ives_link_latency *l, double extra_delay_ms, int64_t t_ns, struct ives_rng *rng)
{
    /* the loss draw first, so that the delay stream does not depend on it */
    if (l->loss_pct > 0.0 && ives_rng_uniform(rng) * 100.0 < l->loss_pct)
        return -1;
    double d = ives_latency_base_ms(l, extra_delay_ms, t_ns);
    switch (l->jitter) {
    case IVES_JITTER_UNIFORM:
        d += l->jitter_ms * ives_rng_uniform(rng);
        break;
    case IVES_JITTER_NORMAL:
        d += l->jitter_ms * ives_rng_normal(rng);
        break;
    case IVES_JITTER_EXP:
        d += ives_rng_exp(rng, l->jitter_ms);
        break;
    default:
        break;
    }
    return d > 0.0 ? (int64_t)llround(d * 1e6) : 0;
}

uint64_t ives_latency_seed(const struct ives_scenario *s, int link, int receiver, uint32_t run_index)
{
    /* distinct streams per (link, receiver, run); ives_rng_seed mixes them */
    return ((uint64_t)(uint32_t)s->road.seed << 32) ^ ((uint64_t)link << 24) ^ ((uint64_t)receiver << 16) ^
           (uint64_t)run_index * 0x9e3779b97f4a7c15ULL;
}
