/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_thermo: node temperature sensors: offset, noise, quantisation (see sim_thermo.h). */
#include "sim/sim_thermo.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "sim/sim_load.h"

#define THERMO_STREAM 0x54484552u /* streams (seed, THERMO_STREAM + node) of sim_rng ("THER") */

void sim_thermo_params_default(struct sim_thermo_params *ret)
{
    ret->offset_c = 0.3;
    ret->noise_c = 0.05;
    ret->lsb_c = 0.01;
}

struct sim_thermo {
    struct sim_thermo_params p;
    int n;
    struct sim_rng rng[SIM_THERMO_MAX_NODES];
    double offset[SIM_THERMO_MAX_NODES];
};

int sim_thermo_new(int nnodes, const struct sim_thermo_params *p, uint64_t seed,
                   struct sim_thermo **ret)
{
    if (!p || !ret || nnodes < 1 || nnodes > SIM_THERMO_MAX_NODES || !(p->offset_c >= 0) ||
        !isfinite(p->offset_c) || !(p->noise_c >= 0) || !isfinite(p->noise_c) || !(p->lsb_c > 0) ||
        !isfinite(p->lsb_c))
        return -EINVAL;
    struct sim_thermo *th = calloc(1, sizeof(*th));
    if (!th)
        return -ENOMEM;
    th->p = *p;
    th->n = nnodes;
    for (int i = 0; i < nnodes; i++) {
        sim_rng_seed(&th->rng[i], seed, THERMO_STREAM + (uint64_t)i);
        th->offset[i] = p->offset_c * (2.0 * sim_rng_uniform(&th->rng[i]) - 1.0);
    }
    *ret = th;
    return 0;
}

struct sim_thermo *sim_thermo_free(struct sim_thermo *th)
{
    free(th);
    return NULL;
}

int sim_thermo_read(struct sim_thermo *th, int node, double true_c, int16_t *ret)
{
    if (!th || !ret || node < 0 || node >= th->n)
        return -EINVAL;
    if (!isfinite(true_c))
        return -EDOM;
    double v = true_c + th->offset[node];
    if (th->p.noise_c > 0)
        v += th->p.noise_c * sim_rng_normal(&th->rng[node]);
    double q = round(v / th->p.lsb_c); /* ties away from zero */
    if (q > INT16_MAX)
        q = INT16_MAX;
    if (q < INT16_MIN + 1) /* INT16_MIN is "unknown" */
        q = INT16_MIN + 1;
    *ret = (int16_t)q;
    return 0;
}

double sim_thermo_offset(const struct sim_thermo *th, int node)
{
    return th && node >= 0 && node < th->n ? th->offset[node] : NAN;
}
