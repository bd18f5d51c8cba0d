/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_fit: Levenberg-Marquardt model updating on the eigen analysis (sim_fit.h). */
#include "sim/sim_fit.h"

#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "sim/sim_eigen.h"

#define FD_STEP     1e-3 /* central-difference step in ln(parameter) */
#define MAX_ITER    200
#define ID_FRACTION 0.5 /* identified: se <= this fraction of the prior sd */
#define REACH_SIGMA 3.0 /* a |residual| above this at the solution: cannot reach */
#define NMODES      6

static const char *const kind_names[SIM_FIT_NKINDS] = {"f1", "f2", "f3", "msr", "msr_s3"};

const char *sim_fit_kind_name(int kind)
{
    return kind >= 0 && kind < SIM_FIT_NKINDS ? kind_names[kind] : NULL;
}

int sim_fit_kind_find(const char *name)
{
    for (int i = 0; i < SIM_FIT_NKINDS; i++)
        if (!strcmp(name, kind_names[i]))
            return i;
    return -EINVAL;
}

int sim_fit_model_values(const struct sim_model_params *p, const struct sim_state *s,
                         double ret[SIM_FIT_NKINDS])
{
    struct sim_model *m = NULL;
    struct sim_eigen *e = NULL;
    int r = sim_model_new(p, &m);
    if (r == 0)
        r = sim_model_set_state(m, s);
    if (r == 0)
        r = sim_eigen_new(sim_model_n(m), sim_model_kd(m), NMODES, SIM_EIGEN_DEFAULT, &e);
    struct sim_modes md;
    if (r == 0)
        r = sim_eigen_solve(e, m, &md);
    if (r == 0) {
        ret[SIM_FIT_F1] = md.f_sway_hz;
        ret[SIM_FIT_F2] = md.f_hz[1];
        ret[SIM_FIT_F3] = md.f_hz[2];
        ret[SIM_FIT_MSR] = md.msr;
        ret[SIM_FIT_MSR_S3] = md.msr_s3;
    }
    sim_eigen_free(e);
    sim_model_free(m);
    return r;
}

struct problem {
    const struct sim_bridge *b;
    const struct sim_state *s;
    const struct sim_fit_obs *obs;
    size_t nobs;
    struct sim_fit_report *rep;
    double lo[SIM_BRIDGE_MAX_FIT], hi[SIM_BRIDGE_MAX_FIT]; /* ln bounds */
};

/* Normalised residuals at ln-parameters x[nfit] (all of them). */
static int residuals(const struct problem *pb, const double *x, double *ret_r)
{
    struct sim_model_params p = pb->b->p;
    for (size_t j = 0; j < pb->b->nfit; j++)
        sim_bridge_param_set(&p, pb->b->fit[j].param, exp(x[j]));
    double v[SIM_FIT_NKINDS];
    int r = sim_fit_model_values(&p, pb->s, v);
    pb->rep->evaluations++;
    if (r < 0)
        return r;
    for (size_t i = 0; i < pb->nobs; i++)
        ret_r[i] = (v[pb->obs[i].kind] - pb->obs[i].value) / pb->obs[i].se;
    return 0;
}

static double sumsq(const double *r, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += r[i] * r[i];
    return s;
}

/* Jacobian of the residuals for the parameters listed in idx[nf], column-major [nobs x nf]. */
static int jacobian(const struct problem *pb, const double *x, const int *idx, size_t nf,
                    double *ret_j)
{
    double xp[SIM_BRIDGE_MAX_FIT], rp[SIM_FIT_MAX_OBS], rm[SIM_FIT_MAX_OBS];
    for (size_t k = 0; k < nf; k++) {
        memcpy(xp, x, sizeof(xp));
        xp[idx[k]] = x[idx[k]] + FD_STEP;
        int r = residuals(pb, xp, rp);
        if (r < 0)
            return r;
        xp[idx[k]] = x[idx[k]] - FD_STEP;
        r = residuals(pb, xp, rm);
        if (r < 0)
            return r;
        for (size_t i = 0; i < pb->nobs; i++)
            ret_j[k * pb->nobs + i] = (rp[i] - rm[i]) / (2 * FD_STEP);
    }
    return 0;
}

/* LM over the free parameters idx[nf]; x (all nfit) updated in place. */
static int lm(const struct problem *pb, double *x, const int *idx, size_t nf)
{
    size_t n = pb->nobs, rows = n + nf;
    double r[SIM_FIT_MAX_OBS], rn[SIM_FIT_MAX_OBS];
    double J[SIM_FIT_MAX_OBS * SIM_BRIDGE_MAX_FIT];
    double A[(SIM_FIT_MAX_OBS + SIM_BRIDGE_MAX_FIT) * SIM_BRIDGE_MAX_FIT];
    double rhs[SIM_FIT_MAX_OBS + SIM_BRIDGE_MAX_FIT], sv[SIM_BRIDGE_MAX_FIT];
    int rc = residuals(pb, x, r);
    if (rc < 0)
        return rc;
    double chi2 = sumsq(r, n), lambda = 1e-3;
    int jac_fresh = 0;
    for (int it = 0; it < MAX_ITER; it++) {
        pb->rep->iterations++;
        if (!jac_fresh) {
            rc = jacobian(pb, x, idx, nf, J);
            if (rc < 0)
                return rc;
            jac_fresh = 1;
        }
        if (chi2 < 1e-24)
            return 0;
        /* scaling D = sqrt(diag(J'J)), floored so that an insensitive parameter stays put */
        double d[SIM_BRIDGE_MAX_FIT], dmax = 0;
        for (size_t k = 0; k < nf; k++) {
            d[k] = sqrt(sumsq(J + k * n, n));
            dmax = d[k] > dmax ? d[k] : dmax;
        }
        for (size_t k = 0; k < nf; k++)
            if (d[k] < 1e-6 * dmax || d[k] == 0)
                d[k] = dmax > 0 ? 1e-6 * dmax : 1;
        memset(A, 0, sizeof(A));
        for (size_t k = 0; k < nf; k++) {
            for (size_t i = 0; i < n; i++)
                A[k * rows + i] = J[k * n + i];
            A[k * rows + n + k] = sqrt(lambda) * d[k];
        }
        for (size_t i = 0; i < rows; i++)
            rhs[i] = i < n ? -r[i] : 0;
        lapack_int rank;
        lapack_int info = LAPACKE_dgelsd(LAPACK_COL_MAJOR, (lapack_int)rows, (lapack_int)nf, 1, A,
                                         (lapack_int)rows, rhs, (lapack_int)rows, sv, -1.0, &rank);
        if (info != 0)
            return -EDOM;
        double xn[SIM_BRIDGE_MAX_FIT], step = 0;
        memcpy(xn, x, sizeof(xn));
        for (size_t k = 0; k < nf; k++) {
            int j = idx[k];
            double v = x[j] + rhs[k];
            v = v < pb->lo[j] ? pb->lo[j] : v > pb->hi[j] ? pb->hi[j] : v;
            step = fmax(step, fabs(v - x[j]));
            xn[j] = v;
        }
        rc = residuals(pb, xn, rn);
        if (rc < 0)
            return rc;
        double chi2n = sumsq(rn, n);
        if (chi2n <= chi2) {
            double gain = chi2 - chi2n;
            memcpy(x, xn, sizeof(xn));
            memcpy(r, rn, sizeof(r));
            chi2 = chi2n;
            lambda = fmax(lambda / 3, 1e-12);
            jac_fresh = 0;
            if (step < 1e-9 || gain <= 1e-9 * (1 + chi2) || chi2 < 1e-12)
                return 0;
        } else {
            lambda *= 4;
            if (lambda > 1e12)
                return 0; /* no descent left from here: a (possibly bound-held) minimum */
        }
    }
    return -ETIMEDOUT;
}

/* Symmetric inverse of a small SPD matrix a[n x n] in place (Cholesky). 0 or -EDOM. */
static int spd_inverse(double *a, int n)
{
    if (n == 0)
        return 0;
    if (LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', n, a, n) != 0 ||
        LAPACKE_dpotri(LAPACK_COL_MAJOR, 'U', n, a, n) != 0)
        return -EDOM;
    for (int j = 0; j < n; j++)
        for (int i = j + 1; i < n; i++)
            a[j * n + i] = a[i * n + j];
    return 0;
}

/* Singular values of J [n x nf] (descending) into ret_sv[nf]. */
static int singular_values(const double *J, size_t n, size_t nf, double *ret_sv)
{
    double a[SIM_FIT_MAX_OBS * SIM_BRIDGE_MAX_FIT], u[1], vt[1];
    double s[SIM_BRIDGE_MAX_FIT] = {0}, superb[SIM_BRIDGE_MAX_FIT];
    memcpy(a, J, n * nf * sizeof(double));
    lapack_int info = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'N', (lapack_int)n, (lapack_int)nf, a,
                                     (lapack_int)n, s, u, 1, vt, 1, superb);
    if (info != 0)
        return -EDOM;
    size_t ns = n < nf ? n : nf;
    for (size_t k = 0; k < nf; k++)
        ret_sv[k] = k < ns ? s[k] : 0;
    return 0;
}

/* Posterior standard deviation of each of the nf parameters, with the uniform prior over the
 * bounds taken as a Gaussian of the same variance: (J'J + diag(1 / prior_sd^2))^-1. Well defined
 * whatever the rank of J; a parameter the data do not inform keeps its prior sd. */
static int posterior_sd(const double *J, size_t n, size_t nf, const double *prior_sd,
                        double *ret_sd)
{
    double A[SIM_BRIDGE_MAX_FIT * SIM_BRIDGE_MAX_FIT];
    for (size_t a = 0; a < nf; a++)
        for (size_t c = 0; c < nf; c++) {
            double t = 0;
            for (size_t i = 0; i < n; i++)
                t += J[a * n + i] * J[c * n + i];
            if (a == c)
                t += 1 / (prior_sd[a] * prior_sd[a]);
            A[c * nf + a] = t;
        }
    int r = spd_inverse(A, (int)nf);
    if (r < 0)
        return r;
    for (size_t a = 0; a < nf; a++)
        ret_sd[a] = sqrt(A[a * nf + a]);
    return 0;
}

int sim_fit_run(const struct sim_bridge *b, const struct sim_state *s,
                const struct sim_fit_obs *obs, size_t nobs, struct sim_bridge *ret_fitted,
                struct sim_fit_report *rep)
{
    struct sim_fit_report dummy;
    if (!rep)
        rep = &dummy;
    memset(rep, 0, sizeof(*rep));
    if (!b || !s || !obs || !ret_fitted || b->nfit < 1 || b->nfit > SIM_BRIDGE_MAX_FIT ||
        nobs < 1 || nobs > SIM_FIT_MAX_OBS)
        return -EINVAL;
    for (size_t i = 0; i < nobs; i++)
        if (obs[i].kind < 0 || obs[i].kind >= SIM_FIT_NKINDS || !isfinite(obs[i].value) ||
            !(obs[i].se > 0) || !isfinite(obs[i].se))
            return -EINVAL;
    rep->nobs = nobs;
    struct problem pb = {b, s, obs, nobs, rep, {0}, {0}};
    size_t nfit = b->nfit;
    double x[SIM_BRIDGE_MAX_FIT] = {0}, x0[SIM_BRIDGE_MAX_FIT] = {0}, prior_sd[SIM_BRIDGE_MAX_FIT];
    for (size_t j = 0; j < nfit; j++) {
        pb.lo[j] = log(b->fit[j].lo);
        pb.hi[j] = log(b->fit[j].hi);
        x[j] = x0[j] = log(sim_bridge_param_get(&b->p, b->fit[j].param));
        prior_sd[j] = (pb.hi[j] - pb.lo[j]) / sqrt(12.0);
        rep->identified[j] = 1;
    }
    int idx[SIM_BRIDGE_MAX_FIT];
    double J[SIM_FIT_MAX_OBS * SIM_BRIDGE_MAX_FIT] = {0}, se[SIM_BRIDGE_MAX_FIT] = {0};
    int all[SIM_BRIDGE_MAX_FIT];
    for (size_t j = 0; j < nfit; j++)
        all[j] = (int)j;
    int fitted_set = 0; /* LM has run on the current set of free parameters */
    for (;;) {
        size_t nf = 0;
        double psd[SIM_BRIDGE_MAX_FIT];
        for (size_t j = 0; j < nfit; j++)
            if (rep->identified[j]) {
                psd[nf] = prior_sd[j];
                idx[nf++] = (int)j;
            }
        if (nf == 0)
            break;
        int r = jacobian(&pb, x, idx, nf, J);
        if (r == 0)
            r = posterior_sd(J, nobs, nf, psd, se);
        if (r < 0)
            return r;
        /* the least identified of the free ones, if any fails the test */
        int worst = -1;
        double worst_ratio = ID_FRACTION;
        for (size_t k = 0; k < nf; k++) {
            double ratio = se[k] / psd[k];
            if (ratio > worst_ratio) {
                worst_ratio = ratio;
                worst = (int)k;
            }
        }
        if (worst >= 0) {
            rep->identified[idx[worst]] = 0;
            for (size_t j = 0; j < nfit; j++) /* restart from the file's values */
                x[j] = x0[j];
            fitted_set = 0;
            continue;
        }
        if (fitted_set)
            break;
        r = lm(&pb, x, idx, nf);
        if (r < 0) {
            for (size_t j = 0; j < nfit; j++)
                rep->value[j] = exp(x[j]);
            return r;
        }
        fitted_set = 1; /* and assess again at the solution */
    }
    /* final residuals, the singular values over all parameters, the joint covariance */
    double res[SIM_FIT_MAX_OBS] = {0}, Jall[SIM_FIT_MAX_OBS * SIM_BRIDGE_MAX_FIT] = {0};
    int r = residuals(&pb, x, res);
    if (r == 0)
        r = jacobian(&pb, x, all, nfit, Jall);
    if (r == 0)
        r = singular_values(Jall, nobs, nfit, rep->singular);
    if (r < 0)
        return r;
    rep->chi2 = sumsq(res, nobs);
    rep->worst_obs = 0;
    struct sim_model_params p = b->p;
    for (size_t j = 0; j < nfit; j++) /* an unidentified one keeps the file's value exactly */
        if (rep->identified[j])
            sim_bridge_param_set(&p, b->fit[j].param, exp(x[j]));
    double v[SIM_FIT_NKINDS];
    r = sim_fit_model_values(&p, s, v);
    if (r < 0)
        return r;
    for (size_t i = 0; i < nobs; i++) {
        rep->residual[i] = res[i];
        rep->model[i] = v[obs[i].kind];
        if (fabs(res[i]) > fabs(res[rep->worst_obs]))
            rep->worst_obs = (int)i;
    }
    for (size_t j = 0; j < nfit; j++) {
        rep->value[j] = sim_bridge_param_get(&p, b->fit[j].param);
        rep->at_bound[j] = x[j] <= pb.lo[j] + 1e-12 ? -1 : x[j] >= pb.hi[j] - 1e-12 ? 1 : 0;
    }
    /* covariance: identified block A^-1, A = Ji'Ji; unidentified Su = prior variance;
       cross terms through G = -A^-1 Ji'Ju */
    size_t ni = 0, nu = 0;
    int ii[SIM_BRIDGE_MAX_FIT], iu[SIM_BRIDGE_MAX_FIT];
    for (size_t j = 0; j < nfit; j++) {
        if (rep->identified[j])
            ii[ni++] = (int)j;
        else
            iu[nu++] = (int)j;
    }
    double A[SIM_BRIDGE_MAX_FIT * SIM_BRIDGE_MAX_FIT] = {0};
    for (size_t a = 0; a < ni; a++)
        for (size_t c = 0; c < ni; c++) {
            double t = 0;
            for (size_t i = 0; i < nobs; i++)
                t += Jall[ii[a] * nobs + i] * Jall[ii[c] * nobs + i];
            A[c * ni + a] = t;
        }
    if (spd_inverse(A, (int)ni) < 0)
        return -EDOM;
    double G[SIM_BRIDGE_MAX_FIT * SIM_BRIDGE_MAX_FIT] = {0}; /* [ni x nu] col-major */
    for (size_t u = 0; u < nu; u++)
        for (size_t a = 0; a < ni; a++) {
            double t = 0;
            for (size_t c = 0; c < ni; c++) {
                double jtj = 0;
                for (size_t i = 0; i < nobs; i++)
                    jtj += Jall[ii[c] * nobs + i] * Jall[iu[u] * nobs + i];
                t -= A[c * ni + a] * jtj;
            }
            G[u * ni + a] = t;
        }
    struct sim_bridge out = *b;
    out.p = p;
    out.fitted = 1;
    out.chi2 = rep->chi2;
    out.n_observations = (int)nobs;
    memset(out.cov_log, 0, sizeof(out.cov_log));
    for (size_t j = 0; j < nfit; j++)
        out.identified[j] = rep->identified[j];
    for (size_t a = 0; a < ni; a++)
        for (size_t c = 0; c < ni; c++) {
            double t = A[c * ni + a];
            for (size_t u = 0; u < nu; u++)
                t += G[u * ni + a] * G[u * ni + c] * prior_sd[iu[u]] * prior_sd[iu[u]];
            out.cov_log[ii[a] * nfit + ii[c]] = t;
        }
    for (size_t u = 0; u < nu; u++) {
        double su = prior_sd[iu[u]] * prior_sd[iu[u]];
        out.cov_log[iu[u] * nfit + iu[u]] = su;
        for (size_t a = 0; a < ni; a++)
            out.cov_log[ii[a] * nfit + iu[u]] = out.cov_log[iu[u] * nfit + ii[a]] =
                G[u * ni + a] * su;
    }
    for (size_t j = 0; j < nfit; j++)
        rep->rel_se[j] = sqrt(out.cov_log[j * nfit + j]);
    if (fabs(res[rep->worst_obs]) > REACH_SIGMA)
        return -EDOM;
    *ret_fitted = out;
    return 0;
}
