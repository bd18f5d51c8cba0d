/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_envcomp_state: the internal state of scd_envcomp, shared by scd_envcomp.c (the numbers)
 * and scd_envcomp_json.c (persistence and the health summary). Not for other modules. */
#ifndef SCD_ENVCOMP_STATE_H
#define SCD_ENVCOMP_STATE_H

#include "daemon/lib/scd_envcomp.h"

/* One training window. */
struct scd_envcomp_row {
    uint64_t seq;
    double x[SCD_ENVCOMP_MAX_X];   /* filtered temperatures, degC (NaN: node never seen) */
    double lf[SCD_ENVCOMP_MAX_LF]; /* filtered ln f2, ln f3 [2 x n_tau] (NaN: not measured) */
    double y[SCD_ENVCOMP_NY];      /* ln f1, ln |MSR| */
    double dm[SCD_ENVCOMP_NSIG];   /* daily means (scd_envcomp.h), NaN: none */
    unsigned trust;                /* bit i: node i trusted in this window */
};

/* One window's inputs in the daily-mean ring (slot seq % mean_windows). */
struct scd_envcomp_ring {
    bool have;
    uint64_t seq;
    double v[SCD_ENVCOMP_NSIG]; /* raw inputs, NaN: none */
};

struct scd_envcomp {
    struct scd_envcomp_params p;
    /* filters and node checks (carry on through a reset) */
    bool have_seq;
    uint64_t last_seq;
    bool have_filt[SCD_ENVCOMP_MAX_NODES];
    double filt[SCD_ENVCOMP_MAX_NODES][SCD_ENVCOMP_MAX_TAU]; /* degC */
    bool have_lfilt[2];
    double lfilt[2][SCD_ENVCOMP_MAX_TAU]; /* ln f2, ln f3 filtered */
    bool have_ref[SCD_ENVCOMP_MAX_NODES];
    double stuck_ref[SCD_ENVCOMP_MAX_NODES]; /* degC, start of the current still run */
    unsigned stuck_run[SCD_ENVCOMP_MAX_NODES];
    unsigned flags[SCD_ENVCOMP_MAX_NODES];
    struct scd_envcomp_ring ring[SCD_ENVCOMP_MAX_MEAN]; /* daily means (carry on too) */
    /* the latest executed window, for scd_envcomp_learn (not persisted) */
    bool have_last;
    enum scd_envcomp_status last_status;
    struct scd_envcomp_row last;
    /* training rows, [n_rows] oldest first, capacity SCD_ENVCOMP_MAX_TRAIN */
    unsigned n_rows;
    unsigned n_fit; /* rows[0..n_fit-1] are the model's (trained) */
    struct scd_envcomp_row *rows;
    struct scd_envcomp_row *rows_tmp; /* same capacity: scd_envcomp_from_json parses into it */
    /* the model: fitted on `used` nodes (bit mask; covariates) or on ln f2, ln f3 */
    bool trained;
    enum scd_envcomp_mode model_mode;
    unsigned used;
    struct scd_envcomp_fit fit[SCD_ENVCOMP_NY];
    /* the model refitted without nodes that went bad (not persisted: rebuilt from the rows) */
    unsigned alt_used; /* 0 = none */
    struct scd_envcomp_fit alt[SCD_ENVCOMP_NY];
    /* LAPACK workspace, sized in _new */
    double *a;  /* [lda x MAX_X] column-major */
    double *bm; /* [lda x NY] */
    double *work;
    int lwork;
};

/* Fit both quantities on rows[0..n-1] with the features feat[0..nf-1] (columns with no spread
 * are dropped) into fit[NY]. 0, -EDOM (too few rows for the features: the overfitting guard, or
 * LAPACK refused a rank-deficient system), -EINVAL. */
int scd_envcomp_fit_rows(struct scd_envcomp *e, enum scd_envcomp_mode mode, const int *feat,
                         unsigned nf, unsigned n, struct scd_envcomp_fit *fit);
/* scd_envcomp_learn.c: the window's raw inputs (ln f2, ln f3 in lf[2]) into the daily-mean ring
 * and the daily means into dm[NSIG]; the range of rows[0..n-1]'s daily means of the inputs of
 * the features feat[0..nf-1] into fit->mmin, mmax. */
void scd_envcomp_step_means(struct scd_envcomp *e, const struct scd_envcomp_input *in,
                            const double *lf, double *dm);
void scd_envcomp_mean_ranges(const struct scd_envcomp *e, enum scd_envcomp_mode mode,
                             const int *feat, unsigned nf, unsigned n, struct scd_envcomp_fit *fit);
/* Feature list of a mode and node mask into feat[MAX_X]; returns its length. */
unsigned scd_envcomp_feature_list(const struct scd_envcomp *e, enum scd_envcomp_mode mode,
                                  unsigned nodes, int *feat);

#endif
