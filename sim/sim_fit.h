/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_fit: model updating. Adjusts the [fit] parameters of a bridge file (sim_bridge.h) so that
 * the model's modal quantities match measured ones, and says how well the data pin each.
 *
 * Observations (enum sim_fit_kind): f1 the frequency of the global sway mode (what scourd's FDD
 * measures as f), f2 and f3 the second and third natural frequencies by rank, msr =
 * phi(S1)/phi(S2) and msr_s3 = phi(S3)/phi(S2) of the sway mode; each with its standard error.
 *
 * Method: weighted least squares in x = ln(parameter), residual r_i = (model_i - y_i) / se_i,
 * Levenberg-Marquardt with a central-difference Jacobian (step 1e-3 in x: about 1e-6 relative
 * truncation error, above the eigen solver's round-off), each step the least-squares solution of
 * the damped system [J; sqrt(lambda) D] dx = [-r; 0] by LAPACKE_dgelsd (SVD based, so a
 * rank-deficient J gives the minimum-norm step), parameters kept within their bounds.
 * Identifiability at the solution: singular values of J (LAPACKE_dgesvd). A parameter is
 * identified when its standard error from the pseudo-inverse (J'J)^+ is at most half of its
 * prior standard deviation (uniform over the bounds: (ln hi - ln lo) / sqrt(12)) and it has no
 * component in the null space (relative singular value < 1e-8). The least identified parameter
 * is then fixed at the file's value and the fit repeated on the others, until every free one is
 * identified. The covariance written is the joint one: (J_i'J_i)^-1 for the identified ones plus
 * what the fixed ones' prior variance carries into them through the fit, G S_u G' with
 * G = -(J_i'J_i)^-1 J_i'J_u (no scaling by chi2: the standard errors are taken as given).
 *
 * No logging; the report says what happened.
 */
#ifndef SIM_FIT_H
#define SIM_FIT_H

#include <stddef.h>

#include "sim/sim_bridge.h"
#include "sim/sim_model.h"

enum sim_fit_kind {
    SIM_FIT_F1 = 0, /* sway-mode frequency, Hz */
    SIM_FIT_F2,     /* second natural frequency by rank, Hz */
    SIM_FIT_F3,     /* third, Hz */
    SIM_FIT_MSR,    /* phi(S1)/phi(S2) of the sway mode */
    SIM_FIT_MSR_S3, /* phi(S3)/phi(S2) of the sway mode */
    SIM_FIT_NKINDS
};

#define SIM_FIT_MAX_OBS 16

const char *sim_fit_kind_name(int kind); /* "f1", ..., NULL out of range */
int sim_fit_kind_find(const char *name); /* kind, or -EINVAL */

struct sim_fit_obs {
    int kind;     /* enum sim_fit_kind */
    double value; /* measured */
    double se;    /* its standard error, > 0 */
};

/* All quantities of enum sim_fit_kind for the model of p in state s: ret[SIM_FIT_NKINDS].
 * 0, or the error of sim_model_new / sim_eigen_solve. */
int sim_fit_model_values(const struct sim_model_params *p, const struct sim_state *s,
                         double ret[SIM_FIT_NKINDS]);

struct sim_fit_report {
    int iterations;                      /* LM iterations, all rounds */
    int evaluations;                     /* model evaluations */
    double chi2;                         /* sum of squared normalised residuals at the end */
    size_t nobs;                         /* as given */
    double model[SIM_FIT_MAX_OBS];       /* model values at the solution, [nobs] */
    double residual[SIM_FIT_MAX_OBS];    /* (model - measured) / se, [nobs] */
    double value[SIM_BRIDGE_MAX_FIT];    /* fitted (or, unidentified, the file's) values */
    double rel_se[SIM_BRIDGE_MAX_FIT];   /* sqrt of the ln-variance: relative standard error */
    int identified[SIM_BRIDGE_MAX_FIT];  /* 1 identified, 0 fixed at the file's value */
    int at_bound[SIM_BRIDGE_MAX_FIT];    /* -1 at the lower bound, +1 at the upper, 0 inside */
    double singular[SIM_BRIDGE_MAX_FIT]; /* singular values of the weighted J over all [fit]
                                            parameters at the solution, descending */
    int worst_obs;                       /* index of the largest |residual| */
};

/* Fits b's [fit] parameters to obs[nobs] (1 .. SIM_FIT_MAX_OBS, se > 0) with the model in state
 * s (commissioning: no scour; temperature as measured). On success returns 0 and writes
 * ret_fitted (b with the fitted values and the [fitted] result). Errors (ret_fitted untouched,
 * the report filled in as far as the fit got): -EINVAL bad input (no [fit] parameter, bad
 * observation), -ETIMEDOUT no convergence in 200 iterations, -EDOM a measured value the model
 * cannot reach within the bounds (a |residual| > 3 at the solution; report.worst_obs says
 * which), or the model's error. */
int sim_fit_run(const struct sim_bridge *b, const struct sim_state *s,
                const struct sim_fit_obs *obs, size_t nobs, struct sim_bridge *ret_fitted,
                struct sim_fit_report *report);

#endif
