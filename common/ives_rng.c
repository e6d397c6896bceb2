/*
 * ives_rng: xoshiro256** (Blackman and Vigna, 2018), seeded with splitmix64
 * as its authors recommend. Dimensionless.
 */
#include "ives_rng.h"

#include <math.h>

static uint64_t rng_splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void ives_rng_seed(struct ives_rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++)
        r->s[i] = rng_splitmix64(&seed);
}

static uint64_t rng_rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t ives_rng_next(struct ives_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rng_rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rng_rotl(s[3], 45);
    return result;
}

double ives_rng_uniform(struct ives_rng *r)
{
    return (double)(ives_rng_next(r) >> 11) * 0x1.0p-53;
}

double ives_rng_normal(struct ives_rng *r)
{
    /* 1 - u is in (0, 1]: the logarithm stays finite */
    double u1 = 1.0 - ives_rng_uniform(r), u2 = ives_rng_uniform(r);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

double ives_rng_exp(struct ives_rng *r, double mean)
{
    return -mean * log(1.0 - ives_rng_uniform(r));
}
