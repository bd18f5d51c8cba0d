/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_envcomp: environmental compensation (see scd_envcomp.h for the model). */
#include "daemon/lib/scd_envcomp.h"
#include "daemon/lib/scd_envcomp_state.h"

#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LDA (SCD_ENVCOMP_MAX_TRAIN + SCD_ENVCOMP_MAX_X)
_Static_assert(SCD_ENVCOMP_MAX_X == SCD_ENVCOMP_MAX_NODES * SCD_ENVCOMP_MAX_TAU, "features");

int scd_envcomp_params_check(const struct scd_envcomp_params *p)
{
    if (!p)
        return -EINVAL;
    if (p->mode < SCD_ENVCOMP_OFF || p->mode > SCD_ENVCOMP_AUTO)
        return -EINVAL;
    if (p->n_nodes > SCD_ENVCOMP_MAX_NODES || p->n_tau < 1 || p->n_tau > SCD_ENVCOMP_MAX_TAU)
        return -EINVAL;
    for (unsigned t = 0; t < p->n_tau; t++)
        if (!(p->tau_s[t] >= 0.0) || !isfinite(p->tau_s[t]))
            return -EINVAL;
    if (!(p->dt_s > 0.0) || !isfinite(p->dt_s))
        return -EINVAL;
    if (p->train_windows < 2 || p->train_windows > SCD_ENVCOMP_MAX_TRAIN || p->min_per_param < 1)
        return -EINVAL;
    if (!(p->min_span_c >= 0.0) || !(p->ridge >= 0.0) || !(p->range_margin_c >= 0.0) ||
        !(p->range_margin_rel >= 0.0) || !isfinite(p->min_span_c) || !isfinite(p->ridge) ||
        !isfinite(p->range_margin_c) || !isfinite(p->range_margin_rel))
        return -EINVAL;
    if (!isfinite(p->temp_min_c) || !isfinite(p->temp_max_c) || !(p->temp_min_c < p->temp_max_c))
        return -EINVAL;
    if (p->stuck_windows < 2 || !(p->stuck_tol_c >= 0.0) || !isfinite(p->stuck_tol_c))
        return -EINVAL;
    if (!(p->max_leverage_ratio >= 0.0) || !isfinite(p->max_leverage_ratio))
        return -EINVAL;
    if (p->mean_windows > SCD_ENVCOMP_MAX_MEAN || p->refit_windows < 1)
        return -EINVAL;
    return 0;
}

int scd_envcomp_new(const struct scd_envcomp_params *p, struct scd_envcomp **ret)
{
    int r = ret ? scd_envcomp_params_check(p) : -EINVAL;
    if (r < 0)
        return r;
    struct scd_envcomp *e = calloc(1, sizeof(*e));
    if (!e)
        return -ENOMEM;
    e->p = *p;
    e->rows = calloc(SCD_ENVCOMP_MAX_TRAIN, sizeof(e->rows[0]));
    e->rows_tmp = calloc(SCD_ENVCOMP_MAX_TRAIN, sizeof(e->rows[0]));
    e->a = calloc((size_t)LDA * SCD_ENVCOMP_MAX_X, sizeof(double));
    e->bm = calloc((size_t)LDA * SCD_ENVCOMP_NY, sizeof(double));
    double wq = 0.0;
    int info = -1;
    if (e->rows && e->rows_tmp && e->a && e->bm)
        info = LAPACKE_dgels_work(LAPACK_COL_MAJOR, 'N', LDA, SCD_ENVCOMP_MAX_X, SCD_ENVCOMP_NY,
                                  e->a, LDA, e->bm, LDA, &wq, -1);
    if (info == 0) {
        e->lwork = (int)wq + 1;
        e->work = malloc((size_t)e->lwork * sizeof(double));
    }
    if (!e->work) {
        scd_envcomp_free(e);
        return -ENOMEM;
    }
    *ret = e;
    return 0;
}

struct scd_envcomp *scd_envcomp_free(struct scd_envcomp *e)
{
    if (e) {
        free(e->rows);
        free(e->rows_tmp);
        free(e->a);
        free(e->bm);
        free(e->work);
        free(e);
    }
    return NULL;
}

void scd_envcomp_reset(struct scd_envcomp *e)
{
    e->n_rows = 0;
    e->n_fit = 0;
    e->have_last = false;
    e->trained = false;
    e->model_mode = SCD_ENVCOMP_OFF;
    e->used = 0;
    e->alt_used = 0;
    memset(e->fit, 0, sizeof(e->fit));
}

int scd_envcomp_set_params(struct scd_envcomp *e, const struct scd_envcomp_params *p)
{
    int r = scd_envcomp_params_check(p);
    if (r < 0)
        return r;
    bool restart = p->mode != e->p.mode || p->n_nodes != e->p.n_nodes || p->n_tau != e->p.n_tau ||
                   p->dt_s != e->p.dt_s || p->train_windows != e->p.train_windows ||
                   p->mean_windows != e->p.mean_windows;
    for (unsigned k = 0; k < p->n_tau; k++)
        restart = restart || p->tau_s[k] != e->p.tau_s[k];
    e->p = *p;
    if (restart) {
        scd_envcomp_reset(e);
        memset(e->have_filt, 0, sizeof(e->have_filt));
        memset(e->have_lfilt, 0, sizeof(e->have_lfilt));
        memset(e->ring, 0, sizeof(e->ring));
    }
    e->alt_used = 0;
    return restart ? 1 : 0;
}

/* Training rows kept while no fit is possible yet (the newest): enough for the training and
 * for the overfitting guard with every feature, at most SCD_ENVCOMP_MAX_TRAIN. */
static unsigned row_cap(const struct scd_envcomp_params *p)
{
    unsigned nx = p->n_nodes * p->n_tau > 2 ? p->n_nodes * p->n_tau : 2;
    unsigned need = p->min_per_param * (nx + 1);
    unsigned cap = p->train_windows > need ? p->train_windows : need;
    return cap < SCD_ENVCOMP_MAX_TRAIN ? cap : SCD_ENVCOMP_MAX_TRAIN;
}

/* ---- node checks and filters ---- */

/* The first-order low-pass filters of one input (time constants tau_s, 0 = the value itself)
 * after steps windows: filt[n_tau] starts at the first value (*have false). */
static void filters_step(const struct scd_envcomp_params *p, double v, uint64_t steps, double *filt,
                         bool *have)
{
    for (unsigned k = 0; k < p->n_tau; k++) {
        double a = p->tau_s[k] > 0.0 ? -expm1(-p->dt_s * (double)steps / p->tau_s[k]) : 1.0;
        filt[k] = *have ? filt[k] + a * (v - filt[k]) : v;
    }
    *have = true;
}

static void step_nodes(struct scd_envcomp *e, const struct scd_envcomp_input *in, uint64_t steps)
{
    const struct scd_envcomp_params *p = &e->p;
    for (unsigned i = 0; i < p->n_nodes; i++) {
        double t = in->temp_c ? in->temp_c[i] : NAN;
        unsigned fl = 0;
        if (!isfinite(t)) {
            fl = SCD_ENVCOMP_NODE_MISSING;
        } else if (t < p->temp_min_c || t > p->temp_max_c) {
            fl = SCD_ENVCOMP_NODE_ABSURD;
        } else {
            if (e->have_ref[i] && fabs(t - e->stuck_ref[i]) <= p->stuck_tol_c) {
                if (e->stuck_run[i] < UINT32_MAX)
                    e->stuck_run[i]++;
            } else {
                e->stuck_ref[i] = t;
                e->stuck_run[i] = 1;
                e->have_ref[i] = true;
            }
            if (e->stuck_run[i] >= p->stuck_windows)
                fl = SCD_ENVCOMP_NODE_STUCK;
            /* the filters follow every plausible reading (a stuck one too: it is what the node
             * says; the flag keeps it out of the model) */
            filters_step(p, t, steps, e->filt[i], &e->have_filt[i]);
        }
        e->flags[i] = fl;
    }
}

static unsigned trusted_now(const struct scd_envcomp *e)
{
    unsigned m = 0;
    for (unsigned i = 0; i < e->p.n_nodes; i++)
        if (e->flags[i] == 0 && e->have_filt[i])
            m |= 1u << i;
    return m;
}

/* x[MAX_X]: the nodes' filtered temperatures; raw[2]: ln f2, ln f3 of the window; lf[MAX_LF]:
 * them filtered (NaN without the window's value), steps the ln f filters. */
static void features_of(struct scd_envcomp *e, const struct scd_envcomp_input *in, uint64_t steps,
                        double *x, double *raw, double *lf)
{
    for (unsigned i = 0; i < e->p.n_nodes; i++)
        for (unsigned k = 0; k < e->p.n_tau; k++)
            x[i * e->p.n_tau + k] = e->have_filt[i] ? e->filt[i][k] : NAN;
    raw[0] = in->f2_hz > 0.0 && isfinite(in->f2_hz) ? log(in->f2_hz) : NAN;
    raw[1] = in->f3_hz > 0.0 && isfinite(in->f3_hz) ? log(in->f3_hz) : NAN;
    for (unsigned j = 0; j < SCD_ENVCOMP_MAX_LF; j++)
        lf[j] = NAN;
    for (unsigned q = 0; q < 2; q++) {
        if (!isfinite(raw[q]))
            continue;
        filters_step(&e->p, raw[q], steps, e->lfilt[q], &e->have_lfilt[q]);
        for (unsigned k = 0; k < e->p.n_tau; k++)
            lf[q * e->p.n_tau + k] = e->lfilt[q][k];
    }
}

static double feat_of_row(const struct scd_envcomp_row *r, enum scd_envcomp_mode mode, int j)
{
    return mode == SCD_ENVCOMP_OUTPUT_ONLY ? r->lf[j] : r->x[j];
}

/* ---- fitting ---- */

/* h = |R^-T z|^2 (scd_envcomp.h, joint range); rinv [p x p] row-major upper. */
static double leverage_of(const double *rinv, unsigned p, const double *z)
{
    double h = 0.0;
    for (unsigned k = 0; k < p; k++) {
        double w = 0.0;
        for (unsigned i = 0; i <= k; i++)
            w += rinv[i * p + k] * z[i];
        h += w * w;
    }
    return h;
}

int scd_envcomp_fit_rows(struct scd_envcomp *e, enum scd_envcomp_mode mode, const int *feat,
                         unsigned nf, unsigned n, struct scd_envcomp_fit *fit)
{
    if (nf > SCD_ENVCOMP_MAX_X || n < 2 || n > e->n_rows)
        return -EINVAL;
    struct scd_envcomp_fit f[SCD_ENVCOMP_NY];
    memset(f, 0, sizeof(f));
    scd_envcomp_mean_ranges(e, mode, feat, nf, n, &f[0]);
    /* features with spread; their means, scatters and ranges */
    unsigned p = 0;
    for (unsigned j = 0; j < nf; j++) {
        double s = 0.0, lo = INFINITY, hi = -INFINITY;
        for (unsigned r = 0; r < n; r++) {
            double v = feat_of_row(&e->rows[r], mode, feat[j]);
            if (!isfinite(v))
                return -EINVAL;
            s += v;
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
        double m = s / n, ss = 0.0;
        for (unsigned r = 0; r < n; r++) {
            double d = feat_of_row(&e->rows[r], mode, feat[j]) - m;
            ss += d * d;
        }
        double sd = sqrt(ss / (n - 1));
        if (!(sd > 1e-12 * fmax(1.0, fabs(m))))
            continue; /* constant: nothing to learn from it */
        f[0].feat[p] = feat[j];
        f[0].xbar[p] = m;
        f[0].xsd[p] = sd;
        f[0].xmin[p] = lo;
        f[0].xmax[p] = hi;
        p++;
    }
    if (n < e->p.min_per_param * (p + 1) || n < p + 2)
        return -EDOM;
    double ybar[SCD_ENVCOMP_NY], tss[SCD_ENVCOMP_NY];
    for (int q = 0; q < SCD_ENVCOMP_NY; q++) {
        double s = 0.0, ss = 0.0;
        for (unsigned r = 0; r < n; r++)
            s += e->rows[r].y[q];
        ybar[q] = s / n;
        for (unsigned r = 0; r < n; r++)
            ss += (e->rows[r].y[q] - ybar[q]) * (e->rows[r].y[q] - ybar[q]);
        tss[q] = ss;
    }
    double rss[SCD_ENVCOMP_NY] = {0.0, 0.0};
    double bz[SCD_ENVCOMP_NY][SCD_ENVCOMP_MAX_X] = {{0}};
    double rinv[SCD_ENVCOMP_MAX_X * SCD_ENVCOMP_MAX_X] = {0}; /* column-major, upper */
    if (p > 0) {
        double lambda = e->p.ridge * n;
        unsigned m = n + (lambda > 0.0 ? p : 0);
        for (unsigned j = 0; j < p; j++) {
            double *col = e->a + (size_t)j * LDA;
            for (unsigned r = 0; r < n; r++)
                col[r] =
                    (feat_of_row(&e->rows[r], mode, f[0].feat[j]) - f[0].xbar[j]) / f[0].xsd[j];
            for (unsigned r = n; r < m; r++)
                col[r] = r - n == j ? sqrt(lambda) : 0.0;
        }
        for (int q = 0; q < SCD_ENVCOMP_NY; q++) {
            double *col = e->bm + (size_t)q * LDA;
            for (unsigned r = 0; r < n; r++)
                col[r] = e->rows[r].y[q] - ybar[q];
            for (unsigned r = n; r < m; r++)
                col[r] = 0.0;
        }
        int info = LAPACKE_dgels_work(LAPACK_COL_MAJOR, 'N', (int)m, (int)p, SCD_ENVCOMP_NY, e->a,
                                      LDA, e->bm, LDA, e->work, e->lwork);
        if (info != 0)
            return info > 0 ? -EDOM : -EINVAL; /* info > 0: R singular (rank deficient) */
        for (unsigned j = 0; j < p; j++)
            for (unsigned i = 0; i <= j; i++)
                rinv[i + j * SCD_ENVCOMP_MAX_X] = e->a[i + (size_t)j * LDA];
        info = LAPACKE_dtrtri(LAPACK_COL_MAJOR, 'U', 'N', (int)p, rinv, SCD_ENVCOMP_MAX_X);
        if (info != 0)
            return info > 0 ? -EDOM : -EINVAL;
        for (int q = 0; q < SCD_ENVCOMP_NY; q++)
            for (unsigned j = 0; j < p; j++)
                bz[q][j] = e->bm[j + (size_t)q * LDA];
        for (unsigned i = 0; i < p; i++)
            for (unsigned j = 0; j < p; j++)
                f[0].rinv[i * p + j] = j >= i ? rinv[i + j * SCD_ENVCOMP_MAX_X] : 0.0;
        for (unsigned r = 0; r < n; r++) {
            double z[SCD_ENVCOMP_MAX_X];
            for (unsigned j = 0; j < p; j++)
                z[j] = (feat_of_row(&e->rows[r], mode, f[0].feat[j]) - f[0].xbar[j]) / f[0].xsd[j];
            f[0].lev_max = fmax(f[0].lev_max, leverage_of(f[0].rinv, p, z));
        }
    }
    for (int q = 0; q < SCD_ENVCOMP_NY; q++) {
        for (unsigned r = 0; r < n; r++) {
            double pr = 0.0;
            for (unsigned j = 0; j < p; j++)
                pr += bz[q][j] * (feat_of_row(&e->rows[r], mode, f[0].feat[j]) - f[0].xbar[j]) /
                      f[0].xsd[j];
            double res = e->rows[r].y[q] - ybar[q] - pr;
            rss[q] += res * res;
        }
    }
    for (int q = 0; q < SCD_ENVCOMP_NY; q++) {
        if (q > 0)
            memcpy(&f[q], &f[0], sizeof(f[0]));
        f[q].p = p;
        f[q].df = n - p - 1;
        f[q].ybar = ybar[q];
        double s2 = rss[q] / f[q].df;
        f[q].sigma = sqrt(s2);
        f[q].r2 = tss[q] > 0.0 ? 1.0 - rss[q] / tss[q] : 0.0;
        /* cov (scaled units) = s2 Rinv Rinv^T */
        for (unsigned i = 0; i < p; i++)
            for (unsigned j = 0; j < p; j++) {
                double s = 0.0;
                for (unsigned k = (i > j ? i : j); k < p; k++)
                    s += rinv[i + k * SCD_ENVCOMP_MAX_X] * rinv[j + k * SCD_ENVCOMP_MAX_X];
                f[q].cov[i * p + j] = s2 * s;
            }
        for (unsigned j = 0; j < p; j++) {
            f[q].b[j] = bz[q][j] / f[q].xsd[j];
            f[q].b_se[j] = sqrt(f[q].cov[j * p + j]) / f[q].xsd[j];
        }
    }
    memcpy(fit, f, sizeof(f));
    return 0;
}

unsigned scd_envcomp_feature_list(const struct scd_envcomp *e, enum scd_envcomp_mode mode,
                                  unsigned nodes, int *feat)
{
    unsigned nf = 0;
    if (mode == SCD_ENVCOMP_OUTPUT_ONLY) {
        for (unsigned j = 0; j < 2 * e->p.n_tau; j++)
            feat[nf++] = (int)j;
        return nf;
    }
    for (unsigned i = 0; i < e->p.n_nodes; i++)
        if (nodes & (1u << i))
            for (unsigned k = 0; k < e->p.n_tau; k++)
                feat[nf++] = (int)(i * e->p.n_tau + k);
    return nf;
}

/* Nodes trusted in every row and now, spanning min_span_c. */
static unsigned covariate_nodes(const struct scd_envcomp *e)
{
    unsigned m = trusted_now(e);
    for (unsigned r = 0; r < e->n_rows; r++)
        m &= e->rows[r].trust;
    for (unsigned i = 0; i < e->p.n_nodes; i++) {
        if (!(m & (1u << i)))
            continue;
        double span = 0.0;
        for (unsigned k = 0; k < e->p.n_tau; k++) {
            double lo = INFINITY, hi = -INFINITY;
            for (unsigned r = 0; r < e->n_rows; r++) {
                lo = fmin(lo, e->rows[r].x[i * e->p.n_tau + k]);
                hi = fmax(hi, e->rows[r].x[i * e->p.n_tau + k]);
            }
            span = fmax(span, hi - lo);
        }
        if (!(span >= e->p.min_span_c) || span == 0.0)
            m &= ~(1u << i);
    }
    return m;
}

static bool rows_have_f23(const struct scd_envcomp *e)
{
    for (unsigned r = 0; r < e->n_rows; r++)
        for (unsigned j = 0; j < 2 * e->p.n_tau; j++)
            if (!isfinite(e->rows[r].lf[j]))
                return false;
    return e->n_rows > 0;
}

static bool try_fit(struct scd_envcomp *e)
{
    int feat[SCD_ENVCOMP_MAX_X];
    enum scd_envcomp_mode want = e->p.mode;
    if (want == SCD_ENVCOMP_COVARIATES || want == SCD_ENVCOMP_AUTO) {
        unsigned nodes = covariate_nodes(e);
        if (nodes) {
            unsigned nf = scd_envcomp_feature_list(e, SCD_ENVCOMP_COVARIATES, nodes, feat);
            if (scd_envcomp_fit_rows(e, SCD_ENVCOMP_COVARIATES, feat, nf, e->n_rows, e->fit) == 0) {
                e->model_mode = SCD_ENVCOMP_COVARIATES;
                e->used = nodes;
                return true;
            }
        }
    }
    if ((want == SCD_ENVCOMP_OUTPUT_ONLY || want == SCD_ENVCOMP_AUTO) && rows_have_f23(e)) {
        unsigned nf = scd_envcomp_feature_list(e, SCD_ENVCOMP_OUTPUT_ONLY, 0, feat);
        if (scd_envcomp_fit_rows(e, SCD_ENVCOMP_OUTPUT_ONLY, feat, nf, e->n_rows, e->fit) == 0) {
            e->model_mode = SCD_ENVCOMP_OUTPUT_ONLY;
            e->used = 0;
            return true;
        }
    }
    return false;
}

/* ---- prediction ---- */

static void predict(const struct scd_envcomp *e, const struct scd_envcomp_fit *fit, const double *x,
                    const double *lf, const double *dm, struct scd_envcomp_output *ret)
{
    bool oo = e->model_mode == SCD_ENVCOMP_OUTPUT_ONLY;
    double margin = oo ? e->p.range_margin_rel : e->p.range_margin_c;
    const struct scd_envcomp_fit *f0 = &fit[0];
    double z[SCD_ENVCOMP_MAX_X] = {0};
    for (unsigned j = 0; j < f0->p; j++) {
        double v = oo ? lf[f0->feat[j]] : x[f0->feat[j]];
        if (!isfinite(v)) {
            ret->status = SCD_ENVCOMP_ST_NO_INPUT;
            return;
        }
        if (v < f0->xmin[j] - margin || v > f0->xmax[j] + margin) {
            ret->status = SCD_ENVCOMP_ST_OUTSIDE_RANGE;
            ret->outside_feature = f0->feat[j];
            return;
        }
        z[j] = (v - f0->xbar[j]) / f0->xsd[j];
    }
    for (unsigned sg = 0; sg < SCD_ENVCOMP_NSIG; sg++)
        if (isfinite(dm[sg]) && isfinite(f0->mmin[sg]) &&
            (dm[sg] < f0->mmin[sg] - margin || dm[sg] > f0->mmax[sg] + margin)) {
            ret->status = SCD_ENVCOMP_ST_OUTSIDE_RANGE;
            ret->outside_feature = SCD_ENVCOMP_FEATURE_MEAN(sg);
            return;
        }
    ret->leverage = leverage_of(f0->rinv, f0->p, z);
    ret->leverage_max = f0->lev_max;
    if (e->p.max_leverage_ratio > 0.0 && f0->p > 0 &&
        ret->leverage > e->p.max_leverage_ratio * f0->lev_max) {
        ret->status = SCD_ENVCOMP_ST_OUTSIDE_RANGE;
        ret->outside_feature = SCD_ENVCOMP_FEATURE_JOINT;
        return;
    }
    ret->status = SCD_ENVCOMP_ST_COMPENSATED;
    unsigned n = f0->df + f0->p + 1;
    for (int q = 0; q < SCD_ENVCOMP_NY; q++) {
        const struct scd_envcomp_fit *f = &fit[q];
        double pr = 0.0, v = f->sigma * f->sigma / n;
        for (unsigned j = 0; j < f->p; j++) {
            pr += f->b[j] * f->xsd[j] * z[j];
            for (unsigned k = 0; k < f->p; k++)
                v += z[j] * f->cov[j * f->p + k] * z[k];
        }
        ret->pred[q] = pr;
        ret->pred_se[q] = sqrt(v);
    }
}

/* A training row of the window: its features, daily means, y and trusted nodes. */
static void row_fill(const struct scd_envcomp *e, const struct scd_envcomp_input *in,
                     const double *x, const double *lf, const double *dm, struct scd_envcomp_row *r)
{
    r->seq = in->seq;
    memcpy(r->x, x, sizeof(r->x));
    memcpy(r->lf, lf, sizeof(r->lf));
    memcpy(r->y, in->y, sizeof(r->y));
    memcpy(r->dm, dm, sizeof(r->dm));
    r->trust = trusted_now(e);
}

int scd_envcomp_execute(struct scd_envcomp *e, const struct scd_envcomp_input *in,
                        struct scd_envcomp_output *ret)
{
    if (!e || !in || !ret || (e->have_seq && in->seq <= e->last_seq))
        return -EINVAL;
    memset(ret, 0, sizeof(*ret));
    ret->outside_feature = -1;
    ret->leverage = NAN;
    ret->leverage_max = NAN;
    uint64_t steps = e->have_seq ? in->seq - e->last_seq : 1;
    e->have_seq = true;
    e->last_seq = in->seq;
    step_nodes(e, in, steps);
    double x[SCD_ENVCOMP_MAX_X], raw[2], lf[SCD_ENVCOMP_MAX_LF], dm[SCD_ENVCOMP_NSIG];
    features_of(e, in, steps, x, raw, lf);
    scd_envcomp_step_means(e, in, raw, dm);
    e->have_last = false;
    if (e->p.mode == SCD_ENVCOMP_OFF) {
        ret->status = SCD_ENVCOMP_ST_OFF;
        return 0;
    }
    if (!e->trained) {
        ret->status = SCD_ENVCOMP_ST_TRAINING;
        if (in->train && isfinite(in->y[0]) && isfinite(in->y[1])) {
            if (e->n_rows == row_cap(&e->p)) { /* still no fit: keep the newest */
                memmove(e->rows, e->rows + 1, (e->n_rows - 1) * sizeof(e->rows[0]));
                e->n_rows--;
            }
            row_fill(e, in, x, lf, dm, &e->rows[e->n_rows++]);
            if (e->n_rows >= e->p.train_windows && try_fit(e)) {
                e->trained = true;
                e->n_fit = e->n_rows;
                e->alt_used = 0;
                ret->fitted_now = true;
            }
        }
        ret->n_train = e->n_rows;
        if (!e->trained)
            return 0;
    }
    ret->n_train = e->n_rows;
    ret->mode = e->model_mode;
    const struct scd_envcomp_fit *fit = e->fit;
    if (e->model_mode == SCD_ENVCOMP_COVARIATES) {
        unsigned avail = e->used & trusted_now(e);
        if (!avail) {
            ret->status = SCD_ENVCOMP_ST_NO_INPUT;
            return 0;
        }
        if (avail == e->used) {
            e->alt_used = 0;
        } else { /* a node of the model went bad: the model without it */
            if (e->alt_used != avail) {
                int feat[SCD_ENVCOMP_MAX_X];
                unsigned nf = scd_envcomp_feature_list(e, SCD_ENVCOMP_COVARIATES, avail, feat);
                if (scd_envcomp_fit_rows(e, SCD_ENVCOMP_COVARIATES, feat, nf, e->n_fit, e->alt) <
                    0) {
                    ret->status = SCD_ENVCOMP_ST_NO_INPUT;
                    return 0;
                }
                e->alt_used = avail;
                ret->fitted_now = true;
            }
            fit = e->alt;
        }
    }
    predict(e, fit, x, lf, dm, ret);
    /* the window, for scd_envcomp_learn: with every input of the model (all its nodes trusted) */
    bool all_in = e->model_mode == SCD_ENVCOMP_COVARIATES ? fit == e->fit
                                                          : isfinite(raw[0]) && isfinite(raw[1]);
    if (!ret->fitted_now && in->train && isfinite(in->y[0]) && isfinite(in->y[1]) && all_in &&
        (ret->status == SCD_ENVCOMP_ST_COMPENSATED ||
         ret->status == SCD_ENVCOMP_ST_OUTSIDE_RANGE)) {
        row_fill(e, in, x, lf, dm, &e->last);
        e->have_last = true;
        e->last_status = ret->status;
    }
    return 0;
}
