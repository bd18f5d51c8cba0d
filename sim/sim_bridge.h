/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_bridge: bridge description files (sim/bridge-model.md, "Bridge description files").
 *
 * An INI file (the syntax of scourd.conf: [section], key = value, ';' or '#' comments) that
 * sets every field of struct sim_model_params, declares which parameters are uncertain on the
 * real bridge and may be fitted ([fit]), and, once `bridge-sim fit` has run, the fit's result
 * ([fitted]: the covariance of the fitted parameters). Versioned: `[bridge] format = 1`.
 * A key left out keeps the reference configuration's value (sim_model_params_default), so the
 * file of the paper's bridge is the one `sim_bridge_write` prints for the defaults.
 *
 * Reading refuses, with "FILE:LINE: [section] key: problem", an unknown section or key, a key
 * given twice, a malformed or out-of-range number, and inconsistent values (a length off the
 * element mesh, a sensor outside its span or off a node, a fitted parameter outside its bounds,
 * a covariance entry naming a parameter that is not fitted). Numbers follow drivers/drv_text.h
 * (C locale). Writing prints every key with the shortest text that reads back to the same double
 * (round trip exact).
 *
 * Fit parameters are named fields of the model: soil_k (p-y modulus gradient, N/m^3), z_peak
 * (t-z displacement at t_max, m: the vertical springs scale with 1 / z_peak), spring_multiplier
 * (scales every spring: the soil of a layered profile), and <member>_ei
 * (N m^2) and <member>_mass (kg/m) for the members deck, lhs_columns, pier, rhs_columns,
 * lhs_piles, pier_piles, rhs_piles. A fit works on ln(value), so bounds are > 0 and the
 * covariance is of the logarithms (its diagonal is the squared relative standard error).
 *
 * Library code: no logging; messages go to the caller's buffer.
 */
#ifndef SIM_BRIDGE_H
#define SIM_BRIDGE_H

#include <stddef.h>
#include <stdio.h>

#include "sim/sim_model.h"

#define SIM_BRIDGE_FORMAT   1  /* the [bridge] format this code reads and writes */
#define SIM_BRIDGE_MAX_FIT  8  /* fitted parameters at most */
#define SIM_BRIDGE_NAME_MAX 64 /* [bridge] name, bytes with the NUL */
#define SIM_BRIDGE_LINE_MAX 400

enum sim_bridge_param {
    SIM_BRIDGE_SOIL_K = 0,
    SIM_BRIDGE_Z_PEAK,
    SIM_BRIDGE_SPRINGS,   /* spring_multiplier: scales every soil spring (layered profiles too) */
    SIM_BRIDGE_MEMBER_EI, /* + member index */
    SIM_BRIDGE_MEMBER_MASS = SIM_BRIDGE_MEMBER_EI + SIM_MEMBER_COUNT, /* + member index */
    SIM_BRIDGE_NPARAMS = SIM_BRIDGE_MEMBER_MASS + SIM_MEMBER_COUNT,
};

/* Name of a parameter ("soil_k", "deck_ei", ...), NULL when out of range. */
const char *sim_bridge_param_name(int param);
/* Parameter index from its name, or -EINVAL. */
int sim_bridge_param_find(const char *name, size_t len);
/* Value of a parameter in p (SI units, see the top). */
double sim_bridge_param_get(const struct sim_model_params *p, int param);
void sim_bridge_param_set(struct sim_model_params *p, int param, double v);

struct sim_bridge_fitparam {
    int param;     /* enum sim_bridge_param */
    double lo, hi; /* bounds, same unit as the parameter, 0 < lo < hi */
};

struct sim_bridge {
    char name[SIM_BRIDGE_NAME_MAX]; /* [bridge] name (may be empty) */
    struct sim_model_params p;
    size_t nfit;
    struct sim_bridge_fitparam fit[SIM_BRIDGE_MAX_FIT]; /* [fit] parameter lines, in order */
    /* [fitted]: present when a fit has written it. cov_log[i * nfit + j] is the covariance of
     * ln(fit[i]) and ln(fit[j]) ([nfit x nfit], symmetric). A parameter the data could not pin
     * (identified[i] = 0) carries the variance of a uniform distribution over its bounds,
     * (ln hi - ln lo)^2 / 12, and no covariance with the others. */
    int fitted;
    double cov_log[SIM_BRIDGE_MAX_FIT * SIM_BRIDGE_MAX_FIT];
    int identified[SIM_BRIDGE_MAX_FIT];
    double chi2;        /* weighted sum of squared residuals of the fit */
    int n_observations; /* observations fitted */
};

/* The reference configuration (the paper's bridge), no fit parameters. */
void sim_bridge_default(struct sim_bridge *ret);

/* Parses text (NUL-terminated); name is the file name used in messages. Returns 0 (ret filled
 * in), -EINVAL with err = "NAME:LINE: [section] key: problem" (ret untouched), -ENOMEM. */
int sim_bridge_parse_string(const char *text, const char *name, struct sim_bridge *ret, char *err,
                            size_t errlen);
/* Reads a file (at most 1 MiB). The same, plus -errno of open/read with err saying so. */
int sim_bridge_read(const char *path, struct sim_bridge *ret, char *err, size_t errlen);

/* Writes b as a bridge file. Returns 0 or -EIO. */
int sim_bridge_write(FILE *f, const struct sim_bridge *b);
/* Writes b to path atomically (a temporary file in the same directory, fsync, rename): either
 * the whole new file or, on failure, no change. 0 or -errno. */
int sim_bridge_write_file(const char *path, const struct sim_bridge *b);

#endif
