/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_modal: modal superposition with batched load projection; see sim_modal.h. */
#include "sim/sim_modal.h"

#include <cblas.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_wilson.h"

struct sim_modal {
    int n, kd, mmax, nl, nout, bmax, m;
    struct sim_modal_params p;
    int *load_dofs, *out_dofs;
    double *phi;            /* [n x mmax] */
    double *phi_l;          /* [nl x mmax] column-major: rows of phi at the load DOFs */
    double *phi_out;        /* [nout x mmax] column-major */
    double *tmap;           /* [mmax x 15] per-mode maps */
    double *x, *v, *a, *g0; /* [mmax] state and last modal force */
    double *tx, *tv, *ta;   /* [mmax] trial state */
    double *tout;           /* [nout] trial output acceleration */
    double *G;              /* [bmax x mmax] column-major modal forces */
    double *mphi;           /* [n] scratch for the projection */
    double *proj;           /* [mmax x mmax] scratch */
    double *tmp;            /* [mmax] */
};

int sim_modal_new(int n, int kd, int mmax, int nl, const int *load_dofs, int nout,
                  const int *out_dofs, int bmax, const struct sim_modal_params *p,
                  struct sim_modal **ret)
{
    if (!ret || !p || n < 1 || kd < 0 || kd >= n || mmax < 1 || mmax > n || nl < 0 ||
        (nl > 0 && !load_dofs) || nout < 1 || !out_dofs || bmax < 1 || !(p->dt > 0) ||
        !isfinite(p->dt))
        return -EINVAL;
    for (int i = 0; i < nl; i++)
        if (load_dofs[i] < 0 || load_dofs[i] >= n)
            return -EINVAL;
    for (int i = 0; i < nout; i++)
        if (out_dofs[i] < 0 || out_dofs[i] >= n)
            return -EINVAL;
    struct sim_modal *mo = calloc(1, sizeof(*mo));
    if (!mo)
        return -ENOMEM;
    mo->n = n, mo->kd = kd, mo->mmax = mmax, mo->nl = nl, mo->nout = nout, mo->bmax = bmax;
    mo->p = *p;
    size_t M = (size_t)mmax;
    mo->load_dofs = malloc((nl > 0 ? nl : 1) * sizeof(int));
    mo->out_dofs = malloc(nout * sizeof(int));
    mo->phi = calloc((size_t)n * M, sizeof(double));
    mo->phi_l = calloc((size_t)(nl > 0 ? nl : 1) * M, sizeof(double));
    mo->phi_out = calloc((size_t)nout * M, sizeof(double));
    mo->tmap = calloc(M * 15, sizeof(double));
    mo->x = calloc(M, sizeof(double));
    mo->v = calloc(M, sizeof(double));
    mo->a = calloc(M, sizeof(double));
    mo->g0 = calloc(M, sizeof(double));
    mo->tx = calloc(M, sizeof(double));
    mo->tv = calloc(M, sizeof(double));
    mo->ta = calloc(M, sizeof(double));
    mo->tout = calloc(nout, sizeof(double));
    mo->G = calloc((size_t)bmax * M, sizeof(double));
    mo->mphi = calloc(n, sizeof(double));
    mo->proj = calloc(M * M, sizeof(double));
    mo->tmp = calloc(M * 3, sizeof(double));
    if (!mo->load_dofs || !mo->out_dofs || !mo->phi || !mo->phi_l || !mo->phi_out || !mo->tmap ||
        !mo->x || !mo->v || !mo->a || !mo->g0 || !mo->tx || !mo->tv || !mo->ta || !mo->tout ||
        !mo->G || !mo->mphi || !mo->proj || !mo->tmp) {
        sim_modal_free(mo);
        return -ENOMEM;
    }
    if (nl > 0)
        memcpy(mo->load_dofs, load_dofs, nl * sizeof(int));
    memcpy(mo->out_dofs, out_dofs, nout * sizeof(int));
    *ret = mo;
    return 0;
}

struct sim_modal *sim_modal_free(struct sim_modal *mo)
{
    if (!mo)
        return NULL;
    free(mo->load_dofs), free(mo->out_dofs), free(mo->phi), free(mo->phi_l);
    free(mo->phi_out), free(mo->tmap), free(mo->x), free(mo->v), free(mo->a), free(mo->g0);
    free(mo->tx), free(mo->tv), free(mo->ta), free(mo->tout), free(mo->G), free(mo->mphi);
    free(mo->proj), free(mo->tmp);
    free(mo);
    return NULL;
}

/* expm of a 4x4 (row-major) by scaling and squaring with a degree-18 Taylor series: the scaled
 * matrix has norm <= 0.5, so the truncation error is below 0.5^19 / 19! ~ 1e-23. */
static void expm4(const double A[16], double E[16])
{
    double nrm = 0;
    for (int i = 0; i < 4; i++) {
        double s = 0;
        for (int j = 0; j < 4; j++)
            s += fabs(A[i * 4 + j]);
        nrm = fmax(nrm, s);
    }
    int sq = 0;
    while (nrm > 0.5) {
        nrm /= 2;
        sq++;
    }
    double S[16], T[16], P[16];
    double scale = ldexp(1.0, -sq);
    for (int i = 0; i < 16; i++) {
        S[i] = A[i] * scale;
        E[i] = (i % 5 == 0) ? 1.0 : 0.0;
        T[i] = E[i];
    }
    for (int k = 1; k <= 18; k++) {
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0;
                for (int l = 0; l < 4; l++)
                    s += T[i * 4 + l] * S[l * 4 + j];
                P[i * 4 + j] = s / k;
            }
        for (int i = 0; i < 16; i++) {
            T[i] = P[i];
            E[i] += P[i];
        }
    }
    for (int s = 0; s < sq; s++) {
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double acc = 0;
                for (int l = 0; l < 4; l++)
                    acc += E[i * 4 + l] * E[l * 4 + j];
                P[i * 4 + j] = acc;
            }
        memcpy(E, P, sizeof(P));
    }
}

int sim_modal_exact_map(double omega, double zeta, double dt, double ret_t[15])
{
    if (!ret_t || !isfinite(omega) || omega < 0 || !isfinite(zeta) || zeta < 0 || !(dt > 0))
        return -EINVAL;
    /* z = [x, v, g, g'] with g' = (g1 - g0) / dt constant over the step. */
    double A[16] = {0};
    A[0 * 4 + 1] = dt;
    A[1 * 4 + 0] = -omega * omega * dt;
    A[1 * 4 + 1] = -2 * zeta * omega * dt;
    A[1 * 4 + 2] = dt;
    A[2 * 4 + 3] = dt;
    double E[16];
    expm4(A, E);
    for (int r = 0; r < 2; r++) {
        ret_t[r * 5 + 0] = E[r * 4 + 0];
        ret_t[r * 5 + 1] = E[r * 4 + 1];
        ret_t[r * 5 + 2] = 0.0;
        ret_t[r * 5 + 3] = E[r * 4 + 2] - E[r * 4 + 3] / dt;
        ret_t[r * 5 + 4] = E[r * 4 + 3] / dt;
    }
    /* a = g1 - 2 zeta w v - w^2 x at the end of the step */
    double c = 2 * zeta * omega, k = omega * omega;
    for (int j = 0; j < 5; j++)
        ret_t[10 + j] = (j == 4 ? 1.0 : 0.0) - c * ret_t[5 + j] - k * ret_t[j];
    return 0;
}

int sim_modal_set_modes(struct sim_modal *mo, int m, const double *phi, const double *omega,
                        double c_m, double c_k, const double *m_band)
{
    if (!mo || m < 1 || m > mo->mmax || !phi || !omega || !m_band || !isfinite(c_m) ||
        !isfinite(c_k))
        return -EINVAL;
    int n = mo->n;
    for (int k = 0; k < m; k++)
        if (!isfinite(omega[k]) || omega[k] < 0)
            return -EINVAL;
    /* Project the old state: eta_new = Phi_new' M Phi_old eta_old. */
    if (mo->m > 0) {
        double *px = mo->tmp, *pv = mo->tmp + mo->mmax, *pa = mo->tmp + 2 * mo->mmax;
        for (int kn = 0; kn < m; kn++) {
            sim_wilson_band_mv(n, mo->kd, m_band, phi + (size_t)kn * n, mo->mphi);
            for (int ko = 0; ko < mo->m; ko++)
                mo->proj[kn * mo->mmax + ko] =
                    cblas_ddot(n, mo->mphi, 1, mo->phi + (size_t)ko * n, 1);
        }
        for (int kn = 0; kn < m; kn++) {
            double sx = 0, sv = 0, sa = 0;
            for (int ko = 0; ko < mo->m; ko++) {
                double t = mo->proj[kn * mo->mmax + ko];
                sx += t * mo->x[ko], sv += t * mo->v[ko], sa += t * mo->a[ko];
            }
            px[kn] = sx, pv[kn] = sv, pa[kn] = sa;
        }
        for (int k = 0; k < m; k++) {
            mo->x[k] = px[k], mo->v[k] = pv[k];
            /* acceleration from modal equilibrium with the last modal force */
            mo->a[k] = pa[k];
        }
        /* the last load sample, projected on the new modes, is recomputed by the caller's next
         * block; keep g0 consistent: g0_new = Phi_new' r_last is not known here, so project. */
        for (int kn = 0; kn < m; kn++) {
            double s = 0;
            for (int ko = 0; ko < mo->m; ko++)
                s += mo->proj[kn * mo->mmax + ko] * mo->g0[ko];
            px[kn] = s;
        }
        memcpy(mo->g0, px, m * sizeof(double));
    }
    mo->m = m;
    memcpy(mo->phi, phi, (size_t)n * m * sizeof(double));
    for (int k = 0; k < m; k++) {
        for (int i = 0; i < mo->nl; i++)
            mo->phi_l[k * mo->nl + i] = phi[(size_t)k * n + mo->load_dofs[i]];
        for (int i = 0; i < mo->nout; i++)
            mo->phi_out[k * mo->nout + i] = phi[(size_t)k * n + mo->out_dofs[i]];
        double zeta = omega[k] > 0 ? (c_m + c_k * omega[k] * omega[k]) / (2 * omega[k]) : 0.0;
        if (mo->p.scheme == SIM_MODAL_WILSON) {
            struct sim_wilson_params wp = {.dt = mo->p.dt, .theta = mo->p.theta};
            if (sim_wilson_sdof_map(omega[k], zeta, &wp, mo->tmap + k * 15) < 0)
                return -EINVAL;
        } else if (sim_modal_exact_map(omega[k], zeta, mo->p.dt, mo->tmap + k * 15) < 0) {
            return -EINVAL;
        }
    }
    return 0;
}

static inline void mode_step(const double *t, double x, double v, double a, double g0, double g1,
                             double *rx, double *rv, double *ra)
{
    *rx = t[0] * x + t[1] * v + t[2] * a + t[3] * g0 + t[4] * g1;
    *rv = t[5] * x + t[6] * v + t[7] * a + t[8] * g0 + t[9] * g1;
    *ra = t[10] * x + t[11] * v + t[12] * a + t[13] * g0 + t[14] * g1;
}

/* Recurrences over nb steps of the modal forces in G ([nb x m] column-major, ld ldg), then the
 * outputs; eta'' goes to mo->G (which may be G itself). */
static void advance_modal(struct sim_modal *mo, int nb, const double *G, int ldg, double *ret)
{
    const int m = mo->m, nout = mo->nout;
    for (int k = 0; k < m; k++) {
        const double *t = mo->tmap + k * 15;
        double x = mo->x[k], v = mo->v[k], a = mo->a[k], g0 = mo->g0[k];
        const double *gk = G + (size_t)k * ldg;
        double *acol = mo->G + (size_t)k * mo->bmax;
        for (int s = 0; s < nb; s++) {
            double g1 = gk[s], nx, nv, na;
            mode_step(t, x, v, a, g0, g1, &nx, &nv, &na);
            x = nx, v = nv, a = na, g0 = g1;
            acol[s] = na;
        }
        mo->x[k] = x, mo->v[k] = v, mo->a[k] = a, mo->g0[k] = g0;
    }
    /* ret [nb x nout] row-major = (eta'' [nb x m]) (phi_out' [m x nout]): in column-major
     * terms ret' [nout x nb] = phi_out [nout x m] * (eta'')' [m x nb]. */
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, nout, nb, m, 1.0, mo->phi_out, nout, mo->G,
                mo->bmax, 0.0, ret, nout);
}

int sim_modal_advance(struct sim_modal *mo, int nb, const double *F, int ld, double *ret)
{
    if (!mo || mo->m < 1 || nb < 0 || nb > mo->bmax || (nb > 0 && (!ret || ld < nb)) ||
        (mo->nl > 0 && nb > 0 && !F))
        return -EINVAL;
    if (nb == 0)
        return 0;
    if (mo->nl > 0)
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, nb, mo->m, mo->nl, 1.0, F, ld,
                    mo->phi_l, mo->nl, 0.0, mo->G, mo->bmax);
    else
        memset(mo->G, 0, sizeof(double) * mo->bmax * mo->m);
    advance_modal(mo, nb, mo->G, mo->bmax, ret);
    return 0;
}

int sim_modal_advance_g(struct sim_modal *mo, int nb, const double *G, int ldg, double *ret)
{
    if (!mo || mo->m < 1 || nb < 0 || nb > mo->bmax || (nb > 0 && (!ret || !G || ldg < nb)))
        return -EINVAL;
    if (nb > 0)
        advance_modal(mo, nb, G, ldg, ret);
    return 0;
}

int sim_modal_set_g0(struct sim_modal *mo, const double *g0)
{
    if (!mo || !g0 || mo->m < 1)
        return -EINVAL;
    memcpy(mo->g0, g0, sizeof(double) * mo->m);
    return 0;
}

int sim_modal_project(const struct sim_modal *mo, int nb, const double *F, int ld, double *ret_g,
                      int ldg)
{
    if (!mo || mo->m < 1 || nb < 0 || !ret_g || ldg < nb || (nb > 0 && mo->nl > 0 && !F) || ld < nb)
        return -EINVAL;
    if (nb == 0)
        return 0;
    if (mo->nl == 0) {
        for (int k = 0; k < mo->m; k++)
            memset(ret_g + (size_t)k * ldg, 0, nb * sizeof(double));
        return 0;
    }
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, nb, mo->m, mo->nl, 1.0, F, ld, mo->phi_l,
                mo->nl, 0.0, ret_g, ldg);
    return 0;
}

int sim_modal_trial(struct sim_modal *mo, const double *g1)
{
    if (!mo || mo->m < 1 || !g1)
        return -EINVAL;
    for (int k = 0; k < mo->m; k++)
        mode_step(mo->tmap + k * 15, mo->x[k], mo->v[k], mo->a[k], mo->g0[k], g1[k], &mo->tx[k],
                  &mo->tv[k], &mo->ta[k]);
    for (int i = 0; i < mo->nout; i++) {
        double s = 0;
        for (int k = 0; k < mo->m; k++)
            s += mo->phi_out[k * mo->nout + i] * mo->ta[k];
        mo->tout[i] = s;
    }
    memcpy(mo->tmp, g1, mo->m * sizeof(double));
    return 0;
}

void sim_modal_commit(struct sim_modal *mo)
{
    memcpy(mo->x, mo->tx, mo->m * sizeof(double));
    memcpy(mo->v, mo->tv, mo->m * sizeof(double));
    memcpy(mo->a, mo->ta, mo->m * sizeof(double));
    memcpy(mo->g0, mo->tmp, mo->m * sizeof(double));
}

double sim_modal_trial_disp(const struct sim_modal *mo, const double *w)
{
    double s = 0;
    for (int k = 0; k < mo->m; k++)
        s += w[k] * mo->tx[k];
    return s;
}

const double *sim_modal_trial_out_acc(const struct sim_modal *mo)
{
    return mo->tout;
}

int sim_modal_m(const struct sim_modal *mo)
{
    return mo->m;
}

const double *sim_modal_phi(const struct sim_modal *mo)
{
    return mo->phi;
}

double sim_modal_disp(const struct sim_modal *mo, int i)
{
    double s = 0;
    for (int k = 0; k < mo->m; k++)
        s += mo->phi[(size_t)k * mo->n + i] * mo->x[k];
    return s;
}
