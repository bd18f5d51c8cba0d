/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_eigen: lowest modes of the banded bridge model with LAPACKE (see sim_eigen.h). */
#include "sim/sim_eigen.h"

#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SUBSPACE_TOL     SIM_EIGEN_TOL_DEFAULT
#define SUBSPACE_MAXITER 500

struct sim_eigen {
    int n, kd, nmodes;
    enum sim_eigen_method method;
    double *ab, *bb; /* banded copies [(kd + 1) n] (dsbgvx overwrites them) */
    double *q;       /* [n n] dsbgvx's reduction matrix */
    double *a, *b;   /* dense [n n] (dsygvd) */
    double *w;       /* [n] eigenvalues */
    double *z;       /* [n nmodes] eigenvectors (banded path) */
    double *phi;     /* [n nmodes] output */
    double *work;
    lapack_int *iwork, *ifail;
    lapack_int lwork, liwork;
    /* subspace iteration */
    int p;                 /* block size */
    int have_start;        /* x holds the previous solve's block */
    double *kf;            /* [(kd + 1) n] Cholesky factor of K */
    double *x, *y, *t;     /* [n p] block, M x, K^-1 M x */
    double *kr, *mr;       /* [p p] reduced matrices */
    double *lam, *lam_old; /* [p] */
    double *rx, *mrx;      /* [n] horizontal rigid translation r and M r (sway selection) */
    double tol;            /* convergence of the eigenvalues (SUBSPACE_TOL) */
};

int sim_eigen_set_tol(struct sim_eigen *e, double tol)
{
    if (!e || !(tol >= SUBSPACE_TOL) || !(tol <= 1e-6))
        return -EINVAL;
    e->tol = tol;
    return 0;
}

void sim_rayleigh_fit(double zeta, double w1, double w2, double *ret_a0, double *ret_a1)
{
    *ret_a0 = 2.0 * zeta * w1 * w2 / (w1 + w2);
    *ret_a1 = 2.0 * zeta / (w1 + w2);
}

int sim_eigen_new(int n, int kd, int nmodes, enum sim_eigen_method method, struct sim_eigen **ret)
{
    if (n < 1 || kd < 0 || kd >= n || nmodes < 1 || nmodes > SIM_EIGEN_MAX_MODES || nmodes > n ||
        (method != SIM_EIGEN_BANDED && method != SIM_EIGEN_DENSE && method != SIM_EIGEN_SUBSPACE) ||
        !ret)
        return -EINVAL;
    struct sim_eigen *e = calloc(1, sizeof(*e));
    if (!e)
        return -ENOMEM;
    e->n = n;
    e->kd = kd;
    e->nmodes = nmodes;
    e->method = method;
    e->tol = SUBSPACE_TOL;
    size_t nn = (size_t)n * (size_t)n;
    e->w = calloc((size_t)n, sizeof(double));
    e->phi = calloc((size_t)n * (size_t)nmodes, sizeof(double));
    e->rx = calloc((size_t)n, sizeof(double));
    e->mrx = calloc((size_t)n, sizeof(double));
    if (!e->w || !e->phi || !e->rx || !e->mrx)
        goto nomem;
    if (method == SIM_EIGEN_BANDED) {
        size_t band = (size_t)(kd + 1) * (size_t)n;
        e->ab = calloc(band, sizeof(double));
        e->bb = calloc(band, sizeof(double));
        e->q = calloc(nn, sizeof(double));
        e->z = calloc((size_t)n * (size_t)nmodes, sizeof(double));
        e->work = calloc((size_t)7 * (size_t)n, sizeof(double));
        e->iwork = calloc((size_t)5 * (size_t)n, sizeof(lapack_int));
        e->ifail = calloc((size_t)n, sizeof(lapack_int));
        if (!e->ab || !e->bb || !e->q || !e->z || !e->work || !e->iwork || !e->ifail)
            goto nomem;
    } else if (method == SIM_EIGEN_SUBSPACE) {
        int p = nmodes + 8;
        if (p > n)
            p = n;
        e->p = p;
        size_t np = (size_t)n * (size_t)p;
        e->kf = calloc((size_t)(kd + 1) * (size_t)n, sizeof(double));
        e->x = calloc(np, sizeof(double));
        e->y = calloc(np, sizeof(double));
        e->t = calloc(np, sizeof(double));
        e->kr = calloc((size_t)p * (size_t)p, sizeof(double));
        e->mr = calloc((size_t)p * (size_t)p, sizeof(double));
        e->lam = calloc((size_t)p, sizeof(double));
        e->lam_old = calloc((size_t)p, sizeof(double));
        if (!e->kf || !e->x || !e->y || !e->t || !e->kr || !e->mr || !e->lam || !e->lam_old)
            goto nomem;
        double wq = 0.0;
        lapack_int info = LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', p, e->kr, p, e->mr, p,
                                             e->lam, &wq, -1);
        if (info != 0) {
            sim_eigen_free(e);
            return -EINVAL;
        }
        e->lwork = (lapack_int)wq;
        e->work = calloc((size_t)e->lwork, sizeof(double));
        if (!e->work)
            goto nomem;
    } else {
        e->a = calloc(nn, sizeof(double));
        e->b = calloc(nn, sizeof(double));
        if (!e->a || !e->b)
            goto nomem;
        double wq = 0.0;
        lapack_int iwq = 0;
        lapack_int info = LAPACKE_dsygvd_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, e->a, n, e->b, n,
                                              e->w, &wq, -1, &iwq, -1);
        if (info != 0) {
            sim_eigen_free(e);
            return -EINVAL;
        }
        e->lwork = (lapack_int)wq;
        e->liwork = iwq;
        e->work = calloc((size_t)e->lwork, sizeof(double));
        e->iwork = calloc((size_t)e->liwork, sizeof(lapack_int));
        if (!e->work || !e->iwork)
            goto nomem;
    }
    *ret = e;
    return 0;
nomem:
    sim_eigen_free(e);
    return -ENOMEM;
}

struct sim_eigen *sim_eigen_free(struct sim_eigen *e)
{
    if (!e)
        return NULL;
    free(e->ab);
    free(e->bb);
    free(e->q);
    free(e->a);
    free(e->b);
    free(e->w);
    free(e->z);
    free(e->phi);
    free(e->work);
    free(e->iwork);
    free(e->ifail);
    free(e->kf);
    free(e->x);
    free(e->y);
    free(e->t);
    free(e->kr);
    free(e->mr);
    free(e->rx);
    free(e->mrx);
    free(e->lam);
    free(e->lam_old);
    free(e);
    return NULL;
}

static int solve_banded(struct sim_eigen *e, const double *kb, const double *mb)
{
    int n = e->n, kd = e->kd;
    size_t band = (size_t)(kd + 1) * (size_t)n;
    memcpy(e->ab, kb, band * sizeof(double));
    memcpy(e->bb, mb, band * sizeof(double));
    lapack_int found = 0;
    /* abstol = 2 * safe minimum: eigenvalues to full accuracy (LAPACK's recommendation when
       eigenvectors are wanted) */
    double abstol = 2.0 * LAPACKE_dlamch('S');
    lapack_int info = LAPACKE_dsbgvx_work(LAPACK_COL_MAJOR, 'V', 'I', 'U', n, kd, kd, e->ab, kd + 1,
                                          e->bb, kd + 1, e->q, n, 0.0, 0.0, 1, e->nmodes, abstol,
                                          &found, e->w, e->z, n, e->work, e->iwork, e->ifail);
    if (info < 0)
        return -EINVAL;
    if (info > 0 || found != e->nmodes)
        return -EDOM;
    /* dsbgvx normalises Z' B Z = I */
    memcpy(e->phi, e->z, (size_t)n * (size_t)e->nmodes * sizeof(double));
    return 0;
}

static int solve_dense(struct sim_eigen *e, const double *kb, const double *mb)
{
    int n = e->n, kd = e->kd;
    size_t nn = (size_t)n * (size_t)n;
    memset(e->a, 0, nn * sizeof(double));
    memset(e->b, 0, nn * sizeof(double));
    for (int j = 0; j < n; j++)
        for (int i = j - kd < 0 ? 0 : j - kd; i <= j; i++) {
            e->a[i + (size_t)j * n] = kb[(kd + i - j) + j * (kd + 1)];
            e->b[i + (size_t)j * n] = mb[(kd + i - j) + j * (kd + 1)];
        }
    lapack_int info = LAPACKE_dsygvd_work(LAPACK_COL_MAJOR, 1, 'V', 'U', n, e->a, n, e->b, n, e->w,
                                          e->work, e->lwork, e->iwork, e->liwork);
    if (info < 0)
        return -EINVAL;
    if (info > 0)
        return -EDOM;
    /* eigenvalues ascending; A holds B-normalised eigenvectors */
    memcpy(e->phi, e->a, (size_t)n * (size_t)e->nmodes * sizeof(double));
    return 0;
}

/* y[n] = A x for A in upper band storage [(kd + 1) n]. */
static void band_mult(int n, int kd, const double *ab, const double *x, double *y)
{
    for (int i = 0; i < n; i++)
        y[i] = 0.0;
    for (int j = 0; j < n; j++) {
        const double *col = ab + (size_t)j * (kd + 1) + kd - j; /* col[i] = A(i, j) */
        int i0 = j - kd < 0 ? 0 : j - kd;
        double xj = x[j], sum = 0.0;
        for (int i = i0; i < j; i++) {
            y[i] += col[i] * xj;
            sum += col[i] * x[i];
        }
        y[j] += col[j] * xj + sum;
    }
}

/* c[p x p] = a' b for a, b [n x p] column-major (upper triangle and mirror). */
static void gram(int n, int p, const double *a, const double *b, double *c)
{
    for (int j = 0; j < p; j++)
        for (int i = 0; i <= j; i++) {
            const double *ai = a + (size_t)i * n, *bj = b + (size_t)j * n;
            double sum = 0.0;
            for (int k = 0; k < n; k++)
                sum += ai[k] * bj[k];
            c[i + j * p] = sum;
            c[j + i * p] = sum;
        }
}

/* Deterministic start block: column 0 = diag(M) (Bathe), the others pseudo-random
   (fixed-seed xorshift), so results are reproducible run to run. */
static void start_block(struct sim_eigen *e, const double *mb)
{
    int n = e->n, kd = e->kd;
    unsigned long long st = 0x9E3779B97F4A7C15ULL;
    for (int i = 0; i < n; i++)
        e->x[i] = mb[kd + (size_t)i * (kd + 1)];
    for (int j = 1; j < e->p; j++)
        for (int i = 0; i < n; i++) {
            st ^= st << 13;
            st ^= st >> 7;
            st ^= st << 17;
            e->x[i + (size_t)j * n] = (double)(st >> 11) / 9007199254740992.0 - 0.5;
        }
}

static int solve_subspace(struct sim_eigen *e, const double *kb, const double *mb, int *ret_iter)
{
    int n = e->n, kd = e->kd, p = e->p;
    size_t band = (size_t)(kd + 1) * (size_t)n;
    memcpy(e->kf, kb, band * sizeof(double));
    lapack_int info = LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', n, kd, e->kf, kd + 1);
    if (info != 0)
        return info < 0 ? -EINVAL : -EDOM;
    if (!e->have_start)
        start_block(e, mb);
    for (int i = 0; i < p; i++)
        e->lam_old[i] = 0.0;
    for (int it = 1; it <= SUBSPACE_MAXITER; it++) {
        size_t np = (size_t)n * (size_t)p;
        /* y = M x; t = x_bar = K^-1 M x */
        for (int j = 0; j < p; j++)
            band_mult(n, kd, mb, e->x + (size_t)j * n, e->y + (size_t)j * n);
        memcpy(e->t, e->y, np * sizeof(double));
        info = LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', n, kd, p, e->kf, kd + 1, e->t, n);
        if (info != 0)
            return -EINVAL;
        /* reduced matrices: x_bar' K x_bar = x_bar' (M x), x_bar' M x_bar */
        gram(n, p, e->t, e->y, e->kr);
        for (int j = 0; j < p; j++)
            band_mult(n, kd, mb, e->t + (size_t)j * n, e->x + (size_t)j * n);
        gram(n, p, e->t, e->x, e->mr);
        info = LAPACKE_dsygv_work(LAPACK_COL_MAJOR, 1, 'V', 'U', p, e->kr, p, e->mr, p, e->lam,
                                  e->work, e->lwork);
        if (info != 0)
            return info < 0 ? -EINVAL : -EDOM;
        /* x = x_bar Q: M-orthonormal Ritz vectors, ascending */
        for (int j = 0; j < p; j++) {
            double *xj = e->x + (size_t)j * n;
            const double *q = e->kr + (size_t)j * p;
            for (int i = 0; i < n; i++)
                xj[i] = 0.0;
            for (int k = 0; k < p; k++) {
                const double *tk = e->t + (size_t)k * n;
                double qk = q[k];
                for (int i = 0; i < n; i++)
                    xj[i] += tk[i] * qk;
            }
        }
        int done = 1;
        for (int k = 0; k < e->nmodes; k++)
            if (!(fabs(e->lam[k] - e->lam_old[k]) <= e->tol * fabs(e->lam[k])))
                done = 0;
        memcpy(e->lam_old, e->lam, (size_t)p * sizeof(double));
        if (done) {
            e->have_start = 1;
            memcpy(e->w, e->lam, (size_t)e->nmodes * sizeof(double));
            memcpy(e->phi, e->x, (size_t)n * (size_t)e->nmodes * sizeof(double));
            *ret_iter = it;
            return 0;
        }
    }
    e->have_start = 0;
    return -EDOM;
}

int sim_eigen_solve(struct sim_eigen *e, const struct sim_model *m, struct sim_modes *ret)
{
    if (!e || !m || !ret || sim_model_n(m) != e->n || sim_model_kd(m) != e->kd)
        return -EINVAL;
    const double *kb = sim_model_k_band(m), *mb = sim_model_m_band(m);
    int iter = 0, r;
    if (e->method == SIM_EIGEN_SUBSPACE)
        r = solve_subspace(e, kb, mb, &iter);
    else if (e->method == SIM_EIGEN_BANDED)
        r = solve_banded(e, kb, mb);
    else
        r = solve_dense(e, kb, mb);
    if (r < 0)
        return r;
    int s1 = sim_model_sensor_dof(m, SIM_S1), s2 = sim_model_sensor_dof(m, SIM_S2),
        s3 = sim_model_sensor_dof(m, SIM_S3);
    int n = e->n, sway = -1;
    /* The global sway mode is the one with the largest horizontal effective modal mass
     * (phi' M r)^2, r = unit horizontal translation of every node: it moves the whole frame
     * sideways, pier top included. (The largest pier-top component alone picks a local pier mode
     * near 70 Hz once 30 modes are kept.) M r in upper band storage, computed here. */
    memset(e->rx, 0, (size_t)n * sizeof(double));
    for (int node = 0; node < sim_model_node_count(m); node++) {
        int d = sim_model_dof(m, node, SIM_DOF_U);
        if (d >= 0)
            e->rx[d] = 1.0;
    }
    const int kd = e->kd;
    for (int i = 0; i < n; i++) {
        double acc = 0.0;
        int j0 = i - kd > 0 ? i - kd : 0, j1 = i + kd < n - 1 ? i + kd : n - 1;
        for (int j = j0; j <= j1; j++) {
            int r_ = i < j ? i : j, c_ = i < j ? j : i; /* upper: row r_ <= column c_ */
            acc += mb[(size_t)(kd + r_ - c_) + (size_t)c_ * (size_t)(kd + 1)] * e->rx[j];
        }
        e->mrx[i] = acc;
    }
    double best = 0.0;
    for (int k = 0; k < e->nmodes; k++) {
        double *phi = e->phi + (size_t)k * n;
        if (phi[s2] < 0.0)
            for (int i = 0; i < n; i++)
                phi[i] = -phi[i];
        double g = 0.0;
        for (int i = 0; i < n; i++)
            g += phi[i] * e->mrx[i];
        if (g * g > best) {
            best = g * g;
            sway = k;
        }
    }
    struct sim_modes out;
    memset(&out, 0, sizeof(out));
    out.n = n;
    out.nmodes = e->nmodes;
    out.iterations = iter;
    for (int k = 0; k < e->nmodes; k++) {
        double w2 = e->w[k] > 0.0 ? e->w[k] : 0.0;
        out.omega[k] = sqrt(w2);
        out.f_hz[k] = out.omega[k] / (2.0 * M_PI);
    }
    out.phi = e->phi;
    if (sway < 0)
        return -ERANGE;
    const double *ps = e->phi + (size_t)sway * n;
    out.sway = sway;
    out.f_sway_hz = out.f_hz[sway];
    out.msr = ps[s1] / ps[s2];
    out.msr_s3 = ps[s3] / ps[s2];
    *ret = out;
    return 0;
}
