/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_road: ISO 8608 sum-of-cosines road profile. */
#include "sim/sim_road.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "sim/sim_load.h"

#define ROAD_STREAM 0x70ad000000000000ull

struct sim_road {
    int ncos;
    double *amp, *k, *phase; /* [ncos]: amplitude (m), 2 pi n (rad/m), phase (rad) */
};

void sim_road_params_default(struct sim_road_params *ret)
{
    ret->gd_n0 = 16e-6;
    ret->n0 = 0.1;
    ret->waviness = 2.0;
    ret->n_min = 0.01;
    ret->n_max = 10.0;
    ret->ncos = 400;
}

int sim_road_class_gd(char cls, double *ret_gd)
{
    if (cls >= 'a' && cls <= 'h')
        cls = (char)(cls - 'a' + 'A');
    if (cls < 'A' || cls > 'H' || !ret_gd)
        return -EINVAL;
    *ret_gd = 16e-6 * pow(4.0, cls - 'A');
    return 0;
}

int sim_road_new(const struct sim_road_params *p, uint64_t seed, struct sim_road **ret)
{
    if (!ret || !p || !isfinite(p->gd_n0) || p->gd_n0 < 0 || !(p->n0 > 0) ||
        !isfinite(p->waviness) || !(p->n_min > 0) || !(p->n_max > p->n_min) ||
        !isfinite(p->n_max) || p->ncos < 1 || p->ncos > 100000)
        return -EINVAL;
    struct sim_road *r = calloc(1, sizeof(*r));
    if (!r)
        return -ENOMEM;
    r->ncos = p->ncos;
    r->amp = malloc(p->ncos * sizeof(double));
    r->k = malloc(p->ncos * sizeof(double));
    r->phase = malloc(p->ncos * sizeof(double));
    if (!r->amp || !r->k || !r->phase) {
        sim_road_free(r);
        return -ENOMEM;
    }
    struct sim_rng g;
    sim_rng_seed(&g, seed, ROAD_STREAM);
    double l0 = log(p->n_min), dl = (log(p->n_max) - l0) / p->ncos;
    for (int i = 0; i < p->ncos; i++) {
        double lo = exp(l0 + i * dl), hi = exp(l0 + (i + 1) * dl);
        double n = lo + (hi - lo) * sim_rng_uniform(&g);
        double gd = p->gd_n0 * pow(n / p->n0, -p->waviness);
        r->amp[i] = sqrt(2.0 * gd * (hi - lo));
        r->k[i] = 2.0 * M_PI * n;
        r->phase[i] = 2.0 * M_PI * sim_rng_uniform(&g);
    }
    *ret = r;
    return 0;
}

struct sim_road *sim_road_free(struct sim_road *r)
{
    if (!r)
        return NULL;
    free(r->amp), free(r->k), free(r->phase);
    free(r);
    return NULL;
}

double sim_road_height(const struct sim_road *r, double x)
{
    double s = 0;
    for (int i = 0; i < r->ncos; i++)
        s += r->amp[i] * cos(r->k[i] * x + r->phase[i]);
    return s;
}

double sim_road_variance(const struct sim_road *r)
{
    double s = 0;
    for (int i = 0; i < r->ncos; i++)
        s += 0.5 * r->amp[i] * r->amp[i];
    return s;
}
