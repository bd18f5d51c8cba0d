/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_load: xoshiro256+ streams, ziggurat normals, ambient white-noise load. */
#include "sim/sim_load.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

void sim_rng_seed(struct sim_rng *r, uint64_t seed, uint64_t stream)
{
    /* Mix the pair into one splitmix64 start: two rounds so that nearby (seed, stream) pairs
     * land far apart. */
    uint64_t x = seed;
    uint64_t h = splitmix64(&x);
    x = h ^ (stream * 0xd1b54a32d192ed03ull + 0x8cb92ba72f3d8dd7ull);
    splitmix64(&x);
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix64(&x);
    if (!(r->s[0] | r->s[1] | r->s[2] | r->s[3]))
        r->s[0] = 1; /* the all-zero state is the one fixed point */
}

static inline uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t sim_rng_next(struct sim_rng *r)
{
    uint64_t *s = r->s;
    uint64_t res = s[0] + s[3];
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return res;
}

double sim_rng_uniform(struct sim_rng *r)
{
    return (double)(sim_rng_next(r) >> 11) * 0x1.0p-53;
}

/* Ziggurat tables: 256 layers of equal area v under f(x) = exp(-x^2 / 2); x[1] = r is the start
 * of the tail, x[0] = v / f(r) the pseudo-width of the base layer (rectangle plus tail), x[256] =
 * 0. Layer i >= 1 spans heights f(x[i]) .. f(x[i + 1]) and widths 0 .. x[i]. */
#define ZIG_N 256
static const double zig_r = 3.6541528853610088;
static const double zig_v = 4.92867323399e-3;
static double zig_x[ZIG_N + 1];
static double zig_f[ZIG_N + 1];
static pthread_once_t zig_once = PTHREAD_ONCE_INIT;

static void zig_init(void)
{
    double fr = exp(-0.5 * zig_r * zig_r);
    zig_x[0] = zig_v / fr;
    zig_x[1] = zig_r;
    for (int i = 1; i < ZIG_N - 1; i++) {
        double y = exp(-0.5 * zig_x[i] * zig_x[i]) + zig_v / zig_x[i];
        zig_x[i + 1] = y < 1.0 ? sqrt(-2.0 * log(y)) : 0.0;
    }
    zig_x[ZIG_N] = 0.0;
    for (int i = 0; i <= ZIG_N; i++)
        zig_f[i] = exp(-0.5 * zig_x[i] * zig_x[i]);
}

static double zig_tail(struct sim_rng *r)
{
    for (;;) {
        /* (0, 1]: never log(0) */
        double u1 = ((double)(sim_rng_next(r) >> 11) + 1.0) * 0x1.0p-53;
        double u2 = ((double)(sim_rng_next(r) >> 11) + 1.0) * 0x1.0p-53;
        double x = -log(u1) / zig_r;
        double y = -log(u2);
        if (y + y >= x * x)
            return zig_r + x;
    }
}

static inline double zig_normal(struct sim_rng *r)
{
    for (;;) {
        uint64_t w = sim_rng_next(r);
        unsigned i = (unsigned)(w & 0xffu);
        double u = (double)((int64_t)w >> 11) * 0x1.0p-52; /* [-1, 1) from bits 11..63 */
        double z = u * zig_x[i];
        if (fabs(z) < zig_x[i + 1])
            return z;
        if (i == 0)
            return u < 0 ? -zig_tail(r) : zig_tail(r);
        double y = zig_f[i] + sim_rng_uniform(r) * (zig_f[i + 1] - zig_f[i]);
        if (y < exp(-0.5 * z * z))
            return z;
    }
}

double sim_rng_normal(struct sim_rng *r)
{
    pthread_once(&zig_once, zig_init);
    return zig_normal(r);
}

struct sim_ambient {
    int ndofs;
    int *dofs;
    double sigma;
    struct sim_rng *rng; /* [ndofs] */
};

int sim_ambient_new(int ndofs, const int *dofs, double sigma, uint64_t seed,
                    struct sim_ambient **ret)
{
    if (!ret || ndofs < 1 || !dofs || !isfinite(sigma) || !(sigma > 0))
        return -EINVAL;
    for (int d = 0; d < ndofs; d++)
        if (dofs[d] < 0)
            return -EINVAL;
    pthread_once(&zig_once, zig_init);
    struct sim_ambient *a = calloc(1, sizeof(*a));
    if (!a)
        return -ENOMEM;
    a->dofs = malloc((size_t)ndofs * sizeof(int));
    a->rng = malloc((size_t)ndofs * sizeof(struct sim_rng));
    if (!a->dofs || !a->rng) {
        sim_ambient_free(a);
        return -ENOMEM;
    }
    memcpy(a->dofs, dofs, (size_t)ndofs * sizeof(int));
    a->ndofs = ndofs;
    a->sigma = sigma;
    sim_ambient_reseed(a, seed);
    *ret = a;
    return 0;
}

struct sim_ambient *sim_ambient_free(struct sim_ambient *a)
{
    if (!a)
        return NULL;
    free(a->dofs);
    free(a->rng);
    free(a);
    return NULL;
}

void sim_ambient_reseed(struct sim_ambient *a, uint64_t seed)
{
    for (int d = 0; d < a->ndofs; d++)
        sim_rng_seed(&a->rng[d], seed, (uint64_t)a->dofs[d]);
}

int sim_ambient_fill(struct sim_ambient *a, int nsteps, int ld, double *ret)
{
    if (!a || !ret || nsteps < 0 || ld < nsteps)
        return -EINVAL;
    for (int d = 0; d < a->ndofs; d++) {
        struct sim_rng g = a->rng[d];
        double *col = ret + (size_t)d * ld;
        for (int k = 0; k < nsteps; k++)
            col[k] = a->sigma * zig_normal(&g);
        a->rng[d] = g;
    }
    return 0;
}

int sim_ambient_count(const struct sim_ambient *a)
{
    return a->ndofs;
}

const int *sim_ambient_dofs(const struct sim_ambient *a)
{
    return a->dofs;
}
