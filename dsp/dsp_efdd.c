/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* EFDD: SDOF bell around a peak -> inverse FFT -> correlation function -> log decrement. */
#include <complex.h>
#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_efdd.h"
#include "dsp/dsp_error.h"
#include "dsp/dsp_fdd.h"

struct dsp_efdd {
    struct dsp_efdd_params p;
    size_t nf;
    double complex *spec; /* [nf] */
    double *corr;         /* [nfft] */
    fftw_plan plan;
};

struct dsp_efdd *dsp_efdd_free(struct dsp_efdd *e)
{
    if (!e)
        return NULL;
    if (e->plan)
        fftw_destroy_plan(e->plan);
    fftw_free(e->spec);
    fftw_free(e->corr);
    free(e);
    return NULL;
}

int dsp_efdd_new(const struct dsp_efdd_params *p, struct dsp_efdd **ret)
{
    int err = -EINVAL;
    struct dsp_efdd *e = NULL;
    if (!p || !ret || p->nch < 1 || p->nch > DSP_MAX_CH || p->nfft < 16 || p->nfft % 2 ||
        !(p->fs > 0.0) || !(p->mac_threshold >= 0.0 && p->mac_threshold <= 1.0) ||
        p->max_halfwidth < 1 || !(p->r_hi <= 1.0 && p->r_lo > 0.0 && p->r_lo < p->r_hi))
        goto fail;
    err = -ENOMEM;
    e = calloc(1, sizeof(*e));
    if (!e)
        goto fail;
    e->p = *p;
    e->nf = p->nfft / 2 + 1;
    e->spec = fftw_malloc(e->nf * sizeof(double complex));
    e->corr = fftw_malloc(p->nfft * sizeof(double));
    if (!e->spec || !e->corr)
        goto fail;
    e->plan = fftw_plan_dft_c2r_1d((int)p->nfft, e->spec, e->corr, FFTW_ESTIMATE);
    if (!e->plan)
        goto fail;
    *ret = e;
    return 0;
fail:
    dsp_efdd_free(e);
    return err;
}

/* Least-squares slope of y against x. */
static double ls_slope(double sx, double sy, double sxx, double sxy, double n)
{
    double den = n * sxx - sx * sx;
    return den != 0.0 ? (n * sxy - sx * sy) / den : NAN;
}

int dsp_efdd_execute(struct dsp_efdd *e, const double *sv, const double complex *u1, size_t lo,
                     size_t hi, size_t peak, struct dsp_efdd_result *ret)
{
    if (!e || !sv || !u1 || !ret || lo >= hi || hi > e->nf || peak < lo || peak >= hi)
        return -EINVAL;
    const size_t nch = e->p.nch, nfft = e->p.nfft;
    const double complex *up = u1 + peak * nch;
    size_t a = peak, b = peak + 1;
    while (a > lo && peak - (a - 1) <= e->p.max_halfwidth &&
           dsp_mac(u1 + (a - 1) * nch, up, nch) >= e->p.mac_threshold)
        a--;
    while (b < hi && b - peak <= e->p.max_halfwidth &&
           dsp_mac(u1 + b * nch, up, nch) >= e->p.mac_threshold)
        b++;
    ret->line_lo = a;
    ret->line_hi = b;
    ret->zeta = NAN;
    ret->f_hz = NAN;
    ret->n_extrema = 0;
    memset(e->spec, 0, e->nf * sizeof(double complex));
    for (size_t k = a; k < b; k++)
        e->spec[k] = sv[k * nch];
    fftw_execute(e->plan);
    const double *r = e->corr;
    if (!(r[0] > 0.0))
        return -ENOENT;
    /* Walk the correlation up to nfft/2 lags: extrema (parabolic amplitude) and zero crossings
     * while the envelope is between r_lo and r_hi of r[0]. */
    double ex_sx = 0, ex_sy = 0, ex_sxx = 0, ex_sxy = 0;
    double zc_sx = 0, zc_sy = 0, zc_sxx = 0, zc_sxy = 0;
    size_t nex = 0, nzc = 0, iex = 0, izc = 0;
    int started = 0;
    for (size_t t = 1; t + 1 < nfft / 2; t++) {
        double y0 = r[t - 1] / r[0], y1 = r[t] / r[0], y2 = r[t + 1] / r[0];
        if (y1 * y2 < 0.0 || (y1 == 0.0 && y0 * y2 < 0.0)) {
            if (started) {
                double tz = (double)t + y1 / (y1 - y2); /* lag of the crossing, samples */
                double m = (double)izc;
                zc_sx += m, zc_sy += tz, zc_sxx += m * m, zc_sxy += m * tz;
                nzc++;
            }
            izc++;
        }
        int is_ext = (y1 > y0 && y1 >= y2) || (y1 < y0 && y1 <= y2);
        if (!is_ext)
            continue;
        double den = y0 - 2.0 * y1 + y2;
        double d = den != 0.0 ? 0.5 * (y0 - y2) / den : 0.0;
        double amp = fabs(y1 - 0.25 * (y0 - y2) * d);
        if (amp < e->p.r_lo)
            break;
        if (amp <= e->p.r_hi) {
            started = 1;
            double m = (double)iex, ly = log(amp);
            ex_sx += m, ex_sy += ly, ex_sxx += m * m, ex_sxy += m * ly;
            nex++;
        }
        iex++;
    }
    ret->n_extrema = nex;
    if (nex < 3 || nzc < 2)
        return -ENOENT;
    double slope = ls_slope(ex_sx, ex_sy, ex_sxx, ex_sxy, (double)nex); /* per half period */
    double delta = -2.0 * slope;
    if (!(delta > 0.0))
        return -ENOENT;
    double zeta = delta / sqrt(4.0 * M_PI * M_PI + delta * delta);
    double half_period = ls_slope(zc_sx, zc_sy, zc_sxx, zc_sxy, (double)nzc); /* samples */
    if (!(half_period > 0.0))
        return -ENOENT;
    double fd = e->p.fs / (2.0 * half_period);
    ret->zeta = zeta;
    ret->f_hz = fd / sqrt(1.0 - zeta * zeta);
    return 0;
}
