/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Integer decimation: Blackman-windowed sinc FIR, evaluated only at the kept output samples. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_decim.h"
#include "dsp/dsp_error.h"

struct dsp_decim {
    struct dsp_decim_params p;
    size_t half; /* taps each side of the centre: 32 q */
    double *h;   /* [2 half + 1] */
};

struct dsp_decim *dsp_decim_free(struct dsp_decim *d)
{
    if (!d)
        return NULL;
    free(d->h);
    free(d);
    return NULL;
}

int dsp_decim_new(const struct dsp_decim_params *p, struct dsp_decim **ret)
{
    int err = -EINVAL;
    struct dsp_decim *d = NULL;
    if (!p || !ret || p->nch < 1 || p->nch > DSP_MAX_CH || p->q < 1 || p->q > 64 || p->n_in < p->q)
        goto fail;
    err = -ENOMEM;
    d = calloc(1, sizeof(*d));
    if (!d)
        goto fail;
    d->p = *p;
    d->half = p->q > 1 ? 32 * p->q : 0;
    size_t len = 2 * d->half + 1;
    d->h = malloc(len * sizeof(double));
    if (!d->h)
        goto fail;
    double fc = 0.45 / (double)p->q, sum = 0.0; /* cycles per input sample */
    for (size_t i = 0; i < len; i++) {
        double j = (double)i - (double)d->half;
        double x = 2.0 * M_PI * fc * j;
        double sinc = j == 0.0 ? 1.0 : sin(x) / x;
        double t = len > 1 ? 2.0 * M_PI * (double)i / (double)(len - 1) : 0.0;
        double win = len > 1 ? 0.42 - 0.5 * cos(t) + 0.08 * cos(2.0 * t) : 1.0;
        d->h[i] = sinc * win;
        sum += d->h[i];
    }
    for (size_t i = 0; i < len; i++)
        d->h[i] /= sum; /* unit DC gain */
    *ret = d;
    return 0;
fail:
    dsp_decim_free(d);
    return err;
}

size_t dsp_decim_n_out(const struct dsp_decim *d)
{
    return d->p.n_in / d->p.q;
}

/* Mirror an index into [0, n): -i -> i, n-1+i -> n-1-i. */
static size_t mirror(long i, long n)
{
    while (i < 0 || i >= n) {
        if (i < 0)
            i = -i;
        if (i >= n)
            i = 2 * (n - 1) - i;
    }
    return (size_t)i;
}

int dsp_decim_execute(const struct dsp_decim *d, const double *x, double *ret_y)
{
    if (!d || !x || !ret_y)
        return -EINVAL;
    const size_t nch = d->p.nch, q = d->p.q, nout = d->p.n_in / q, half = d->half;
    const long n = (long)d->p.n_in;
    if (q == 1) {
        memcpy(ret_y, x, nout * nch * sizeof(double));
        return 0;
    }
    for (size_t k = 0; k < nout; k++) {
        double *y = ret_y + k * nch;
        for (size_t c = 0; c < nch; c++)
            y[c] = 0.0;
        long centre = (long)(k * q);
        int interior = centre - (long)half >= 0 && centre + (long)half < n;
        for (size_t i = 0; i <= 2 * half; i++) {
            long src = centre + (long)i - (long)half;
            const double *row = x + (interior ? (size_t)src : mirror(src, n)) * nch;
            double h = d->h[i];
            for (size_t c = 0; c < nch; c++)
                y[c] += h * row[c];
        }
    }
    return 0;
}
