/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_noise: SNR-scaled white sensor noise and CAN-scale quantisation. */
#include "sim/sim_noise.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "drivers/drv_proto.h"
#include "sim/sim_load.h"

/* Stream keys for sensor noise: far away from any DOF index used by the load streams. */
#define NOISE_STREAM_BASE 0x5e45000000000000ull

struct sim_noise {
    int nch;
    double snr;
    double sigma[SIM_NOISE_MAX_CH];
    struct sim_rng rng[SIM_NOISE_MAX_CH];
};

int sim_noise_new(int nch, double snr, uint64_t seed, struct sim_noise **ret)
{
    if (!ret || nch < 1 || nch > SIM_NOISE_MAX_CH || !isfinite(snr) || snr < 0)
        return -EINVAL;
    struct sim_noise *n = calloc(1, sizeof(*n));
    if (!n)
        return -ENOMEM;
    n->nch = nch;
    n->snr = snr;
    for (int c = 0; c < nch; c++)
        sim_rng_seed(&n->rng[c], seed, NOISE_STREAM_BASE + (uint64_t)c);
    *ret = n;
    return 0;
}

struct sim_noise *sim_noise_free(struct sim_noise *n)
{
    free(n);
    return NULL;
}

int sim_noise_set_rms(struct sim_noise *n, const double *rms)
{
    if (!n || !rms)
        return -EINVAL;
    for (int c = 0; c < n->nch; c++)
        if (!isfinite(rms[c]) || rms[c] < 0)
            return -EINVAL;
    for (int c = 0; c < n->nch; c++)
        n->sigma[c] = n->snr > 0 ? rms[c] / n->snr : 0.0;
    return 0;
}

double sim_noise_sigma(const struct sim_noise *n, int ch)
{
    return (n && ch >= 0 && ch < n->nch) ? n->sigma[ch] : 0.0;
}

int sim_noise_measure(const double *x, long nrows, int nch, double *ret_rms)
{
    if ((!x && nrows > 0) || nrows < 0 || nch < 1 || nch > SIM_NOISE_MAX_CH || !ret_rms)
        return -EINVAL;
    for (int c = 0; c < nch; c++)
        ret_rms[c] = sim_rms(x, nrows, nch, c);
    return 0;
}

int sim_noise_calibrate(struct sim_noise *n, const double *x, long nrows)
{
    double rms[SIM_NOISE_MAX_CH];
    if (!n)
        return -EINVAL;
    int rc = sim_noise_measure(x, nrows, n->nch, rms);
    return rc < 0 ? rc : sim_noise_set_rms(n, rms);
}

void sim_noise_apply(struct sim_noise *n, double *x)
{
    if (!n || n->snr <= 0)
        return;
    for (int c = 0; c < n->nch; c++)
        x[c] += n->sigma[c] * sim_rng_normal(&n->rng[c]);
}

int sim_quantize(const double *x, int nch, double scale, int32_t *raw, double *ret_q)
{
    if (!x || !raw || nch < 0 || !isfinite(scale) || !(scale > 0))
        return -EINVAL;
    int clipped = 0;
    for (int c = 0; c < nch; c++) {
        int rc = drv_proto_quantize(x[c], scale, &raw[c]);
        if (rc < 0)
            return rc;
        clipped += rc;
        if (ret_q)
            ret_q[c] = raw[c] * scale;
    }
    return clipped;
}

double sim_rms(const double *x, long nrows, int ld, int ch)
{
    if (nrows <= 0)
        return 0.0;
    double s = 0;
    for (long i = 0; i < nrows; i++)
        s += x[i * ld + ch] * x[i * ld + ch];
    return sqrt(s / nrows);
}
