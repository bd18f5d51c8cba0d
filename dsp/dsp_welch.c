/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Welch cross-PSD matrix: one r2c FFT per channel and block (one FFTW "many" plan over the
 * channels), then the upper triangle of X X^H accumulated per line, the lower filled by symmetry.
 */
#include <complex.h>
#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_error.h"
#include "dsp/dsp_welch.h"

struct dsp_welch {
    struct dsp_welch_params p;
    size_t nf;
    double *win;          /* [nperseg] */
    double *buf;          /* [nch x nfft], zero beyond nperseg */
    double complex *spec; /* [nf x nch], channel interleaved */
    fftw_plan plan;
    double scale; /* 1 / (fs * sum w^2) */
};

struct dsp_welch *dsp_welch_free(struct dsp_welch *w)
{
    if (!w)
        return NULL;
    if (w->plan)
        fftw_destroy_plan(w->plan);
    fftw_free(w->buf);
    fftw_free(w->spec);
    free(w->win);
    free(w);
    return NULL;
}

int dsp_welch_new(const struct dsp_welch_params *p, struct dsp_welch **ret)
{
    int err = -EINVAL;
    struct dsp_welch *w = NULL;
    if (!p || !ret || !(p->fs > 0.0) || !isfinite(p->fs) || p->nch < 1 || p->nch > DSP_MAX_CH ||
        p->nperseg < 8 || p->noverlap >= p->nperseg || p->nfft < p->nperseg || p->nfft % 2 ||
        p->nfft > (1u << 24))
        goto fail;
    err = -ENOMEM;
    w = calloc(1, sizeof(*w));
    if (!w)
        goto fail;
    w->p = *p;
    w->nf = p->nfft / 2 + 1;
    w->win = malloc(p->nperseg * sizeof(double));
    w->buf = fftw_malloc(p->nch * p->nfft * sizeof(double));
    w->spec = fftw_malloc(w->nf * p->nch * sizeof(double complex));
    if (!w->win || !w->buf || !w->spec)
        goto fail;
    err = dsp_window_fill(p->window, p->nperseg, w->win);
    if (err < 0)
        goto fail;
    double s2 = 0.0;
    for (size_t i = 0; i < p->nperseg; i++)
        s2 += w->win[i] * w->win[i];
    w->scale = 1.0 / (p->fs * s2);
    memset(w->buf, 0, p->nch * p->nfft * sizeof(double));
    int n = (int)p->nfft;
    /* input: channel c at buf + c*nfft (stride 1); output: line k of channel c at spec[k*nch+c]. */
    w->plan = fftw_plan_many_dft_r2c(1, &n, (int)p->nch, w->buf, NULL, 1, n, w->spec, NULL,
                                     (int)p->nch, 1, FFTW_ESTIMATE | FFTW_PRESERVE_INPUT);
    err = -ENOMEM;
    if (!w->plan)
        goto fail;
    memset(w->buf, 0, p->nch * p->nfft * sizeof(double));
    *ret = w;
    return 0;
fail:
    dsp_welch_free(w);
    return err;
}

size_t dsp_welch_nf(const struct dsp_welch *w)
{
    return w->nf;
}

double dsp_welch_df(const struct dsp_welch *w)
{
    return w->p.fs / (double)w->p.nfft;
}

size_t dsp_welch_nblocks(const struct dsp_welch *w, size_t n)
{
    if (n < w->p.nperseg)
        return 0;
    return (n - w->p.nperseg) / (w->p.nperseg - w->p.noverlap) + 1;
}

/* Copies block rows [r0, r0 + nperseg) into buf (mean-removed, windowed). 0 if any sample is
 * non-finite or masked. */
static int load_block(struct dsp_welch *w, const double *x, const uint8_t *valid, size_t r0)
{
    const size_t nch = w->p.nch, L = w->p.nperseg, nfft = w->p.nfft;
    if (valid) {
        for (size_t r = r0; r < r0 + L; r++)
            if (!valid[r])
                return 0;
    }
    for (size_t c = 0; c < nch; c++) {
        double *b = w->buf + c * nfft;
        double sum = 0.0;
        for (size_t r = 0; r < L; r++) {
            double v = x[(r0 + r) * nch + c];
            if (!isfinite(v))
                return 0;
            b[r] = v;
            sum += v;
        }
        double mean = w->p.detrend_mean ? sum / (double)L : 0.0;
        for (size_t r = 0; r < L; r++)
            b[r] = (b[r] - mean) * w->win[r];
    }
    return 1;
}

int dsp_welch_execute(struct dsp_welch *w, const double *x, size_t n, const uint8_t *valid,
                      double complex *ret_G)
{
    return w ? dsp_welch_execute_lines(w, x, n, valid, 0, w->nf, ret_G) : -EINVAL;
}

int dsp_welch_execute_lines(struct dsp_welch *w, const double *x, size_t n, const uint8_t *valid,
                            size_t lo, size_t hi, double complex *ret_G)
{
    struct dsp_welch_range r = {lo, hi};
    return dsp_welch_execute_ranges(w, x, n, valid, &r, 1, ret_G);
}

static int ranges_ok(const struct dsp_welch_range *r, size_t nr, size_t nf)
{
    if (!r || nr == 0)
        return 0;
    for (size_t a = 0; a < nr; a++) {
        if (r[a].lo >= r[a].hi || r[a].hi > nf)
            return 0;
        for (size_t b = 0; b < a; b++)
            if (r[a].lo < r[b].hi && r[b].lo < r[a].hi)
                return 0;
    }
    return 1;
}

/* G[k] += X X^H (upper triangle) for lines [lo, hi) of the block in spec. */
static void accumulate(const struct dsp_welch *w, size_t lo, size_t hi, double complex *ret_G)
{
    const size_t nch = w->p.nch;
    for (size_t k = lo; k < hi; k++) {
        const double complex *X = w->spec + k * nch;
        double complex *G = ret_G + k * nch * nch;
        for (size_t i = 0; i < nch; i++) {
            double complex xi = X[i];
            for (size_t j = i; j < nch; j++)
                G[i * nch + j] += xi * conj(X[j]);
        }
    }
}

/* Scales the sums of lines [lo, hi) over used blocks to the density; fills the lower triangle. */
static void finish(const struct dsp_welch *w, size_t lo, size_t hi, size_t used,
                   double complex *ret_G)
{
    const size_t nch = w->p.nch, nf = w->nf;
    for (size_t k = lo; k < hi; k++) {
        int edge = k == 0 || k == nf - 1;
        double s = w->scale * (edge ? 1.0 : 2.0) / (double)used;
        double complex *G = ret_G + k * nch * nch;
        for (size_t i = 0; i < nch; i++) {
            G[i * nch + i] = creal(G[i * nch + i]) * s;
            for (size_t j = i + 1; j < nch; j++) {
                G[i * nch + j] *= s;
                G[j * nch + i] = conj(G[i * nch + j]);
            }
        }
    }
}

int dsp_welch_execute_ranges(struct dsp_welch *w, const double *x, size_t n, const uint8_t *valid,
                             const struct dsp_welch_range *r, size_t nr, double complex *ret_G)
{
    if (!w || !x || !ret_G || n < w->p.nperseg || !ranges_ok(r, nr, w->nf))
        return -EINVAL;
    const size_t nch = w->p.nch, step = w->p.nperseg - w->p.noverlap;
    const size_t nb = dsp_welch_nblocks(w, n);
    size_t used = 0;
    for (size_t b = 0; b < nb; b++) {
        if (!load_block(w, x, valid, b * step))
            continue;
        fftw_execute(w->plan);
        if (used == 0)
            for (size_t q = 0; q < nr; q++)
                memset(ret_G + r[q].lo * nch * nch, 0,
                       (r[q].hi - r[q].lo) * nch * nch * sizeof(double complex));
        used++;
        for (size_t q = 0; q < nr; q++)
            accumulate(w, r[q].lo, r[q].hi, ret_G);
    }
    if (used == 0)
        return 0;
    for (size_t q = 0; q < nr; q++)
        finish(w, r[q].lo, r[q].hi, used, ret_G);
    return (int)used;
}
