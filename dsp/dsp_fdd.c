/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* FDD: decomposition of the cross-PSD matrix line by line (LAPACK, column-major, into the
 * workspaces made here: nothing is allocated per line), peaks of the first singular value, MAC.
 * LAPACK's routines are called directly (lapack.h), not through LAPACKE: its column-major
 * _work functions are these same calls, and without it the programs do not load liblapacke and
 * the libtmglib it brings (a shared library less to load at every start of scour-analyze). */
#include <complex.h>
#include <lapack.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_error.h"
#include "dsp/dsp_fdd.h"

struct dsp_fdd {
    struct dsp_fdd_params p;
    double *sv;          /* [nf x nch] */
    double complex *u1;  /* [nf x nch] */
    double *prom;        /* [nf] prominence scratch for dsp_fdd_peaks */
    double complex *a;   /* [nch x nch] column-major work copy */
    double complex *vec; /* [nch x nch] zgesvd U */
    double *w;           /* [nch] eigen / singular values */
    double complex *work;
    double *rwork;
    lapack_int *iwork;
    lapack_int lwork, lrwork, liwork;
};

struct dsp_fdd *dsp_fdd_free(struct dsp_fdd *d)
{
    if (!d)
        return NULL;
    free(d->sv);
    free(d->u1);
    free(d->prom);
    free(d->a);
    free(d->vec);
    free(d->w);
    free(d->work);
    free(d->rwork);
    free(d->iwork);
    free(d);
    return NULL;
}

/* d->a [nch x nch] -> d->w (ascending eigenvalues), eigenvectors in d->a. LAPACK's info. */
static lapack_int zheevd(struct dsp_fdd *d, double complex *work, lapack_int lwork, double *rwork,
                         lapack_int lrwork, lapack_int *iwork, lapack_int liwork)
{
    lapack_int n = (lapack_int)d->p.nch, info = 0;
    LAPACK_zheevd("V", "U", &n, d->a, &n, d->w, work, &lwork, rwork, &lrwork, iwork, &liwork,
                  &info);
    return info;
}

/* d->a [nch x nch] -> d->w (descending singular values), U in d->vec, no V. LAPACK's info. */
static lapack_int zgesvd(struct dsp_fdd *d, double complex *work, lapack_int lwork, double *rwork)
{
    lapack_int n = (lapack_int)d->p.nch, one = 1, info = 0;
    LAPACK_zgesvd("S", "N", &n, &n, d->a, &n, d->w, d->vec, &n, NULL, &one, work, &lwork, rwork,
                  &info);
    return info;
}

/* Workspace query (lwork = -1) for the configured solver. */
static int query_workspace(struct dsp_fdd *d)
{
    lapack_int n = (lapack_int)d->p.nch;
    double complex wq = 0;
    double rq = 0;
    lapack_int iq = 0;
    if (d->p.solver == DSP_FDD_ZHEEVD) {
        if (zheevd(d, &wq, -1, &rq, -1, &iq, -1) != 0)
            return -EINVAL;
        d->lwork = (lapack_int)creal(wq);
        d->lrwork = (lapack_int)rq;
        d->liwork = iq;
    } else {
        if (zgesvd(d, &wq, -1, &rq) != 0)
            return -EINVAL;
        d->lwork = (lapack_int)creal(wq);
        d->lrwork = 5 * n;
        d->liwork = 1;
    }
    if (d->lwork < 1)
        d->lwork = 1;
    if (d->lrwork < 1)
        d->lrwork = 1;
    if (d->liwork < 1)
        d->liwork = 1;
    return 0;
}

int dsp_fdd_new(const struct dsp_fdd_params *p, struct dsp_fdd **ret)
{
    int err = -EINVAL;
    struct dsp_fdd *d = NULL;
    if (!p || !ret || p->nch < 1 || p->nch > DSP_MAX_CH || p->nf < 3 ||
        (p->solver != DSP_FDD_ZHEEVD && p->solver != DSP_FDD_ZGESVD))
        goto fail;
    err = -ENOMEM;
    d = calloc(1, sizeof(*d));
    if (!d)
        goto fail;
    d->p = *p;
    size_t nch = p->nch;
    d->sv = calloc(p->nf * nch, sizeof(double));
    d->u1 = calloc(p->nf * nch, sizeof(double complex));
    d->prom = calloc(p->nf, sizeof(double));
    d->a = calloc(nch * nch, sizeof(double complex));
    d->vec = calloc(nch * nch, sizeof(double complex));
    d->w = calloc(nch, sizeof(double));
    if (!d->sv || !d->u1 || !d->prom || !d->a || !d->vec || !d->w)
        goto fail;
    err = query_workspace(d);
    if (err < 0)
        goto fail;
    err = -ENOMEM;
    d->work = calloc((size_t)d->lwork, sizeof(double complex));
    d->rwork = calloc((size_t)d->lrwork, sizeof(double));
    d->iwork = calloc((size_t)d->liwork, sizeof(lapack_int));
    if (!d->work || !d->rwork || !d->iwork)
        goto fail;
    *ret = d;
    return 0;
fail:
    dsp_fdd_free(d);
    return err;
}

/* Unit norm, largest component real positive. */
static void normalise(double complex *u, size_t n)
{
    double nrm = 0.0, big = -1.0;
    size_t ib = 0;
    for (size_t i = 0; i < n; i++) {
        double m = cabs(u[i]);
        nrm += m * m;
        if (m > big) {
            big = m;
            ib = i;
        }
    }
    if (!(nrm > 0.0))
        return;
    double complex rot = conj(u[ib]) / (big * sqrt(nrm));
    for (size_t i = 0; i < n; i++)
        u[i] *= rot;
    u[ib] = creal(u[ib]);
}

/* One line. The row-major G read as column-major is G^T = conj(G); its vectors are conjugated
 * back. */
static int decompose_line(struct dsp_fdd *d, const double complex *G, double *sv,
                          double complex *u1)
{
    const size_t nch = d->p.nch;
    lapack_int info;
    memcpy(d->a, G, nch * nch * sizeof(double complex));
    if (d->p.solver == DSP_FDD_ZHEEVD) {
        info = zheevd(d, d->work, d->lwork, d->rwork, d->lrwork, d->iwork, d->liwork);
        if (info != 0)
            return info > 0 ? DSP_ESVD : -EINVAL;
        /* ascending eigenvalues; G is PSD, clamp rounding negatives to 0 */
        for (size_t i = 0; i < nch; i++) {
            double e = d->w[nch - 1 - i];
            sv[i] = e > 0.0 ? e : 0.0;
        }
        const double complex *v = d->a + (nch - 1) * nch;
        for (size_t i = 0; i < nch; i++)
            u1[i] = conj(v[i]);
    } else {
        info = zgesvd(d, d->work, d->lwork, d->rwork);
        if (info != 0)
            return info > 0 ? DSP_ESVD : -EINVAL;
        for (size_t i = 0; i < nch; i++) {
            sv[i] = d->w[i];
            u1[i] = conj(d->vec[i]);
        }
    }
    normalise(u1, nch);
    return 0;
}

int dsp_fdd_execute(struct dsp_fdd *d, const double complex *G, size_t lo, size_t hi)
{
    if (!d || !G || lo >= hi || hi > d->p.nf)
        return -EINVAL;
    const size_t nch = d->p.nch;
    int ret = 0;
    for (size_t k = lo; k < hi; k++) {
        int r = decompose_line(d, G + k * nch * nch, d->sv + k * nch, d->u1 + k * nch);
        if (r < 0) {
            ret = r;
            for (size_t i = 0; i < nch; i++) {
                d->sv[k * nch + i] = NAN;
                d->u1[k * nch + i] = NAN;
            }
        }
    }
    return ret;
}

const double *dsp_fdd_sv(const struct dsp_fdd *d)
{
    return d->sv;
}

const double complex *dsp_fdd_u1(const struct dsp_fdd *d)
{
    return d->u1;
}

static double s1_at(const struct dsp_fdd *d, size_t k)
{
    return d->sv[k * d->p.nch];
}

static int is_local_max(const struct dsp_fdd *d, size_t k)
{
    double s = s1_at(d, k);
    return s > s1_at(d, k - 1) && s >= s1_at(d, k + 1) && isfinite(s);
}

/* scipy-style prominence within [lo, hi): from the peak go each way until a higher value or
 * the range end, keep the minimum; the base is the higher of the two minima. */
static double prominence_db(const struct dsp_fdd *d, size_t lo, size_t hi, size_t k)
{
    double s = s1_at(d, k), lmin = s, rmin = s;
    for (size_t j = k; j-- > lo;) {
        double v = s1_at(d, j);
        if (v > s)
            break;
        if (v < lmin)
            lmin = v;
    }
    for (size_t j = k + 1; j < hi; j++) {
        double v = s1_at(d, j);
        if (v > s)
            break;
        if (v < rmin)
            rmin = v;
    }
    double base = lmin > rmin ? lmin : rmin;
    if (!(base > 0.0))
        return INFINITY;
    return 10.0 * log10(s / base);
}

static void fill_peak(const struct dsp_fdd *d, size_t lo, size_t hi, double df, size_t k,
                      struct dsp_peak *ret)
{
    const size_t nch = d->p.nch;
    double a = s1_at(d, k - 1), b = s1_at(d, k), c = s1_at(d, k + 1);
    double delta = 0.0;
    if (a > 0.0 && b > 0.0 && c > 0.0) {
        double la = log(a), lb = log(b), lc = log(c);
        double den = la - 2.0 * lb + lc;
        if (den < 0.0)
            delta = 0.5 * (la - lc) / den;
    }
    if (delta > 0.5)
        delta = 0.5;
    if (delta < -0.5)
        delta = -0.5;
    ret->line = k;
    ret->delta = delta;
    ret->f_hz = ((double)k + delta) * df;
    ret->s1 = b;
    if (nch < 2)
        ret->sv_ratio = NAN;
    else
        ret->sv_ratio = d->sv[k * nch + 1] > 0.0 ? b / d->sv[k * nch + 1] : INFINITY;
    ret->prominence_db = prominence_db(d, lo, hi, k);
}

int dsp_fdd_peak(const struct dsp_fdd *d, size_t lo, size_t hi, double df, struct dsp_peak *ret)
{
    if (!d || !ret || hi > d->p.nf || lo + 3 > hi)
        return -EINVAL;
    size_t best = 0;
    for (size_t k = lo + 1; k + 1 < hi; k++)
        if (is_local_max(d, k) && (best == 0 || s1_at(d, k) > s1_at(d, best)))
            best = k;
    if (best == 0)
        return -ENOENT;
    fill_peak(d, lo, hi, df, best, ret);
    return 0;
}

int dsp_fdd_peaks(struct dsp_fdd *d, size_t lo, size_t hi, double df, size_t min_sep, size_t kmax,
                  struct dsp_peak *ret_peaks)
{
    if (!d || (kmax > 0 && !ret_peaks) || hi > d->p.nf || lo + 3 > hi)
        return -EINVAL;
    double *prom = d->prom;
    for (size_t k = lo; k < hi; k++)
        prom[k] =
            (k > lo && k + 1 < hi && is_local_max(d, k)) ? prominence_db(d, lo, hi, k) : -INFINITY;
    size_t count = 0;
    while (count < kmax) {
        size_t best = 0;
        for (size_t k = lo + 1; k + 1 < hi; k++) {
            if (prom[k] == -INFINITY || (best && prom[k] <= prom[best]))
                continue;
            int near = 0;
            for (size_t i = 0; i < count && !near; i++) {
                size_t l = ret_peaks[i].line;
                near = (k > l ? k - l : l - k) < min_sep;
            }
            if (!near)
                best = k;
        }
        if (best == 0)
            break;
        fill_peak(d, lo, hi, df, best, &ret_peaks[count++]);
        prom[best] = -INFINITY;
    }
    return (int)count;
}

double dsp_mac(const double complex *a, const double complex *b, size_t n)
{
    double complex ab = 0;
    double aa = 0.0, bb = 0.0;
    for (size_t i = 0; i < n; i++) {
        ab += conj(a[i]) * b[i];
        aa += creal(a[i] * conj(a[i]));
        bb += creal(b[i] * conj(b[i]));
    }
    if (!(aa > 0.0) || !(bb > 0.0))
        return NAN;
    double m = creal(ab * conj(ab)) / (aa * bb);
    return m > 1.0 ? 1.0 : m;
}

double dsp_mac_real(const double complex *a, const double *b, size_t n)
{
    double complex ab = 0;
    double aa = 0.0, bb = 0.0;
    for (size_t i = 0; i < n; i++) {
        ab += conj(a[i]) * b[i];
        aa += creal(a[i] * conj(a[i]));
        bb += b[i] * b[i];
    }
    if (!(aa > 0.0) || !(bb > 0.0))
        return NAN;
    double m = creal(ab * conj(ab)) / (aa * bb);
    return m > 1.0 ? 1.0 : m;
}

double dsp_signed_ratio(double complex a, double complex b, double *ret_phase)
{
    if (b == 0 || !isfinite(creal(a)) || !isfinite(cimag(a))) {
        if (ret_phase)
            *ret_phase = NAN;
        return NAN;
    }
    double complex r = a / b;
    double ph = carg(r); /* (-pi, pi] */
    double sign = 1.0;
    if (ph > M_PI / 2) {
        ph -= M_PI;
        sign = -1.0;
    } else if (ph <= -M_PI / 2) {
        ph += M_PI;
        sign = -1.0;
    }
    if (ret_phase)
        *ret_phase = ph;
    return sign * cabs(r);
}
