/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_wilson: Wilson-theta on banded matrices; see sim_wilson.h for the formulation. */
#include "sim/sim_wilson.h"

#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct sim_wilson {
    int n, kd, w2; /* w2 = 2 kd + 1: width of a full band row */
    struct sim_wilson_params p;
    double b[9]; /* b0 .. b8 of the header */
    int have_system;
    double c_m, c_k;         /* Rayleigh coefficients of the current system */
    double cs_u, cs_v, cs_a; /* s = cs_u u + cs_v v + cs_a a */
    double cq_u, cq_v, cq_a; /* (c_k / kappa) q */
    double *m_band, *k_band; /* [(kd+1) x n] copies, for set_state and refactorisation */
    double *mrow;            /* [n x w2]: M(j, j - kd + t), zero outside */
    double *ucol;            /* [n x kd]: U(j - kd + t, j) / U(j, j), zero outside */
    double *urow;            /* [n x kd]: U(j, j + 1 + t) / U(j, j), zero outside */
    /* Skipping the zeros: M's band is only ~30 % filled (element coupling only) and U's
     * envelope ~60 %, so the kernel runs M as compressed rows and each U row or column only
     * over its nonzero range. */
    int *mptr, *midx;   /* [n + 1], [n w2]: CSR of the full symmetric M, column indices */
    double *mval;       /* [n w2] */
    int *ucol0, *urow1; /* [n]: first nonzero t of ucol row j; last nonzero t of urow row j, +1 */
    double *rinv;       /* [n]: 1 / U(j, j) */
    double *work_band;  /* [(kd+1) x n]: dpbtrf scratch */
    double *spb[2];     /* [n + 2 kd] per state set: s padded with kd zeros at both ends */
    double *zp;         /* [n + kd]: forward result padded with kd leading zeros */
    double *xp;         /* [n + kd]: solve result padded with kd trailing zeros */
    double *qqb[2];     /* [n] per state set: (c_k / kappa) q */
    int sq_valid[2];    /* spb/qqb of a state set are up to date (the back substitution of the
                           step that made the state computes them: one pass less per step) */
    double *qq;         /* [n] scratch of set_state */
    double *r0;         /* [n] load at t */
    double *r1;         /* [n] load of the pending trial */
    double *st[2][3];   /* two state sets (u, v, a); cur is the committed one */
    int cur;
    int trial_valid;
    long steps;
};

void sim_wilson_params_default(struct sim_wilson_params *ret)
{
    ret->dt = 0.01;
    ret->theta = 1.4;
}

static int params_ok(const struct sim_wilson_params *p)
{
    return p && isfinite(p->dt) && p->dt > 0 && isfinite(p->theta) && p->theta >= 1.0 &&
           p->theta <= 3.0;
}

static void coefficients(const struct sim_wilson_params *p, double b[9])
{
    double tau = p->theta * p->dt;
    b[0] = 6.0 / (tau * tau);
    b[1] = 3.0 / tau;
    b[2] = 6.0 / tau;
    b[3] = tau / 2.0;
    b[4] = b[0] / p->theta;
    b[5] = -b[2] / p->theta;
    b[6] = 1.0 - 3.0 / p->theta;
    b[7] = p->dt / 2.0;
    b[8] = p->dt * p->dt / 6.0;
}

int sim_wilson_new(int n, int kd, const struct sim_wilson_params *p, struct sim_wilson **ret)
{
    if (!ret || n < 1 || kd < 0 || kd >= n || !params_ok(p))
        return -EINVAL;
    struct sim_wilson *w = calloc(1, sizeof(*w));
    if (!w)
        return -ENOMEM;
    w->n = n;
    w->kd = kd;
    w->w2 = 2 * kd + 1;
    w->p = *p;
    coefficients(p, w->b);
    size_t nb = (size_t)(kd + 1) * n;
    size_t kpad = kd > 0 ? (size_t)kd : 1; /* keep row arrays non-empty for kd = 0 */
    w->m_band = calloc(nb, sizeof(double));
    w->k_band = calloc(nb, sizeof(double));
    w->work_band = calloc(nb, sizeof(double));
    w->mrow = calloc((size_t)n * w->w2, sizeof(double));
    w->ucol = calloc((size_t)n * kpad, sizeof(double));
    w->urow = calloc((size_t)n * kpad, sizeof(double));
    w->mptr = calloc((size_t)n + 1, sizeof(int));
    w->midx = calloc((size_t)n * w->w2, sizeof(int));
    w->mval = calloc((size_t)n * w->w2, sizeof(double));
    w->ucol0 = calloc(n, sizeof(int));
    w->urow1 = calloc(n, sizeof(int));
    w->rinv = calloc(n, sizeof(double));
    for (int b = 0; b < 2; b++) {
        w->spb[b] = calloc((size_t)n + 2 * kd, sizeof(double));
        w->qqb[b] = calloc(n, sizeof(double));
    }
    w->zp = calloc((size_t)n + kd, sizeof(double));
    w->xp = calloc((size_t)n + kd, sizeof(double));
    w->qq = calloc(n, sizeof(double));
    w->r0 = calloc(n, sizeof(double));
    w->r1 = calloc(n, sizeof(double));
    int ok = w->mptr && w->midx && w->mval && w->ucol0 && w->urow1 && w->m_band && w->k_band &&
             w->work_band && w->mrow && w->ucol && w->urow && w->rinv && w->spb[0] && w->spb[1] &&
             w->qqb[0] && w->qqb[1] && w->zp && w->xp && w->qq && w->r0 && w->r1;
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 3; k++) {
            w->st[s][k] = calloc(n, sizeof(double));
            ok = ok && w->st[s][k];
        }
    if (!ok) {
        sim_wilson_free(w);
        return -ENOMEM;
    }
    *ret = w;
    return 0;
}

struct sim_wilson *sim_wilson_free(struct sim_wilson *w)
{
    if (!w)
        return NULL;
    free(w->m_band);
    free(w->k_band);
    free(w->work_band);
    free(w->mrow);
    free(w->ucol);
    free(w->urow);
    free(w->mptr);
    free(w->midx);
    free(w->mval);
    free(w->ucol0);
    free(w->urow1);
    free(w->rinv);
    for (int b = 0; b < 2; b++) {
        free(w->spb[b]);
        free(w->qqb[b]);
    }
    free(w->zp);
    free(w->xp);
    free(w->qq);
    free(w->r0);
    free(w->r1);
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 3; k++)
            free(w->st[s][k]);
    free(w);
    return NULL;
}

#define BAND(ab, kd, i, j) ((ab)[((kd) + (i) - (j)) + (size_t)(j) * ((kd) + 1)])

int sim_wilson_set_system(struct sim_wilson *w, const double *m_band, const double *k_band,
                          double c_m, double c_k)
{
    if (!w || !m_band || !k_band || !isfinite(c_m) || !isfinite(c_k))
        return -EINVAL;
    int n = w->n, kd = w->kd;
    size_t nb = (size_t)(kd + 1) * n;
    const double *b = w->b;
    double kappa = 1.0 + b[1] * c_k, mu = b[0] + b[1] * c_m;
    if (!(kappa > 0))
        return -EINVAL;
    /* Keff = kappa K + mu M over the referenced part of the band. */
    for (int j = 0; j < n; j++)
        for (int i = j - kd < 0 ? 0 : j - kd; i <= j; i++) {
            double mv = BAND(m_band, kd, i, j), kv = BAND(k_band, kd, i, j);
            if (!isfinite(mv) || !isfinite(kv))
                return -EINVAL;
            BAND(w->work_band, kd, i, j) = kappa * kv + mu * mv;
        }
    lapack_int info = LAPACKE_dpbtrf(LAPACK_COL_MAJOR, 'U', n, kd, w->work_band, kd + 1);
    if (info != 0)
        return info > 0 ? -EDOM : -EINVAL;
    /* Accept: copy matrices, build the contiguous row/column forms. */
    memcpy(w->m_band, m_band, nb * sizeof(double));
    memcpy(w->k_band, k_band, nb * sizeof(double));
    size_t kp = kd > 0 ? (size_t)kd : 1;
    memset(w->ucol, 0, (size_t)n * kp * sizeof(double));
    memset(w->urow, 0, (size_t)n * kp * sizeof(double));
    memset(w->mrow, 0, (size_t)n * w->w2 * sizeof(double));
    for (int j = 0; j < n; j++) {
        w->rinv[j] = 1.0 / BAND(w->work_band, kd, j, j);
        for (int t = 0; t < kd; t++) {
            int i = j - kd + t;
            if (i >= 0)
                w->ucol[(size_t)j * kd + t] = BAND(w->work_band, kd, i, j) * w->rinv[j];
            int k = j + 1 + t;
            if (k < n)
                w->urow[(size_t)j * kd + t] = BAND(w->work_band, kd, j, k) * w->rinv[j];
        }
        for (int t = 0; t < w->w2; t++) {
            int k = j - kd + t;
            if (k < 0 || k >= n)
                continue;
            w->mrow[(size_t)j * w->w2 + t] =
                k <= j ? BAND(m_band, kd, k, j) : BAND(m_band, kd, j, k);
        }
    }
    int nnz = 0;
    for (int j = 0; j < n; j++) {
        w->mptr[j] = nnz;
        for (int t = 0; t < w->w2; t++) {
            double v = w->mrow[(size_t)j * w->w2 + t];
            if (v != 0.0) {
                w->midx[nnz] = j - kd + t;
                w->mval[nnz++] = v;
            }
        }
        int t0 = 0, t1 = kd;
        while (t0 < kd && w->ucol[(size_t)j * kd + t0] == 0.0)
            t0++;
        while (t1 > 0 && w->urow[(size_t)j * kd + t1 - 1] == 0.0)
            t1--;
        w->ucol0[j] = t0;
        w->urow1[j] = t1;
    }
    w->mptr[n] = nnz;
    w->c_m = c_m;
    w->c_k = c_k;
    double cmix = c_m - c_k * mu / kappa;
    w->cs_u = b[0] + cmix * b[1];
    w->cs_v = b[2] + cmix * 2.0;
    w->cs_a = 2.0 + cmix * b[3];
    double cq = c_k / kappa;
    w->cq_u = cq * b[1];
    w->cq_v = cq * 2.0;
    w->cq_a = cq * b[3];
    w->have_system = 1;
    w->trial_valid = 0;
    w->sq_valid[0] = w->sq_valid[1] = 0;
    return 0;
}

void sim_wilson_band_mv(int n, int kd, const double *ab, const double *x, double *y)
{
    for (int i = 0; i < n; i++)
        y[i] = 0;
    for (int j = 0; j < n; j++) {
        y[j] += BAND(ab, kd, j, j) * x[j];
        for (int i = j - kd < 0 ? 0 : j - kd; i < j; i++) {
            double aij = BAND(ab, kd, i, j);
            y[i] += aij * x[j];
            y[j] += aij * x[i];
        }
    }
}

int sim_wilson_set_state(struct sim_wilson *w, const double *u, const double *v, const double *r)
{
    if (!w || !w->have_system)
        return -EINVAL;
    int n = w->n, kd = w->kd;
    double *cu = w->st[w->cur][0], *cv = w->st[w->cur][1], *ca = w->st[w->cur][2];
    for (int i = 0; i < n; i++) {
        cu[i] = u ? u[i] : 0.0;
        cv[i] = v ? v[i] : 0.0;
        w->r0[i] = r ? r[i] : 0.0;
    }
    w->sq_valid[w->cur] = 0;
    /* a = M^-1 (r - c_m M v - c_k K v - K u): qq and xp as scratch. */
    double *tmp = w->qq, *rhs = w->xp;
    for (int i = 0; i < n; i++)
        tmp[i] = cu[i] + w->c_k * cv[i];
    sim_wilson_band_mv(n, kd, w->k_band, tmp, rhs);
    sim_wilson_band_mv(n, kd, w->m_band, cv, tmp);
    for (int i = 0; i < n; i++)
        ca[i] = w->r0[i] - rhs[i] - w->c_m * tmp[i];
    /* Factor M into work_band (scratch: the solve uses ucol/urow/rinv, not work_band). */
    size_t nb = (size_t)(kd + 1) * n;
    memcpy(w->work_band, w->m_band, nb * sizeof(double));
    lapack_int info = LAPACKE_dpbtrf(LAPACK_COL_MAJOR, 'U', n, kd, w->work_band, kd + 1);
    if (info == 0)
        info = LAPACKE_dpbtrs(LAPACK_COL_MAJOR, 'U', n, kd, 1, w->work_band, kd + 1, ca, n);
    if (info != 0) {
        memset(ca, 0, (size_t)n * sizeof(double));
        return -EDOM;
    }
    w->trial_valid = 0;
    return 0;
}

int sim_wilson_trial(struct sim_wilson *w, const double *r1)
{
    if (!w || !w->have_system || !r1)
        return -EINVAL;
    const int n = w->n, kd = w->kd;
    const double *restrict u = w->st[w->cur][0];
    const double *restrict v = w->st[w->cur][1];
    const double *restrict a = w->st[w->cur][2];
    double *restrict un = w->st[!w->cur][0];
    double *restrict vn = w->st[!w->cur][1];
    double *restrict an = w->st[!w->cur][2];
    const int c = w->cur;
    double *restrict sp = w->spb[c] + kd; /* sp[i] = s_i of the current state */
    double *restrict qq = w->qqb[c];
    double *restrict spn = w->spb[!c] + kd; /* the same for the trial state, made below */
    double *restrict qqn = w->qqb[!c];
    double *restrict zp = w->zp + kd; /* zp[i] = z_i, zero for i in [-kd, 0) */
    double *restrict xp = w->xp;      /* xp[i] = x_i, zero for i in [n, n + kd) */
    const double *restrict r0 = w->r0;
    const int *restrict mptr = w->mptr, *restrict midx = w->midx;
    const double *restrict mval = w->mval;
    const int *restrict ucol0 = w->ucol0, *restrict urow1 = w->urow1;
    const double *restrict ucol = w->ucol;
    const double *restrict urow = w->urow;
    const double *restrict rinv = w->rinv;
    const double th = w->p.theta, th1 = 1.0 - th;
    const double csu = w->cs_u, csv = w->cs_v, csa = w->cs_a;
    const double cqu = w->cq_u, cqv = w->cq_v, cqa = w->cq_a;
    const double b4 = w->b[4], b5 = w->b[5], b6 = w->b[6], b7 = w->b[7], b8 = w->b[8];
    const double dt = w->p.dt;

    if (!w->sq_valid[c]) { /* after set_system / set_state; otherwise the last step made it */
        for (int i = 0; i < n; i++) {
            sp[i] = csu * u[i] + csv * v[i] + csa * a[i];
            qq[i] = cqu * u[i] + cqv * v[i] + cqa * a[i];
        }
        w->sq_valid[c] = 1;
    }
    /* Forward: b_j = r_tau,j + (M s)_j, then U' z = b as z_j = b_j / U_jj - sum_t Uc_t z_t with
     * the pivot folded into the coefficients. The terms are subtracted oldest first, so the
     * newest z_(j-1) enters last: the loop-carried latency is one multiply and one subtract
     * per row, and the rest of the row (the mat-vec, older terms) overlaps the previous rows. */
    for (int j = 0; j < n; j++) {
        double m0 = 0, m1 = 0;
        int p = mptr[j], pe = mptr[j + 1];
        for (; p + 2 <= pe; p += 2) {
            m0 += mval[p] * sp[midx[p]];
            m1 += mval[p + 1] * sp[midx[p + 1]];
        }
        if (p < pe)
            m0 += mval[p] * sp[midx[p]];
        double acc = (th1 * r0[j] + th * r1[j] + (m0 + m1)) * rinv[j];
        const double *uc = ucol + (size_t)j * kd;
        const double *zv = zp + j - kd;
        for (int t = ucol0[j]; t < kd; t++)
            acc -= uc[t] * zv[t];
        zp[j] = acc;
    }
    /* Backward: U x = z likewise (x_(j+kd) first, x_(j+1) last), then the state update. */
    for (int j = n - 1; j >= 0; j--) {
        const double *ur = urow + (size_t)j * kd;
        const double *xv = xp + j + 1;
        double x = zp[j] * rinv[j];
        for (int t = urow1[j] - 1; t >= 0; t--)
            x -= ur[t] * xv[t];
        xp[j] = x;
        double utau = x + qq[j];
        double anew = b4 * (utau - u[j]) + b5 * v[j] + b6 * a[j];
        an[j] = anew;
        double unew = u[j] + dt * v[j] + b8 * (anew + 2.0 * a[j]);
        double vnew = v[j] + b7 * (anew + a[j]);
        un[j] = unew;
        vn[j] = vnew;
        spn[j] = csu * unew + csv * vnew + csa * anew;
        qqn[j] = cqu * unew + cqv * vnew + cqa * anew;
    }
    w->sq_valid[!c] = 1;
    memcpy(w->r1, r1, (size_t)n * sizeof(double));
    w->trial_valid = 1;
    return 0;
}

void sim_wilson_commit(struct sim_wilson *w)
{
    if (!w || !w->trial_valid)
        return;
    w->cur = !w->cur;
    double *t = w->r0;
    w->r0 = w->r1;
    w->r1 = t;
    w->trial_valid = 0;
    w->steps++;
}

int sim_wilson_step(struct sim_wilson *w, const double *r1)
{
    int rc = sim_wilson_trial(w, r1);
    if (rc < 0)
        return rc;
    sim_wilson_commit(w);
    return 0;
}

const double *sim_wilson_trial_u(const struct sim_wilson *w)
{
    return w->st[!w->cur][0];
}

const double *sim_wilson_trial_a(const struct sim_wilson *w)
{
    return w->st[!w->cur][2];
}

const double *sim_wilson_u(const struct sim_wilson *w)
{
    return w->st[w->cur][0];
}

const double *sim_wilson_v(const struct sim_wilson *w)
{
    return w->st[w->cur][1];
}

const double *sim_wilson_a(const struct sim_wilson *w)
{
    return w->st[w->cur][2];
}

long sim_wilson_steps(const struct sim_wilson *w)
{
    return w->steps;
}

int sim_wilson_sdof_map(double omega, double zeta, const struct sim_wilson_params *p,
                        double ret_t[15])
{
    if (!ret_t || !params_ok(p) || !isfinite(omega) || omega < 0 || !isfinite(zeta) || zeta < 0)
        return -EINVAL;
    double b[9];
    coefficients(p, b);
    double c = 2.0 * zeta * omega, k = omega * omega;
    double keff = k + b[0] + b[1] * c;
    /* Apply the scalar step to each unit input (x, v, a, g0, g1). */
    for (int in = 0; in < 5; in++) {
        double e[5] = {0, 0, 0, 0, 0};
        e[in] = 1.0;
        double x = e[0], v = e[1], a = e[2], g0 = e[3], g1 = e[4];
        double rt = g0 + p->theta * (g1 - g0) + (b[0] * x + b[2] * v + 2.0 * a) +
                    c * (b[1] * x + 2.0 * v + b[3] * a);
        double utau = rt / keff;
        double an = b[4] * (utau - x) + b[5] * v + b[6] * a;
        double vn = v + b[7] * (an + a);
        double xn = x + p->dt * v + b[8] * (an + 2.0 * a);
        ret_t[0 * 5 + in] = xn;
        ret_t[1 * 5 + in] = vn;
        ret_t[2 * 5 + in] = an;
    }
    return 0;
}
