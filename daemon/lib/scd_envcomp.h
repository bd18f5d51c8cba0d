/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_envcomp: environmental compensation of the window means (issue 11, part 2).
 *
 * Learns, during commissioning, how the window means of f1 and of the MSR move with the
 * environment, and predicts that part for later windows so that the decision engine tests only
 * what the environment does not explain. One linear model per quantity (NY = 2):
 *
 *   y_q = ybar_q + sum_j b_qj (x_j - xbar_j) / sd_j + e,   y_0 = ln f1 (Hz), y_1 = ln |MSR|,
 *
 * with x the covariates of the mode:
 *   SCD_ENVCOMP_COVARIATES: the nodes' air temperatures (degC), each through first-order
 *     low-pass filters of time constants tau_s[0..n_tau-1] (0 = the temperature itself), so that
 *     the regression finds the deck's and the pier's lags: feature j = node * n_tau + t;
 *   SCD_ENVCOMP_OUTPUT_ONLY: ln f2 and ln f3 of the window (the deck's vertical modes, a
 *     thermometer of the deck that scour hardly touches; bridges whose nodes report no
 *     temperature) through the same filters (a lagged deck thermometer stands in for the
 *     slower pier): feature j = q * n_tau + t, q = 0 (f2), 1 (f3); a window without f2 or f3
 *     has none of them (the filters hold);
 *   SCD_ENVCOMP_AUTO: covariates when at least one trusted node spans min_span_c during training,
 *     else output-only when every training window has f2 and f3, else it keeps training.
 *
 * Fit: columns centred and scaled to unit standard deviation (constant columns dropped), ridge
 * penalty lambda = ridge * N on the scaled coefficients (collinear deck nodes, lags), solved by
 * LAPACK dgels on the augmented system [Z; sqrt(lambda) I]; coefficient covariance
 * sigma^2 (R^T R)^-1 (R from that QR, inverted by dtrtri); sigma^2 = RSS / (N - p - 1); R^2 =
 * 1 - RSS / TSS. The model is fitted when train_windows valid windows are in and N >=
 * min_per_param * (p + 1) (overfitting guard); until then the newest max(train_windows,
 * min_per_param * (features + 1)) windows are kept (the state stays bounded). The training
 * range of every feature is kept and a later window with a feature outside [min - margin,
 * max + margin] is SCD_ENVCOMP_OUTSIDE_RANGE: no prediction, the caller says so instead of
 * guessing.
 *
 * Joint range (hidden extrapolation): each feature inside its own range does not make the
 * window's combination of features one the training saw. 48 h of a repeating daily cycle span
 * only a sinusoid and a mean, so the three filtered versions of a node's temperature are
 * collinear in training and the model's response to a change of the daily mean is not
 * identified (the ridge picks it). The window's leverage in the scaled feature space of the fit,
 *
 *   h(x) = z^T (Z^T Z + lambda I)^-1 z = |R^-T z|^2,   z_j = (x_j - xbar_j) / sd_j,
 *
 * (R from the fit's ridge-augmented QR, Z the centred scaled training features) is compared with
 * the largest leverage of the training windows, h_max (the fit's lev_max): a window with
 * h(x) > max_leverage_ratio * h_max is SCD_ENVCOMP_OUTSIDE_RANGE with outside_feature =
 * SCD_ENVCOMP_FEATURE_JOINT. Off the training span h grows as 1 / lambda, inside it as 1 / N:
 * the ratio separates the two. lev_max is recomputed with every fit (and so on a state load,
 * which refits from the rows).
 *
 * Daily mean (hidden extrapolation in time): the model's response to a change of the daily mean
 * is identified only by training data whose daily mean changed. Each window also gets the mean
 * of each input over the last mean_windows windows (a boxcar, so that a daily cycle averages
 * out; NaN unless 3/4 of those windows have a reading and the readings reach back to the first
 * eighth of the span): the air temperature of each node, or
 * ln f2 and ln f3. The fit keeps the range of the training windows' daily means of its inputs,
 * and a window whose daily mean lies more than the margin (range_margin_c, range_margin_rel)
 * outside it is SCD_ENVCOMP_OUTSIDE_RANGE with outside_feature = SCD_ENVCOMP_FEATURE_MEAN(sig).
 * This bounds what an unidentified response to the daily mean can cost (margin x the error of
 * that response) where the joint check does not see it (the mean's change lies mostly inside
 * the span of the daily cycle's features).
 *
 * Learning after the first fit (scd_envcomp_learn, called by the decision engine once the
 * window's verdict is known). The first fit needs only train_windows windows (2 days by
 * default); the weather of those days is rarely all the bridge will see. So the last executed
 * window joins the training rows, when the caller says it shows no sign of scour and its
 * inputs are all trusted, (a) during the learning period (learn_windows windows from the first
 * training row), or (b) after it, when it was outside the training range and learn_outside is
 * set (new weather; a window inside the range adds nothing the model lacks). The model is
 * refitted, with the same mode and inputs, at most once every refit_windows windows, when rows
 * were added since the last fit (n_fit rows in the model). The cost: scour that starts while
 * every window is outside the range, and lasts into the next refit, is learnt as weather; the
 * caller keeps the windows of an active or rising scour alert out. Rows stop at
 * SCD_ENVCOMP_MAX_TRAIN (then the model stays as it is until a rebaseline).
 *
 * Bad temperatures: a node whose temperature is NaN (unknown), outside [temp_min_c, temp_max_c]
 * (absurd) or has moved less than stuck_tol_c over stuck_windows consecutive windows (stuck) is
 * not trusted: it is flagged (scd_envcomp_node_flags) and dropped from the model. A node not
 * trusted in every training window is never used; a used node that goes bad later makes the
 * model be refitted at once without it, from the kept training rows (no allocation). With no
 * trusted node left the mode has no input: SCD_ENVCOMP_NO_INPUT.
 *
 * create / execute / destroy: scd_envcomp_new allocates everything (training rows, LAPACK
 * workspace from an lwork = -1 query); scd_envcomp_execute never allocates.
 */
#ifndef SCD_ENVCOMP_H
#define SCD_ENVCOMP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define SCD_ENVCOMP_MAX_NODES 3
#define SCD_ENVCOMP_MAX_TAU   4
#define SCD_ENVCOMP_MAX_X     12   /* features: MAX_NODES * MAX_TAU */
#define SCD_ENVCOMP_MAX_LF    8    /* output-only features: 2 * MAX_TAU */
#define SCD_ENVCOMP_MAX_TRAIN 2000 /* training windows kept */
#define SCD_ENVCOMP_NY        2    /* y: 0 = ln f1, 1 = ln |MSR| */
#define SCD_ENVCOMP_MAX_MEAN  512  /* windows in the daily mean */
/* inputs of the daily mean: the nodes' temperatures 0..MAX_NODES-1, then ln f2, ln f3 */
#define SCD_ENVCOMP_NSIG   (SCD_ENVCOMP_MAX_NODES + 2)
#define SCD_ENVCOMP_SIG_F2 SCD_ENVCOMP_MAX_NODES

enum scd_envcomp_mode {
    SCD_ENVCOMP_OFF = 0,         /* "off" */
    SCD_ENVCOMP_COVARIATES = 1,  /* "covariates" */
    SCD_ENVCOMP_OUTPUT_ONLY = 2, /* "output-only" */
    SCD_ENVCOMP_AUTO = 3,        /* "auto" (only as a requested mode) */
};

enum scd_envcomp_status {
    SCD_ENVCOMP_ST_OFF = 0,           /* "off" */
    SCD_ENVCOMP_ST_TRAINING = 1,      /* "training": no model yet */
    SCD_ENVCOMP_ST_COMPENSATED = 2,   /* "compensated": prediction given */
    SCD_ENVCOMP_ST_OUTSIDE_RANGE = 3, /* "outside_training_range": no prediction */
    SCD_ENVCOMP_ST_NO_INPUT = 4,      /* "no_input": a covariate of the window is missing */
};

/* Node flags (bits of scd_envcomp_node_flags). */
#define SCD_ENVCOMP_NODE_MISSING 1u /* no temperature */
#define SCD_ENVCOMP_NODE_ABSURD  2u /* outside [temp_min_c, temp_max_c] */
#define SCD_ENVCOMP_NODE_STUCK   4u /* moved < stuck_tol_c over stuck_windows windows */

struct scd_envcomp_params {
    enum scd_envcomp_mode mode;        /* requested mode; OFF: the object is not used */
    unsigned n_nodes;                  /* temperature inputs per window, 0..MAX_NODES */
    unsigned n_tau;                    /* 1..MAX_TAU */
    double tau_s[SCD_ENVCOMP_MAX_TAU]; /* s, >= 0, filter time constants (0 = raw) */
    double dt_s;                       /* s, > 0: time between consecutive sequence numbers */
    unsigned train_windows;            /* valid windows before fitting, 2..MAX_TRAIN */
    unsigned min_per_param;            /* training windows per fitted parameter, >= 1 */
    double min_span_c;                 /* degC, >= 0: covariates need a trusted node spanning it */
    double ridge;                      /* >= 0, lambda = ridge * N on unit-variance columns */
    double range_margin_c;             /* degC, >= 0: tolerance on temperature features */
    double range_margin_rel;           /* >= 0: tolerance on ln f2, ln f3 (0.005 = 0.5 %) */
    double temp_min_c, temp_max_c;     /* degC: plausible air temperatures, min < max */
    unsigned stuck_windows;            /* >= 2 */
    double stuck_tol_c;                /* degC, >= 0 */
    double max_leverage_ratio;         /* >= 0: joint range check (above); 0 = none */
    unsigned mean_windows;             /* 0..MAX_MEAN: windows in the daily mean; 0 = none */
    unsigned learn_windows;            /* learning period after the first training row */
    bool learn_outside;                /* after it, learn the windows outside the range */
    unsigned refit_windows;            /* >= 1: at most one refit per this many windows */
};

/* outside_feature of a window whose features are each within range but whose combination is
 * not (the joint range check) */
#define SCD_ENVCOMP_FEATURE_JOINT (-2)
/* outside_feature of a window whose daily mean of input sig (0..NSIG-1) is out of range */
#define SCD_ENVCOMP_FEATURE_MEAN(sig) (-10 - (int)(sig))

/* One window's input. */
struct scd_envcomp_input {
    uint64_t seq;             /* strictly increasing (filters step seq deltas) */
    const double *temp_c;     /* degC, [n_nodes] (NaN = unknown), or NULL */
    double f2_hz, f3_hz;      /* window means, Hz; <= 0 or NaN = not measured */
    bool train;               /* the window may join the training set */
    double y[SCD_ENVCOMP_NY]; /* ln f1, ln |MSR| of the window (when train) */
};

struct scd_envcomp_output {
    enum scd_envcomp_status status;
    enum scd_envcomp_mode mode; /* mode of the model (COVARIATES/OUTPUT_ONLY), OFF untrained */
    unsigned n_train;           /* training windows so far (or of the model) */
    bool fitted_now;            /* the model was (re)fitted at this call */
    /* When status == COMPENSATED: the predicted deviation from the training mean, ln units
     * (pred[q] = y_q(x) - ybar_q), and its standard error (intercept and coefficients). */
    double pred[SCD_ENVCOMP_NY];
    double pred_se[SCD_ENVCOMP_NY];
    /* OUTSIDE_RANGE: the first feature out of range, or SCD_ENVCOMP_FEATURE_JOINT (each
     * within range, the combination not); else -1 */
    int outside_feature;
    /* the window's leverage h(x) and the fit's lev_max (dimensionless) when all features were
     * within range (COMPENSATED, or OUTSIDE_RANGE by the joint check), else NaN */
    double leverage, leverage_max;
};

/* The fitted model of one quantity, as published (health) and persisted. */
struct scd_envcomp_fit {
    double ybar;                    /* ln units, mean of y over training */
    double sigma;                   /* residual standard deviation, ln units (0.001 = 0.1 %) */
    double r2;                      /* coefficient of determination */
    unsigned df;                    /* N - p - 1 */
    unsigned p;                     /* features used */
    int feat[SCD_ENVCOMP_MAX_X];    /* [p] feature indices */
    double xbar[SCD_ENVCOMP_MAX_X]; /* [p] feature means */
    double xsd[SCD_ENVCOMP_MAX_X];  /* [p] feature standard deviations */
    double b[SCD_ENVCOMP_MAX_X];    /* [p] per unit of the feature (ln y per degC or per ln f) */
    double b_se[SCD_ENVCOMP_MAX_X]; /* [p] standard errors of b */
    double cov[SCD_ENVCOMP_MAX_X * SCD_ENVCOMP_MAX_X];       /* [p x p] row-major, scaled units */
    double xmin[SCD_ENVCOMP_MAX_X], xmax[SCD_ENVCOMP_MAX_X]; /* [p] training range */
    /* [p x p] row-major, upper triangular: R^-1 of the fit's QR, R^T R = Z^T Z + lambda I */
    double rinv[SCD_ENVCOMP_MAX_X * SCD_ENVCOMP_MAX_X];
    double lev_max; /* largest leverage of a training window (scd_envcomp.h, joint range) */
    /* [NSIG] range of the training windows' daily means of the model's inputs (degC, or ln f2,
     * ln f3); NaN: not an input, or no training window had a daily mean */
    double mmin[SCD_ENVCOMP_NSIG], mmax[SCD_ENVCOMP_NSIG];
};

struct scd_envcomp;

/* 0 or -EINVAL (ranges above). */
int scd_envcomp_params_check(const struct scd_envcomp_params *p);
/* -EINVAL, -ENOMEM; *ret untouched on failure. */
int scd_envcomp_new(const struct scd_envcomp_params *p, struct scd_envcomp **ret);
struct scd_envcomp *scd_envcomp_free(struct scd_envcomp *e);
/* New parameters; a change of the mode, nodes, time constants or training length restarts
 * training (scd_envcomp_reset); other changes apply to the next window. 0, 1 when the training
 * restarted, or -EINVAL (model unchanged). */
int scd_envcomp_set_params(struct scd_envcomp *e, const struct scd_envcomp_params *p);

/* One window: steps the filters, checks the nodes, trains or predicts. Fills *ret. 0, or
 * -EINVAL (NULL, seq not increasing). No allocation. */
int scd_envcomp_execute(struct scd_envcomp *e, const struct scd_envcomp_input *in,
                        struct scd_envcomp_output *ret);

/* After scd_envcomp_execute, once the window's verdict is known: healthy = the window shows no
 * sign of scour (the caller's judgement). Adds the window to the training rows when the rules
 * of "Learning after the first fit" allow it and refits when due. Returns 0 (not added), 1
 * (added), 2 (added and the model refitted), -EINVAL (NULL). Only the window of the latest
 * execute can be learnt, once. No allocation. */
int scd_envcomp_learn(struct scd_envcomp *e, bool healthy);
/* Rows in the model (the rest joined after its fit and wait for the next refit). */
unsigned scd_envcomp_n_fit(const struct scd_envcomp *e);

/* Forget the model and the training rows (a rebaseline): training starts again; filters and
 * node checks carry on. */
void scd_envcomp_reset(struct scd_envcomp *e);

bool scd_envcomp_trained(const struct scd_envcomp *e);
enum scd_envcomp_mode scd_envcomp_model_mode(const struct scd_envcomp *e);
unsigned scd_envcomp_n_train(const struct scd_envcomp *e);
unsigned scd_envcomp_train_needed(const struct scd_envcomp *e);
/* The model in use for quantity q (0 = f1, 1 = MSR; the refit without a dropped node while one
 * is), NULL untrained. */
const struct scd_envcomp_fit *scd_envcomp_get_fit(const struct scd_envcomp *e, int q);
unsigned scd_envcomp_node_flags(const struct scd_envcomp *e, unsigned node);
bool scd_envcomp_node_used(const struct scd_envcomp *e, unsigned node);
/* Feature name into buf ("s<node+1>_tau<h>h" or "ln_f2", "ln_f3"; a daily mean:
 * "s<node+1>_mean<h>h", "ln_f2_mean<h>h"; the joint check: "joint"). */
void scd_envcomp_feature_name(const struct scd_envcomp *e, int feat, char *buf, size_t len);

/* State (jansson; scd_envcomp_json.c). to_json: malloc'ed compact JSON (caller frees), NULL on
 * allocation failure. from_json: -EINVAL (object untouched) unless a consistent state of this
 * version for these params (a model of another mode than the one asked for, unless auto, is
 * dropped: training starts again). health_json: the published summary (mode, status, fits, training
 * range, node flags), malloc'ed. */
char *scd_envcomp_to_json(const struct scd_envcomp *e);
int scd_envcomp_from_json(struct scd_envcomp *e, const char *json);
char *scd_envcomp_health_json(const struct scd_envcomp *e);

const char *scd_envcomp_mode_name(enum scd_envcomp_mode m);
const char *scd_envcomp_status_name(enum scd_envcomp_status s);

#endif
