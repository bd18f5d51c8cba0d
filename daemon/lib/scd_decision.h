/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision: the decision engine (daemon/lib/README.md, "Decision engine").
 *
 * Pure logic: no I/O, no logging, no dependency on dsp/ or MQTT code. One call per 1000 s window
 * (scd_decision_step) takes the valid per-segment estimates of the first natural frequency f and
 * of the Mode Shape Ratio (MSR) and returns the window statistics, the changes against the
 * commissioning baseline and against the previous window, their significance, the Table 8 class,
 * an estimated scour depth and the alert events of that step. The engine state (baseline, window
 * references, alert state, alert ids) serialises to a JSON string (scd_decision_state_to_json)
 * for the state directory and restores from it (scd_decision_state_from_json).
 *
 * Statistics. Each quantity (f, MSR) of a window is summarised as (n, mean, M2) of its valid
 * segment estimates, M2 = sum of squared deviations from the mean, std = sqrt(M2 / (n - 1)).
 * Summaries pool exactly (Chan et al.), so the engine keeps summaries, never raw segments:
 *   baseline  = all segments of the first B valid windows (or of the B valid windows after
 *               scd_decision_rebaseline), pooled;
 *   current   = all segments of the latest P valid monitoring windows (this one included),
 *               pooled; fewer than P right after the baseline completes;
 *   previous  = the segments of the previous valid window alone (baseline or monitoring),
 *               compared with this window alone (reported, never used for the class).
 * The class comes from current vs baseline.
 *
 * Significance of a change of one quantity (current mean m_c, n_c segments, std s_c; baseline
 * m_b, n_b, s_b; d = m_c - m_b, rel = d / |m_b|):
 *   SCD_DECISION_TEST_KSIGMA (the paper's rule, made precise): z = |d| / (s_b * sqrt(1/n_b +
 *     1/n_c)), i.e. the deviation of the current mean from the baseline mean in units of the
 *     standard deviation OF THE DIFFERENCE OF THE TWO MEANS, with the segment scatter taken from
 *     the baseline segments (s_b), not the std of the baseline segments themselves. Significant
 *     when z > k. (k * s_b alone would ignore that a mean over 20 segments scatters sqrt(20)
 *     times less than one segment.)
 *   SCD_DECISION_TEST_TTEST: two-sample Welch t-test, t = d / sqrt(s_c^2/n_c + s_b^2/n_b),
 *     Welch-Satterthwaite degrees of freedom, two-sided p value from the Student-t CDF;
 *     significant when p < alpha.
 *   In both cases a change is significant only if it ALSO has |rel| >= the minimum relative
 *   size for that quantity (min_rel_f, min_rel_msr). The direction of a significant change is
 *   -1 (down) or +1 (up); 0 means not significant ("flat").
 *
 * Class (Table 8; current vs baseline):
 *   MSR down, f down -> scour        MSR up, f down -> warming (temperature increase)
 *   MSR up,   f up   -> refilling    MSR down, f up -> cooling (temperature decrease)
 *   exactly one significant -> indeterminate (the one is in the result); f down with MSR flat
 *   also sets the masking flag (scour during warming can look like that);
 *   neither -> normal.
 *   A window with fewer than min_valid_segments valid segments is "invalid" (no verdict); while
 *   the baseline is being collected a valid window's class is "baseline" (no verdict yet).
 *
 * Changes during a scour episode. Against the baseline alone, whatever happens to a scoured
 * bridge reads as "scour" (both quantities stay down) or as a muddle of two causes. So while a
 * scour alert is active the engine also keeps the scoured state: the pooled current sample of
 * the latest window classed scour (the "episode reference"). Each window is compared with it
 * too (f_vs_episode, msr_vs_episode), and when that comparison says warming, cooling or
 * refilling, that is the window's class (cls); cls_baseline keeps the class against the
 * baseline. The scour alert itself follows cls_baseline: it stays active while the bridge is
 * scoured against the baseline (a warm spell on a scoured bridge raises a warming alert beside
 * it), and clears after M windows that are not scour against the baseline (a hole that refills
 * shows "refilling" windows, then the scour alert clears). The episode reference is dropped
 * when the scour alert clears.
 *
 * Invalid windows are SKIPPED: they do not enter the baseline, the current pool or the previous
 * window reference, and they neither advance nor reset the alert persistence counters (a sensor
 * drop-out must neither clear a scour alert nor break a run of agreeing windows). Baseline
 * windows do not touch the counters either.
 *
 * Alerts: one alert slot per alertable class (scour, warming, refilling, cooling,
 * indeterminate). A class's alert is raised after raise_windows (N) consecutive verdict windows
 * of that class (raise_windows_warning (N_w) for the warning-severity classes, indeterminate and
 * refilling) and cleared after clear_windows (M) consecutive verdict windows of any other
 * class. N_w is there because under weather a compensated test at alpha = 0.01 makes about 1 %
 * of healthy windows indeterminate, and two in a row are common enough to raise a warning
 * a few times a bridge-month; the scour alert keeps N, so that it is not delayed (the weather
 * study, tests/bench/DETECTION.md, "The study under weather"). Each raise takes a new id from a
 * monotonically increasing counter (persisted, starts at 1), kept for the alert's lifetime: every
 * message about one alert carries the same id (for de-duplication by the publisher). Events of
 * a step: RAISED (new alert), UPDATED (an active alert's class seen again: fresh evidence and
 * depth, same id), CLEARED. Severity:
 *   scour -> critical; indeterminate, refilling -> warning (indeterminate may be masked scour,
 *   refilling implies an earlier scour hole); warming, cooling -> info (environmental).
 * scd_decision_rebaseline clears every active alert at the next valid window (CLEARED events),
 * because the reference the alerts were measured against is being replaced.
 *
 * Depth estimate (only for windows classed scour, and indeterminate with MSR or f down; not
 * while a scour episode reads warming, cooling or refilling, where temperature or refill moves
 * the MSR for another reason): from the
 * calibration curve depth_m[i], msr[i], f_hz[i] (i = 0 .. n_cal-1, depth strictly increasing,
 * entry 0 the healthy bridge). The curve is turned into relative changes r_i = msr[i]/msr[0] - 1
 * (or f[i]/f[0] - 1), which must be strictly monotone, and the measured relative change vs the
 * baseline is interpolated linearly between entries (piecewise linear = monotone), clamped to
 * [depth_m[0], depth_m[n_cal-1]]; a change beyond the deepest entry is flagged depth_beyond.
 * Source: MSR for scour and for indeterminate with MSR down; f for the masking case (f down,
 * MSR flat), where MSR is blind.
 *
 * Compensation (params.comp, scd_envcomp.h). With a mode other than off the engine also feeds
 * every window to an scd_envcomp model (node temperatures through the smoothing filters, or f2
 * and f3), trained on the first comp.train_windows valid windows (from the start or from a
 * rebaseline). Until it is trained the engine works exactly as without it (comp.status
 * "training"). From the window after the fit, the reference of the class is the model: each
 * pooled window's segments are divided by exp(pred), its predicted deviation from the training
 * mean (ln units), and the compensated pooled mean m_c is compared with the training mean
 * exp(ybar) (sign of the MSR kept): L = ln(|m_c| / exp(ybar)),
 *   se^2 = max(sigma^2 / P_c, s_c^2 / (n_c m_c^2)) + mean pred_se^2,
 * sigma the model's residual scatter of a window mean (ln units), P_c the windows pooled, s_c
 * and n_c the pooled compensated segments (the window's own standard error, when it is worse
 * than the model's scatter), pred_se the prediction's standard error; ksigma: z = |L| / se > k;
 * ttest: t = L / se with the model's residual degrees of freedom, p < alpha; and |rel| >= the
 * minimum relative change as before. f_vs_baseline / msr_vs_baseline then hold the compensated
 * change (ref_mean = the training mean), comp.*_raw_rel and comp.*_temp_rel the raw change and
 * the part temperature explains. The pool is restarted when the model takes over; the episode
 * reference and vs-previous work on the same (compensated / raw) values as the pool. A window
 * whose covariates lie outside the training range (or are missing) gets no verdict: class
 * invalid with comp.status saying why; like an invalid window it neither raises nor clears an
 * alert, so a scour alert does not clear while the scour is there. For the same reason a
 * compensated window with the masking flag (f down, the MSR short of significance against the
 * model's scatter) neither agrees with nor counts against an active scour alert. The episode
 * reference restarts with the compensated pool. A rebaseline retrains. After the first fit the
 * model goes on learning (scd_envcomp.h, "Learning after the first fit") from the windows that
 * show no sign of scour: valid, not classed scour against the baseline, no masking flag, and
 * no scour alert active or building up (its run of agreeing windows at 0); comp.learned and
 * comp.refitted say what it did with the window.
 *
 * Holding a scour alert. A scour alert is evidence of a change that does not go away by itself
 * (a hole refills over weeks, as refilling windows show). While it is active, a window in which
 * f or the MSR is still below the baseline at the one-sided level SCD_DECISION_HOLD_P (down,
 * with the test's two-sided p < 2 x that, even if smaller than the minimum change: 0.5 m of
 * scour moves the MSR by about its minimum change and f by 3.5 standard errors of a 2-window
 * pool, so that a window in five falls short of alpha) neither agrees with it nor counts against
 * it: only windows that give no such sign count towards clear_windows. On a healthy bridge after
 * a false alert 90 % of the windows count, so it still clears within a few windows. The masking
 * rule above is a case of it.
 *
 * Defaults (those of the config table: scd_pipeline_decision_defaults) are the operating point
 * chosen by the detection study (figures, method and the command that reproduces them in
 * tests/bench/DETECTION.md):
 * at SNR 20, 1.0 m of scour gives a scour verdict within 2 windows in >= 98 % of runs, with no
 * false scour alert in 10 000 healthy windows, with or without daily temperature cycles.
 */
#ifndef SCD_DECISION_H
#define SCD_DECISION_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "daemon/lib/scd_envcomp.h"

#define SCD_DECISION_MAX_CAL            64   /* calibration curve entries */
#define SCD_DECISION_MAX_POOL           16   /* current windows pooled, P */
#define SCD_DECISION_MAX_BASELINE       1000 /* baseline windows, B */
#define SCD_DECISION_MAX_PERSIST        1000 /* raise_windows(_warning), clear_windows */
#define SCD_DECISION_HOLD_P             0.1  /* one-sided level that holds a scour alert */
#define SCD_DECISION_STATE_JSON_VERSION 1

enum scd_decision_test {
    SCD_DECISION_TEST_KSIGMA = 0, /* "ksigma" */
    SCD_DECISION_TEST_TTEST = 1,  /* "ttest" */
};

/* Window classes; the names (scd_decision_class_name) are stable lowercase strings for JSON. */
enum scd_decision_class {
    SCD_DECISION_NORMAL = 0,        /* "normal": no significant change */
    SCD_DECISION_SCOUR = 1,         /* "scour": MSR down, f down */
    SCD_DECISION_WARMING = 2,       /* "warming": MSR up, f down */
    SCD_DECISION_REFILLING = 3,     /* "refilling": MSR up, f up */
    SCD_DECISION_COOLING = 4,       /* "cooling": MSR down, f up */
    SCD_DECISION_INDETERMINATE = 5, /* "indeterminate": only one of the two significant */
    SCD_DECISION_INVALID = 6,       /* "invalid": too few valid segments, no verdict */
    SCD_DECISION_BASELINE = 7,      /* "baseline": window collected into the baseline */
};
#define SCD_DECISION_N_CLASSES 8

enum scd_decision_severity {
    SCD_DECISION_SEV_INFO = 0,     /* "info" */
    SCD_DECISION_SEV_WARNING = 1,  /* "warning" */
    SCD_DECISION_SEV_CRITICAL = 2, /* "critical" */
};

enum scd_decision_event_type {
    SCD_DECISION_EV_RAISED = 1,  /* "raised" */
    SCD_DECISION_EV_UPDATED = 2, /* "updated" */
    SCD_DECISION_EV_CLEARED = 3, /* "cleared" */
};

enum scd_decision_depth_source {
    SCD_DECISION_DEPTH_NONE = 0, /* "none": no estimate (class, or no calibration curve) */
    SCD_DECISION_DEPTH_MSR = 1,  /* "msr" */
    SCD_DECISION_DEPTH_F = 2,    /* "f" */
};

struct scd_decision_params {
    unsigned baseline_windows;   /* B: valid windows pooled into the baseline, 1..MAX_BASELINE */
    enum scd_decision_test test; /* significance test */
    double k;                    /* ksigma threshold, > 0 (units of std of the mean difference) */
    double alpha;                /* t-test two-sided significance level, in (0, 0.5] */
    unsigned pool_windows;       /* P: latest valid windows tested together, 1..MAX_POOL */
    double min_rel_f;            /* minimum |relative change| of f, >= 0 (0.005 = 0.5 %) */
    double min_rel_msr;          /* minimum |relative change| of MSR, >= 0 */
    unsigned raise_windows;      /* N: consecutive agreeing windows to raise, 1..MAX_PERSIST */
    /* N_w: the same for the warning-severity classes (indeterminate, refilling), 1..MAX_PERSIST;
     * 0 = N (a zeroed field: the engine of before) */
    unsigned raise_windows_warning;
    unsigned clear_windows;      /* M: consecutive other windows to clear, 1..MAX_PERSIST */
    unsigned min_valid_segments; /* fewer valid segments -> window "invalid"; >= 2 */
    /* Calibration curve (0 entries = no depth estimate, otherwise >= 2): depth below the
     * original bed at the pier (m, strictly increasing, entry 0 = healthy), the MSR and the
     * first natural frequency (Hz, > 0) the model gives at that depth. MSR values non-zero,
     * relative changes strictly monotone in depth (checked). */
    size_t n_cal;
    double cal_depth_m[SCD_DECISION_MAX_CAL];
    double cal_msr[SCD_DECISION_MAX_CAL];
    double cal_f_hz[SCD_DECISION_MAX_CAL];
    /* Optional band of the curve (cal_band): standard deviations of the relative changes
     * cal_msr[i]/cal_msr[0] - 1 and cal_f_hz[i]/cal_f_hz[0] - 1 from the model fit, >= 0.
     * With it, the depth comes with a 95 % interval (daemon/lib/scd_depth.h). */
    bool cal_band;
    double cal_sd_rel_msr[SCD_DECISION_MAX_CAL];
    double cal_sd_rel_f[SCD_DECISION_MAX_CAL];
    /* Environmental compensation (see "Compensation" above). comp.mode == SCD_ENVCOMP_OFF (a
     * zeroed struct): the engine of before, bit for bit; the other fields are then unchecked. */
    struct scd_envcomp_params comp;
};

/* One window's input. f_hz and msr have n_valid entries each (one per valid segment, the same
 * segment at the same index); every value must be finite, f_hz > 0. n_invalid = segments of
 * the window rejected upstream (reported only). seq = window sequence number, strictly
 * increasing from call to call. */
struct scd_decision_window {
    uint64_t seq;
    const double *f_hz; /* Hz, [n_valid] */
    const double *msr;  /* dimensionless, [n_valid] */
    size_t n_valid;
    size_t n_invalid;
    /* Compensation inputs (ignored when comp.mode is off): the nodes' air temperatures, degC,
     * [n_temp] with n_temp == comp.n_nodes (NaN = unknown), or NULL / 0; the window means of f2
     * and f3 (Hz; 0 or NaN = not measured). */
    const double *temp_c;
    size_t n_temp;
    double f2_hz, f3_hz;
};

/* What the compensation did for a window. */
struct scd_decision_comp {
    enum scd_envcomp_status status; /* off, training, compensated, outside_training_range,
                                       no_input (the last two: no verdict, class invalid) */
    enum scd_envcomp_mode mode;     /* of the model (off while training) */
    unsigned training_windows;      /* training windows so far / of the model */
    unsigned training_needed;
    /* When status == compensated: the changes of the pooled current sample against the model's
     * reference (the training mean), relative (0.01 = 1 %): raw = what was measured, temp = the
     * part the model explains (raw - temp is the compensated change, f_vs_baseline.rel). */
    double f_raw_rel, msr_raw_rel;
    double f_temp_rel, msr_temp_rel;
    double f_resid_sd, msr_resid_sd; /* the model's residual scatter, ln units */
    unsigned model_windows;          /* training windows in the model (the rest await a refit) */
    bool learned;                    /* the window joined the training (learning after the fit) */
    bool refitted;                   /* ... and the model was refitted with it */
    char outside[32]; /* outside_training_range: the input out of range (feature name), else "" */
};

/* Segment statistics of one quantity. std = 0 when n < 2. */
struct scd_decision_stats {
    size_t n;
    double mean;
    double std;
};

/* A change of one quantity between a reference and a test sample. Valid only if .valid. */
struct scd_decision_change {
    bool valid;       /* both samples present with n >= 2 and a non-zero reference mean */
    double ref_mean;  /* reference mean (Hz or dimensionless) */
    double delta;     /* test mean - reference mean */
    double rel;       /* delta / |ref_mean| (0.01 = 1 %) */
    double stat;      /* ksigma: z (>= 0); ttest: Welch t (signed); +-DBL_MAX (not inf, so
                         that it prints as JSON) when both samples have zero scatter */
    double df;        /* ttest: Welch-Satterthwaite degrees of freedom; ksigma: 0 */
    double p;         /* ttest: two-sided p value; ksigma: 2*(1 - Phi(z)) for information */
    bool passes_test; /* z > k, or p < alpha */
    bool big_enough;  /* |rel| >= minimum relative size */
    int direction;    /* -1 / +1 when significant (passes_test && big_enough), else 0 */
};

struct scd_decision_event {
    enum scd_decision_event_type type;
    enum scd_decision_class cls;
    enum scd_decision_severity severity;
    uint64_t alert_id;   /* unique per raised alert; same for its updates and its clear */
    uint64_t raised_seq; /* window seq of the raise */
    uint64_t seq;        /* window seq of this event */
    unsigned windows;    /* verdict windows of this class since the raise (incl. the N) */
    /* Evidence (copied from the step's result): changes vs baseline, depth estimate, and the
     * changes that made the class: vs the baseline, or vs the scour episode reference when
     * against_episode (warming, cooling or refilling of a scoured bridge). */
    struct scd_decision_change f_vs_baseline;
    struct scd_decision_change msr_vs_baseline;
    bool against_episode;
    /* the window's comp.status: SCD_ENVCOMP_ST_COMPENSATED = the changes are against the
     * temperature model; OFF = compensation off; TRAINING = uncompensated, model not fitted */
    enum scd_envcomp_status comp_status;
    struct scd_decision_change f_change, msr_change;
    enum scd_decision_depth_source depth_source;
    double depth_m;
    bool depth_beyond;
    bool depth_interval;           /* the curve has a band: depth_lo_m .. depth_hi_m is given */
    double depth_lo_m, depth_hi_m; /* 95 % interval, m (scd_depth.h) */
    bool depth_hi_beyond;          /* its upper end is beyond the curve */
};

#define SCD_DECISION_MAX_EVENTS 5 /* one per alertable class */

struct scd_decision_result {
    uint64_t seq;
    enum scd_decision_class cls;          /* the window's class (see "scour episode") */
    enum scd_decision_class cls_baseline; /* the class against the baseline alone */
    bool episode;     /* a scour episode reference exists and was compared with */
    bool masking;     /* f down, MSR flat (indeterminate): possible scour under warming */
    size_t n_invalid; /* copied from the input */
    struct scd_decision_stats f;   /* this window, Hz */
    struct scd_decision_stats msr; /* this window */
    /* References and pooled current sample (n = 0 when absent). */
    unsigned baseline_windows; /* windows in the baseline so far (== B once complete) */
    bool baseline_ready;
    struct scd_decision_stats f_baseline, msr_baseline;
    unsigned current_windows; /* windows pooled into the current sample (<= P) */
    struct scd_decision_stats f_current, msr_current;
    struct scd_decision_change f_vs_baseline, msr_vs_baseline; /* pooled current vs baseline */
    struct scd_decision_change f_vs_previous, msr_vs_previous; /* this vs previous window */
    struct scd_decision_change f_vs_episode, msr_vs_episode;   /* pooled current vs the
                                                                  episode reference */
    /* Depth estimate. */
    enum scd_decision_depth_source depth_source;
    double depth_m; /* m, valid when depth_source != NONE */
    bool depth_beyond;
    /* With a calibration band (cal_band) and depth_source != NONE: the depth's 95 % interval
     * from the curve's band and the change's own scatter (daemon/lib/scd_depth.h). */
    bool depth_interval;
    double depth_lo_m, depth_hi_m; /* m */
    bool depth_hi_beyond;          /* the upper end is beyond the curve's deepest point */
    /* Environmental compensation of this window. */
    struct scd_decision_comp comp;
    /* Alert events of this step, in class order. */
    size_t n_events;
    struct scd_decision_event events[SCD_DECISION_MAX_EVENTS];
};

/* An alert slot as seen from outside (scd_decision_alert_get). */
struct scd_decision_alert {
    bool active;
    enum scd_decision_severity severity;
    uint64_t alert_id;   /* 0 when never raised */
    uint64_t raised_seq; /* when active */
    unsigned windows;    /* when active */
    unsigned agree_run;  /* current run of consecutive verdict windows of this class */
    unsigned other_run;  /* current run of consecutive verdict windows of another class */
};

struct scd_decision;

/* 0 when usable, -EINVAL otherwise (ranges above, calibration curve shape). */
int scd_decision_params_check(const struct scd_decision_params *params);

/* New engine with an empty state (collecting the commissioning baseline). -EINVAL on bad
 * params or a NULL ret, -ENOMEM; *ret untouched on failure. */
int scd_decision_new(const struct scd_decision_params *params, struct scd_decision **ret);
struct scd_decision *scd_decision_free(struct scd_decision *d);

/* Replace the parameters (config reload) keeping the state. Changing B while the baseline is
 * being collected applies to that collection (it is complete at once if it already holds B
 * windows); a smaller P drops the oldest pooled windows; the persistence counters are kept.
 * Compensation: turned on, a model is made that trains on the next comp.train_windows valid
 * windows; turned off, the model is dropped; a change that scd_envcomp_set_params restarts the
 * training with (mode, time constants, training length) forgets the fit. Until a model is
 * trained again the verdicts are uncompensated, as in training; a compensated current pool and
 * scour episode reference are dropped with the model they were made against, so that raw and
 * compensated values are never compared. The retrained model's reference is the training mean,
 * i.e. the bridge as it is while it retrains. 0, 1 when a compensation model starts training
 * (made, or its training restarted), or -EINVAL, -ENOMEM (engine unchanged). */
int scd_decision_set_params(struct scd_decision *d, const struct scd_decision_params *params);

/* One window. Fills *ret (always fully written on success). -EINVAL (engine and *ret unchanged)
 * if the input is malformed: NULL arrays with n_valid > 0, a non-finite value, f_hz <= 0, or
 * seq not greater than the previous call's seq. No allocation. */
int scd_decision_step(struct scd_decision *d, const struct scd_decision_window *win,
                      struct scd_decision_result *ret);

/* The next B valid windows become the baseline; until then windows are class "baseline".
 * Active alerts are cleared at the next valid window and the persistence counters reset; the
 * current pool is dropped (the previous-window reference stays: it is the last valid window
 * whatever its phase). Alert ids keep increasing. */
void scd_decision_rebaseline(struct scd_decision *d);

/* Engine introspection. */
bool scd_decision_baseline_ready(const struct scd_decision *d);
uint64_t scd_decision_windows_seen(const struct scd_decision *d); /* valid + invalid steps */
uint64_t scd_decision_last_seq(const struct scd_decision *d);     /* 0 before the first step */
uint64_t scd_decision_next_alert_id(const struct scd_decision *d);
/* Alert slot of an alertable class (scour, warming, refilling, cooling, indeterminate):
 * 0, or -EINVAL for another class. */
int scd_decision_alert_get(const struct scd_decision *d, enum scd_decision_class cls,
                           struct scd_decision_alert *ret);
/* The compensation model (NULL when comp.mode is off), for the health summary. */
const struct scd_envcomp *scd_decision_envcomp(const struct scd_decision *d);

/* State persistence (jansson). to_json: a malloc'ed NUL-terminated compact JSON object (caller
 * frees), doubles printed with 17 significant digits so the round trip is exact; NULL on
 * allocation failure (or a counter beyond 2^63, unreachable in practice). The format is
 * documented at the top of scd_decision_json.c. from_json: replaces the engine's state with the one
 * in json (the parameters stay those of the engine; the state is adapted as scd_decision_set_params
 * does). -EINVAL if json is not a well-formed, internally consistent state of this version (engine
 * untouched), -ENOMEM. */
char *scd_decision_state_to_json(const struct scd_decision *d);
int scd_decision_state_from_json(struct scd_decision *d, const char *json);

/* Stable lowercase names, and the reverse (0 or -EINVAL; *ret untouched on failure). */
const char *scd_decision_class_name(enum scd_decision_class cls);
/* What a window's class was decided against, for every table, log line and message that shows
 * it beside changes: "baseline"; "scoured_state" when the scour episode reference made the class
 * (warming, cooling or refilling of a scoured bridge; cls differs from cls_baseline); "none"
 * for baseline and invalid windows (no comparison). */
const char *scd_decision_class_reference(const struct scd_decision_result *d);
int scd_decision_class_from_name(const char *name, enum scd_decision_class *ret);
const char *scd_decision_test_name(enum scd_decision_test test);
int scd_decision_test_from_name(const char *name, enum scd_decision_test *ret);
const char *scd_decision_severity_name(enum scd_decision_severity sev);
const char *scd_decision_event_name(enum scd_decision_event_type type);
const char *scd_decision_depth_source_name(enum scd_decision_depth_source src);

#endif
