/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Seeded normal draws for the decision engine tests: splitmix64 (Steele, Lea & Flood 2014) and
 * the Box-Muller transform. Deterministic across platforms with IEEE doubles and a correctly
 * rounded libm (log, sqrt, cos as in glibc). */
#ifndef TEST_SCD_DECISION_RNG_H
#define TEST_SCD_DECISION_RNG_H

#include <math.h>
#include <stdint.h>

struct trng {
    uint64_t s;
    int have;
    double spare;
};

static inline uint64_t trng_u64(struct trng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* uniform in (0, 1) */
static inline double trng_uniform(struct trng *r)
{
    return ((double)(trng_u64(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static inline double trng_normal(struct trng *r)
{
    if (r->have) {
        r->have = 0;
        return r->spare;
    }
    double u1 = trng_uniform(r), u2 = trng_uniform(r);
    double rad = sqrt(-2.0 * log(u1));
    r->spare = rad * sin(2.0 * M_PI * u2);
    r->have = 1;
    return rad * cos(2.0 * M_PI * u2);
}

static inline void trng_seed(struct trng *r, uint64_t seed)
{
    r->s = seed;
    r->have = 0;
    r->spare = 0.0;
}

#endif
