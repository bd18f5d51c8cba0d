/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Window statistics of segment estimates (Welford). */
#include <errno.h>
#include <math.h>

#include "dsp/dsp_stats.h"

void dsp_stats_reset(struct dsp_stats_acc *a)
{
    a->n = 0;
    a->n_invalid = 0;
    a->mean = 0.0;
    a->m2 = 0.0;
}

void dsp_stats_add(struct dsp_stats_acc *a, double value, int valid)
{
    if (!valid || !isfinite(value)) {
        a->n_invalid++;
        return;
    }
    a->n++;
    double d = value - a->mean;
    a->mean += d / (double)a->n;
    a->m2 += d * (value - a->mean);
}

void dsp_stats_result(const struct dsp_stats_acc *a, struct dsp_stats *ret)
{
    ret->n = a->n;
    ret->n_invalid = a->n_invalid;
    ret->mean = a->n > 0 ? a->mean : NAN;
    ret->std = a->n > 1 ? sqrt(a->m2 / (double)(a->n - 1)) : NAN;
    ret->cov = (a->n > 1 && a->mean != 0.0) ? ret->std / fabs(a->mean) : NAN;
}

int dsp_stats_compute(const double *x, const uint8_t *valid, size_t n, struct dsp_stats *ret)
{
    if (!ret || (n > 0 && !x))
        return -EINVAL;
    struct dsp_stats_acc a;
    dsp_stats_reset(&a);
    for (size_t i = 0; i < n; i++)
        dsp_stats_add(&a, x[i], valid ? valid[i] != 0 : 1);
    dsp_stats_result(&a, ret);
    return 0;
}
