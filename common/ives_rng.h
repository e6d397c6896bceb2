/*
 * ives_rng: a small, fast, seedable pseudo-random generator (xoshiro256**,
 * seeded through splitmix64) for the lab's latency injection, so that a run
 * draws the same delays and losses from the same seed on any machine.
 */
#ifndef IVES_RNG_H
#define IVES_RNG_H

#include <stdint.h>

struct ives_rng {
    uint64_t s[4];
};

/* Seeds from any 64-bit value (distinct seeds give independent streams). */
void ives_rng_seed(struct ives_rng *r, uint64_t seed);
uint64_t ives_rng_next(struct ives_rng *r);
/* Uniform in [0, 1), 53 bits. */
double ives_rng_uniform(struct ives_rng *r);
/* Standard normal (Box-Muller on two uniforms). */
double ives_rng_normal(struct ives_rng *r);
/* Exponential with the given mean. */
double ives_rng_exp(struct ives_rng *r, double mean);

#endif
