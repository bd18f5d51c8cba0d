/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_calib: calibration curve and its band from a fitted bridge (sim_calib.h). */
#include "sim/sim_calib.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_eigen.h"

#define FD_STEP 1e-3
#define NMODES  6

int sim_calib_curve(const struct sim_model_params *p, const struct sim_temps *t,
                    const double *depths, size_t n, double *ret_msr, double *ret_f_hz)
{
    struct sim_model *m = NULL;
    struct sim_eigen *e = NULL;
    int r = sim_model_new(p, &m);
    if (r == 0)
        r = sim_eigen_new(sim_model_n(m), sim_model_kd(m), NMODES, SIM_EIGEN_DEFAULT, &e);
    for (size_t i = 0; r == 0 && i < n; i++) {
        struct sim_state s = {.scour_m = depths[i], .temp = *t};
        struct sim_modes md;
        r = sim_model_set_state(m, &s);
        if (r == 0)
            r = sim_eigen_solve(e, m, &md);
        if (r == 0) {
            ret_msr[i] = md.msr;
            ret_f_hz[i] = md.f_sway_hz;
        }
    }
    sim_eigen_free(e);
    sim_model_free(m);
    return r;
}

int sim_calib_band(const struct sim_bridge *b, const struct sim_temps *t, const double *depths,
                   size_t n, struct sim_calib_band *ret)
{
    if (!b || !b->fitted || b->nfit < 1 || n < 2 || depths[0] != 0.0)
        return -EINVAL;
    size_t nf = b->nfit;
    /* per quantity (msr, f, r_msr, r_f) and depth: gradient over the nf ln-parameters */
    double *msr0 = calloc(n, sizeof(double)), *f0 = calloc(n, sizeof(double));
    double *mp = calloc(n, sizeof(double)), *fp = calloc(n, sizeof(double));
    double *mm = calloc(n, sizeof(double)), *fm = calloc(n, sizeof(double));
    double *g = calloc(4 * n * nf, sizeof(double)); /* g[(q * n + i) * nf + j] */
    int r = -ENOMEM;
    if (!msr0 || !f0 || !mp || !fp || !mm || !fm || !g)
        goto out;
    r = sim_calib_curve(&b->p, t, depths, n, msr0, f0);
    for (size_t j = 0; r == 0 && j < nf; j++) {
        struct sim_model_params q = b->p;
        int k = b->fit[j].param;
        double v = sim_bridge_param_get(&b->p, k);
        sim_bridge_param_set(&q, k, v * exp(FD_STEP));
        r = sim_calib_curve(&q, t, depths, n, mp, fp);
        if (r < 0)
            break;
        sim_bridge_param_set(&q, k, v * exp(-FD_STEP));
        r = sim_calib_curve(&q, t, depths, n, mm, fm);
        if (r < 0)
            break;
        for (size_t i = 0; i < n; i++) {
            g[(0 * n + i) * nf + j] = (mp[i] - mm[i]) / (2 * FD_STEP);
            g[(1 * n + i) * nf + j] = (fp[i] - fm[i]) / (2 * FD_STEP);
            g[(2 * n + i) * nf + j] = (mp[i] / mp[0] - mm[i] / mm[0]) / (2 * FD_STEP);
            g[(3 * n + i) * nf + j] = (fp[i] / fp[0] - fm[i] / fm[0]) / (2 * FD_STEP);
        }
    }
    if (r < 0)
        goto out;
    for (size_t i = 0; i < n; i++) {
        double var[4];
        for (int q = 0; q < 4; q++) {
            const double *gi = g + (q * n + i) * nf;
            double s = 0;
            for (size_t a = 0; a < nf; a++)
                for (size_t c = 0; c < nf; c++)
                    s += gi[a] * b->cov_log[a * nf + c] * gi[c];
            var[q] = s > 0 ? s : 0;
        }
        struct sim_calib_band *o = &ret[i];
        o->r_msr = msr0[i] / msr0[0] - 1;
        o->r_f = f0[i] / f0[0] - 1;
        o->sd_msr = sqrt(var[0]);
        o->sd_f_hz = sqrt(var[1]);
        o->sd_r_msr = sqrt(var[2]);
        o->sd_r_f = sqrt(var[3]);
        /* local slope d r_msr / d depth: central inside, one-sided at the ends */
        size_t a = i > 0 ? i - 1 : i, c = i + 1 < n ? i + 1 : i;
        double slope = (msr0[c] - msr0[a]) / msr0[0] / (depths[c] - depths[a]);
        o->sd_depth_m = slope != 0 ? o->sd_r_msr / fabs(slope) : NAN;
    }
out:
    free(msr0);
    free(f0);
    free(mp);
    free(fp);
    free(mm);
    free(fm);
    free(g);
    return r;
}
