/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the decision engine (daemon/lib/scd_decision.h): classes of Table 8, indeterminate and
 * masking, the ksigma and t-test statistics, persistence, invalid windows, rebaseline, alert
 * ids, depth interpolation, input validation. Expectations are Table 8 itself (DESIGN.md),
 * hand-computed statistics and a hand-computed calibration curve; the random samples use shifts
 * so large against the noise that the stated outcome has a probability of failure below 1e-9
 * (argued per test), so the fixed seeds only make the runs reproducible. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"
#include "tests/unit/test_scd_decision_rng.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

#define F0   1.80 /* Hz, healthy first natural frequency */
#define MSR0 1.25 /* healthy MSR */
#define NSEG 10   /* segments per window */

struct feeder {
    struct scd_decision *d;
    struct trng rng;
    uint64_t seq;
    double cov_f, cov_msr; /* per-segment coefficients of variation */
};

static void feeder_init(struct feeder *fd, const struct scd_decision_params *p, uint64_t seed,
                        double cov_f, double cov_msr)
{
    assert_int_equal(scd_decision_new(p, &fd->d), 0);
    trng_seed(&fd->rng, seed);
    fd->seq = 100;
    fd->cov_f = cov_f;
    fd->cov_msr = cov_msr;
}

/* One window of n segments with relative shifts rf, rm from the healthy values. */
static void feed(struct feeder *fd, double rf, double rm, size_t n, struct scd_decision_result *r)
{
    double f[64], m[64];
    for (size_t i = 0; i < n; i++) {
        f[i] = F0 * (1.0 + rf) + fd->cov_f * F0 * trng_normal(&fd->rng);
        m[i] = MSR0 * (1.0 + rm) + fd->cov_msr * MSR0 * trng_normal(&fd->rng);
    }
    struct scd_decision_window w = {
        .seq = fd->seq++, .f_hz = f, .msr = m, .n_valid = n, .n_invalid = NSEG - n};
    assert_int_equal(scd_decision_step(fd->d, &w, r), 0);
}

/* Noise-free window: n copies of the given values. */
static void feed_const(struct feeder *fd, double f_hz, double msr, struct scd_decision_result *r)
{
    double f[NSEG], m[NSEG];
    for (size_t i = 0; i < NSEG; i++) {
        f[i] = f_hz;
        m[i] = msr;
    }
    struct scd_decision_window w = {.seq = fd->seq++, .f_hz = f, .msr = m, .n_valid = NSEG};
    assert_int_equal(scd_decision_step(fd->d, &w, r), 0);
}

static void baseline(struct feeder *fd, unsigned b)
{
    struct scd_decision_result r = {0};
    for (unsigned i = 0; i < b; i++) {
        feed(fd, 0, 0, NSEG, &r);
        assert_int_equal(r.cls, SCD_DECISION_BASELINE);
        assert_int_equal(r.baseline_windows, i + 1);
        assert_int_equal(r.n_events, 0);
    }
    assert_true(r.baseline_ready);
}

/* Table 8 with DESIGN.md's segment COVs (f 0.96 %, MSR 3.8 %) and shifts of MSR -/+15 %, f
 * -/+6 %: against the default test (B = 5, P = 2, alpha 0.01) those are 15 and 24 standard
 * errors of the difference of means, and at the first changed window (half the shift in the
 * pool) still 7.5 and 12: a wrong direction or a miss has probability < 1e-9. */
static void test_four_classes(void **state)
{
    (void)state;
    static const struct {
        double rf, rm;
        enum scd_decision_class want;
        const char *name;
    } cases[] = {
        {-0.06, -0.15, SCD_DECISION_SCOUR, "scour"},
        {-0.06, +0.15, SCD_DECISION_WARMING, "warming"},
        {+0.06, +0.15, SCD_DECISION_REFILLING, "refilling"},
        {+0.06, -0.15, SCD_DECISION_COOLING, "cooling"},
    };
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    for (size_t c = 0; c < 4; c++) {
        struct feeder fd;
        feeder_init(&fd, &p, 1000 + c, 0.0096, 0.038);
        baseline(&fd, p.baseline_windows);
        struct scd_decision_result r;
        for (int w = 0; w < 4; w++) {
            feed(&fd, cases[c].rf, cases[c].rm, NSEG, &r);
            assert_int_equal(r.cls, cases[c].want);
            assert_string_equal(scd_decision_class_name(r.cls), cases[c].name);
            assert_false(r.masking);
            assert_int_equal(r.f_vs_baseline.direction, cases[c].rf < 0 ? -1 : 1);
            assert_int_equal(r.msr_vs_baseline.direction, cases[c].rm < 0 ? -1 : 1);
            assert_int_equal(r.current_windows, w == 0 ? 1 : 2);
        }
        /* the pooled relative change of the last two windows estimates the shift: its
         * standard error is 3.8 % / sqrt(20) ~ 0.85 % (plus the baseline's 0.54 %), so 5 %
         * absolute is > 4.9 sigma */
        assert_true(fabs(r.msr_vs_baseline.rel - cases[c].rm) < 0.05);
        assert_true(fabs(r.f_vs_baseline.rel - cases[c].rf) < 0.02);
        scd_decision_free(fd.d);
    }
}

/* Only one quantity changes; the flat one has a COV of 0.1 %, so its relative change scatters
 * by 0.1 % * sqrt(1/50 + 1/20) = 0.026 % and can never reach the 0.5 % / 1.5 % minimum sizes
 * (19 and 57 sigma); the changed one moves by 15 sigma. */
static void test_indeterminate_and_masking(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    struct scd_decision_result r;

    /* MSR down, f flat: indeterminate, no masking */
    struct feeder fd;
    feeder_init(&fd, &p, 77, 0.001, 0.038);
    baseline(&fd, p.baseline_windows);
    for (int w = 0; w < 3; w++) {
        feed(&fd, 0.0, -0.15, NSEG, &r);
        assert_int_equal(r.cls, SCD_DECISION_INDETERMINATE);
        assert_string_equal(scd_decision_class_name(r.cls), "indeterminate");
        assert_int_equal(r.msr_vs_baseline.direction, -1);
        assert_int_equal(r.f_vs_baseline.direction, 0);
        assert_false(r.masking);
    }
    scd_decision_free(fd.d);

    /* f down, MSR flat: indeterminate with the masking flag */
    feeder_init(&fd, &p, 78, 0.0096, 0.001);
    baseline(&fd, p.baseline_windows);
    for (int w = 0; w < 3; w++) {
        feed(&fd, -0.06, 0.0, NSEG, &r);
        assert_int_equal(r.cls, SCD_DECISION_INDETERMINATE);
        assert_int_equal(r.f_vs_baseline.direction, -1);
        assert_int_equal(r.msr_vs_baseline.direction, 0);
        assert_true(r.masking);
    }
    /* f up, MSR flat: indeterminate, no masking */
    for (int w = 0; w < 3; w++)
        feed(&fd, +0.06, 0.0, NSEG, &r);
    assert_int_equal(r.cls, SCD_DECISION_INDETERMINATE);
    assert_false(r.masking);
    /* back to healthy: normal ("no change"), both flat */
    for (int w = 0; w < 2; w++)
        feed(&fd, 0.0, 0.0, NSEG, &r);
    assert_int_equal(r.cls, SCD_DECISION_NORMAL);
    assert_string_equal(scd_decision_class_name(r.cls), "normal");
    scd_decision_free(fd.d);
}

/* Deterministic samples: every window holds values c - e, c + e alternating (10 segments), so
 * a window has mean c and sample variance 10 e^2 / 9, the pooled baseline of B = 5 windows
 * (25 at each value) 50 e^2 / 49. Current (P = 1) shifted by dl:
 *   ksigma z = dl / (e sqrt(50/49) sqrt(1/50 + 1/10))   (std of the difference of means)
 *   Welch  t = dl / sqrt(e^2 (50/49)/50 + e^2 (10/9)/10),
 *          df = (u_b + u_c)^2 / (u_b^2/49 + u_c^2/9), u_b = e^2/49, u_c = e^2/9.
 * With e = 0.01 Hz, dl = -0.01 Hz the segment-std rule would give dl / s_b = 0.99 (< k = 2.576,
 * not significant) while z = 2.85774 > k: the test below tells the two definitions apart. */
static void alternating(struct feeder *fd, double c, double e, struct scd_decision_result *r)
{
    double f[NSEG], m[NSEG];
    for (size_t i = 0; i < NSEG; i++) {
        f[i] = c + (i % 2 ? e : -e);
        m[i] = MSR0 + (i % 2 ? 0.01 : -0.01);
    }
    struct scd_decision_window w = {.seq = fd->seq++, .f_hz = f, .msr = m, .n_valid = NSEG};
    assert_int_equal(scd_decision_step(fd->d, &w, r), 0);
}

static void test_statistics_defined(void **state)
{
    (void)state;
    const double e = 0.01, dl = -0.01;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.pool_windows = 1;
    p.min_rel_f = 0.0;
    struct scd_decision_result r;
    struct feeder fd;

    p.test = SCD_DECISION_TEST_KSIGMA;
    feeder_init(&fd, &p, 1, 0, 0);
    for (int i = 0; i < 5; i++)
        alternating(&fd, F0, e, &r);
    alternating(&fd, F0 + dl, e, &r);
    double z = fabs(dl) / (e * sqrt(50.0 / 49.0) * sqrt(1.0 / 50 + 1.0 / 10));
    /* 1e-9: the engine pools summaries (a few roundings on values ~1.8, squared deviations
     * ~1e-4 so relative error ~1e-12) */
    assert_true(fabs(r.f_vs_baseline.stat - z) < 1e-9 * z);
    assert_true(fabs(z - 2.85774) < 1e-5); /* the figure quoted above */
    assert_true(r.f_vs_baseline.passes_test);
    assert_int_equal(r.f_vs_baseline.direction, -1);
    assert_true(fabs(r.f_baseline.std - e * sqrt(50.0 / 49.0)) < 1e-12);
    assert_true(fabs(r.f.std - e * sqrt(10.0 / 9.0)) < 1e-12);
    assert_true(fabs(r.f_vs_baseline.rel - dl / F0) < 1e-12);
    /* with k just above z it is not significant, just below it is */
    p.k = z * 1.001;
    assert_int_equal(scd_decision_set_params(fd.d, &p), 0);
    alternating(&fd, F0 + dl, e, &r);
    assert_false(r.f_vs_baseline.passes_test);
    assert_int_equal(r.f_vs_baseline.direction, 0);
    p.k = z * 0.999;
    assert_int_equal(scd_decision_set_params(fd.d, &p), 0);
    alternating(&fd, F0 + dl, e, &r);
    assert_true(r.f_vs_baseline.passes_test);
    /* the minimum relative size vetoes a passing test: |rel| = 0.556 % */
    p.min_rel_f = 0.006;
    assert_int_equal(scd_decision_set_params(fd.d, &p), 0);
    alternating(&fd, F0 + dl, e, &r);
    assert_true(r.f_vs_baseline.passes_test);
    assert_false(r.f_vs_baseline.big_enough);
    assert_int_equal(r.f_vs_baseline.direction, 0);
    scd_decision_free(fd.d);

    p.test = SCD_DECISION_TEST_TTEST;
    p.min_rel_f = 0.0;
    feeder_init(&fd, &p, 1, 0, 0);
    for (int i = 0; i < 5; i++)
        alternating(&fd, F0, e, &r);
    alternating(&fd, F0 + dl, e, &r);
    double ub = e * e / 49.0, uc = e * e / 9.0;
    double t = dl / sqrt(ub + uc);
    double df = (ub + uc) * (ub + uc) / (ub * ub / 49.0 + uc * uc / 9.0);
    assert_true(fabs(r.f_vs_baseline.stat - t) < 1e-9 * fabs(t));
    assert_true(fabs(r.f_vs_baseline.df - df) < 1e-9 * df);
    /* scipy.stats.ttest_ind(current, baseline, equal_var=False) on the same samples:
     * t = -2.7574350900541735, p = 0.016775090968341465; df from the formula = 12.532092111709947.
     * Tolerance 1e-9 relative (summary pooling roundings, see above). */
    assert_true(fabs(t + 2.7574350900541735) < 1e-12);
    assert_true(fabs(df - 12.532092111709947) < 1e-9);
    assert_true(fabs(r.f_vs_baseline.p - 0.016775090968341465) < 1e-9);
    assert_false(r.f_vs_baseline.passes_test); /* p > alpha = 0.01 */
    p.alpha = 0.02;
    assert_int_equal(scd_decision_set_params(fd.d, &p), 0);
    alternating(&fd, F0 + dl, e, &r);
    assert_true(r.f_vs_baseline.passes_test);
    assert_int_equal(r.f_vs_baseline.direction, -1);
    scd_decision_free(fd.d);
}

/* Noise-free windows (zero scatter: every real change is significant, p = 0) with P = 1 make
 * the window counting exact. */
static const double SCOUR_F = F0 * 0.98, SCOUR_MSR = MSR0 * 0.95;

static void const_baseline(struct feeder *fd, unsigned b)
{
    struct scd_decision_result r;
    for (unsigned i = 0; i < b; i++)
        feed_const(fd, F0, MSR0, &r);
}

static void test_persistence_raise_clear(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.pool_windows = 1;
    p.raise_windows = 3;
    p.clear_windows = 2;
    struct feeder fd;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 5);
    struct scd_decision_result r;
    struct scd_decision_alert a;

    /* 2 scour, 1 normal, 2 scour: never 3 in a row, no alert */
    for (int i = 0; i < 5; i++) {
        if (i == 2)
            feed_const(&fd, F0, MSR0, &r);
        else
            feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
        assert_int_equal(r.cls, i == 2 ? SCD_DECISION_NORMAL : SCD_DECISION_SCOUR);
        assert_int_equal(r.n_events, 0);
    }
    /* the third in a row raises, exactly there */
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_SCOUR);
    assert_int_equal(r.events[0].severity, SCD_DECISION_SEV_CRITICAL);
    assert_int_equal(r.events[0].alert_id, 1);
    assert_int_equal(r.events[0].raised_seq, r.seq);
    assert_int_equal(r.events[0].windows, 3);
    assert_true(r.events[0].msr_vs_baseline.valid);
    assert_true(fabs(r.events[0].msr_vs_baseline.rel + 0.05) < 1e-12);
    uint64_t raised = r.seq;
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_SCOUR, &a), 0);
    assert_true(a.active);
    /* further scour windows: updated, same id */
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_UPDATED);
    assert_int_equal(r.events[0].alert_id, 1);
    assert_int_equal(r.events[0].raised_seq, raised);
    assert_int_equal(r.events[0].windows, 4);
    /* one normal window: nothing; the second (M = 2): cleared */
    feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.n_events, 0);
    feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[0].alert_id, 1);
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_SCOUR, &a), 0);
    assert_false(a.active);
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_NORMAL, &a), -EINVAL);
    scd_decision_free(fd.d);
}

/* Warning alerts (indeterminate, refilling) wait for raise_windows_warning (N_w) agreeing
 * windows, the others for raise_windows (N). Noise-free windows, P = 1, the defaults N = 2,
 * N_w = 3, M = 3, so every count is exact (hand-worked below):
 *   refilling (f +2 %, MSR +5 %) x3: nothing at the 1st and the 2nd, RAISED (warning, id 1,
 *     windows 3) at the 3rd;
 *   indeterminate (f -2 %, MSR flat; masking) x3: refilling's other_run 1, 2, 3 and
 *     indeterminate's agree_run 1, 2, 3: at the 3rd, refilling CLEARED (id 1) and indeterminate
 *     RAISED (warning, id 2, windows 3), in class order;
 *   scour x2: RAISED (critical, id 3, windows 2) at the 2nd; indeterminate's other_run is 2
 *     then (< M), no clear;
 *   cooling (f +2 %, MSR -5 %) x2, on a fresh engine: RAISED (info) at the 2nd.
 * With N_w = 0 (a zeroed field: the engine of before) refilling raises at the 2nd. */
static void test_warning_raise_windows(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    assert_int_equal(p.raise_windows, 2);
    assert_int_equal(p.raise_windows_warning, 3);
    assert_int_equal(p.clear_windows, 3);
    p.pool_windows = 1;
    struct feeder fd;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 5);
    struct scd_decision_result r;
    struct scd_decision_alert a;

    for (int i = 0; i < 2; i++) {
        feed_const(&fd, F0 * 1.02, MSR0 * 1.05, &r);
        assert_int_equal(r.cls, SCD_DECISION_REFILLING);
        assert_int_equal(r.n_events, 0); /* not at the 2nd */
    }
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_REFILLING, &a), 0);
    assert_false(a.active);
    assert_int_equal(a.agree_run, 2);
    feed_const(&fd, F0 * 1.02, MSR0 * 1.05, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_REFILLING);
    assert_int_equal(r.events[0].severity, SCD_DECISION_SEV_WARNING);
    assert_int_equal(r.events[0].alert_id, 1);
    assert_int_equal(r.events[0].windows, 3);

    for (int i = 0; i < 2; i++) {
        feed_const(&fd, F0 * 0.98, MSR0, &r);
        assert_int_equal(r.cls, SCD_DECISION_INDETERMINATE);
        assert_true(r.masking);
        assert_int_equal(r.n_events, 0);
    }
    feed_const(&fd, F0 * 0.98, MSR0, &r);
    assert_int_equal(r.n_events, 2);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_REFILLING);
    assert_int_equal(r.events[0].alert_id, 1);
    assert_int_equal(r.events[1].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[1].cls, SCD_DECISION_INDETERMINATE);
    assert_int_equal(r.events[1].severity, SCD_DECISION_SEV_WARNING);
    assert_int_equal(r.events[1].alert_id, 2);
    assert_int_equal(r.events[1].windows, 3);

    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.cls, SCD_DECISION_SCOUR);
    assert_int_equal(r.n_events, 0);
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.n_events, 1); /* the scour raise; indeterminate not cleared yet */
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_SCOUR);
    assert_int_equal(r.events[0].severity, SCD_DECISION_SEV_CRITICAL);
    assert_int_equal(r.events[0].alert_id, 3);
    assert_int_equal(r.events[0].windows, 2);
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_INDETERMINATE, &a), 0);
    assert_true(a.active);
    assert_int_equal(a.other_run, 2);
    scd_decision_free(fd.d);

    /* an info class keeps N */
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 5);
    feed_const(&fd, F0 * 1.02, MSR0 * 0.95, &r);
    assert_int_equal(r.cls, SCD_DECISION_COOLING);
    assert_int_equal(r.n_events, 0);
    feed_const(&fd, F0 * 1.02, MSR0 * 0.95, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_COOLING);
    assert_int_equal(r.events[0].severity, SCD_DECISION_SEV_INFO);
    assert_int_equal(r.events[0].windows, 2);
    scd_decision_free(fd.d);

    /* N_w = 0: every class after N, the engine of before */
    p.raise_windows_warning = 0;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 5);
    feed_const(&fd, F0 * 1.02, MSR0 * 1.05, &r);
    assert_int_equal(r.n_events, 0);
    feed_const(&fd, F0 * 1.02, MSR0 * 1.05, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_REFILLING);
    assert_int_equal(r.events[0].windows, 2);
    scd_decision_free(fd.d);

    /* range: 0..MAX_PERSIST (0 = N) */
    p.raise_windows_warning = SCD_DECISION_MAX_PERSIST;
    assert_int_equal(scd_decision_params_check(&p), 0);
    p.raise_windows_warning = SCD_DECISION_MAX_PERSIST + 1;
    assert_int_equal(scd_decision_params_check(&p), -EINVAL);
}

/* Invalid windows are skipped: no verdict, no effect on the baseline count nor on the runs. */
static void test_invalid_windows_skipped(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.pool_windows = 1;
    p.raise_windows = 3;
    p.clear_windows = 2;
    struct feeder fd;
    feeder_init(&fd, &p, 5, 0.0096, 0.038);
    struct scd_decision_result r;
    double f[3] = {F0, F0, F0}, m[3] = {MSR0, MSR0, MSR0};
    struct scd_decision_window bad = {.f_hz = f, .msr = m, .n_valid = 3, .n_invalid = 7};

    /* invalid during the baseline does not count towards B */
    const_baseline(&fd, 2);
    bad.seq = fd.seq++;
    assert_int_equal(scd_decision_step(fd.d, &bad, &r), 0);
    assert_int_equal(r.cls, SCD_DECISION_INVALID);
    assert_string_equal(scd_decision_class_name(r.cls), "invalid");
    assert_int_equal(r.baseline_windows, 2);
    assert_int_equal(r.f.n, 3);
    assert_int_equal(r.n_invalid, 7);
    assert_false(r.f_vs_baseline.valid);
    const_baseline(&fd, 3);
    assert_true(scd_decision_baseline_ready(fd.d));

    /* scour, scour, invalid, scour: raises at the third scour verdict */
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    bad.seq = fd.seq++;
    assert_int_equal(scd_decision_step(fd.d, &bad, &r), 0);
    assert_int_equal(r.cls, SCD_DECISION_INVALID);
    assert_int_equal(r.n_events, 0);
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    /* normal, invalid, invalid, normal: clears at the second normal */
    feed_const(&fd, F0, MSR0, &r);
    for (int i = 0; i < 2; i++) {
        bad.seq = fd.seq++;
        assert_int_equal(scd_decision_step(fd.d, &bad, &r), 0);
        assert_int_equal(r.n_events, 0);
    }
    feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    /* the previous-window reference skipped the invalid ones: normal vs normal, delta 0 */
    assert_true(r.f_vs_previous.valid);
    assert_true(r.f_vs_previous.delta == 0.0);
    assert_int_equal(scd_decision_windows_seen(fd.d), 14); /* 6 + 4 + 4 steps */
    /* zero valid segments is invalid too (NULL arrays allowed then) */
    struct scd_decision_window none = {.seq = fd.seq++, .n_invalid = 10};
    assert_int_equal(scd_decision_step(fd.d, &none, &r), 0);
    assert_int_equal(r.cls, SCD_DECISION_INVALID);
    scd_decision_free(fd.d);
}

/* Rebaseline: active alerts clear at the next valid window, the next B windows become the
 * baseline, ids keep increasing. */
static void test_rebaseline_and_ids(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.pool_windows = 1;
    p.raise_windows = 2;
    p.clear_windows = 2;
    struct feeder fd;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 5);
    struct scd_decision_result r;

    /* scour raised (id 1) */
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].alert_id, 1);
    /* warming (MSR up, f down) twice: warming raises (N = 2), id 2; the scour alert is held,
     * neither agreeing nor counting against it, as f is still significantly down (a warm day
     * on a scoured bridge reads warming: scd_decision.h, "Holding a scour alert") */
    feed_const(&fd, F0 * 0.98, MSR0 * 1.05, &r);
    assert_int_equal(r.cls, SCD_DECISION_WARMING);
    assert_int_equal(r.n_events, 0);
    feed_const(&fd, F0 * 0.98, MSR0 * 1.05, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_WARMING);
    assert_int_equal(r.events[0].alert_id, 2);
    assert_int_equal(r.events[0].severity, SCD_DECISION_SEV_INFO);
    struct scd_decision_alert al;
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_SCOUR, &al), 0);
    assert_true(al.active);
    assert_int_equal(al.other_run, 0);
    /* the MSR down by less than its minimum change but significantly (f flat): held too */
    feed_const(&fd, F0, MSR0 * 0.99, &r);
    assert_int_equal(r.cls_baseline, SCD_DECISION_NORMAL); /* refilling against the episode */
    assert_int_equal(r.n_events, 0);
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_SCOUR, &al), 0);
    assert_int_equal(al.other_run, 0);
    /* back to normal: warming clears first (M = 2: the window above counted against it) */
    feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[0].alert_id, 2);
    /* then scour (the held window did not count); against the episode reference these three
     * windows read refilling (both up from the scoured state): the third raises it (N_w = 3),
     * id 3 */
    feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.n_events, 2);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[0].alert_id, 1);
    assert_int_equal(r.events[1].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[1].cls, SCD_DECISION_REFILLING);
    assert_int_equal(r.events[1].alert_id, 3);
    /* scour again: a new alert, id 4 (not 1: ids are never reused); refilling clears */
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.n_events, 2);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].alert_id, 4);
    assert_int_equal(r.events[1].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[1].alert_id, 3);
    assert_int_equal(scd_decision_next_alert_id(fd.d), 5);

    /* rebaseline on the scoured bridge: the next window clears the scour alert and starts the
     * new baseline */
    scd_decision_rebaseline(fd.d);
    assert_false(scd_decision_baseline_ready(fd.d));
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.cls, SCD_DECISION_BASELINE);
    assert_int_equal(r.baseline_windows, 1);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[0].alert_id, 4);
    for (int i = 0; i < 4; i++) {
        feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
        assert_int_equal(r.cls, SCD_DECISION_BASELINE);
        assert_int_equal(r.n_events, 0);
    }
    assert_true(r.baseline_ready);
    assert_true(r.msr_baseline.mean == SCOUR_MSR);
    /* the scoured state is the new normal */
    feed_const(&fd, SCOUR_F, SCOUR_MSR, &r);
    assert_int_equal(r.cls, SCD_DECISION_NORMAL);
    /* deeper scour against the new baseline: id 5 */
    feed_const(&fd, SCOUR_F * 0.98, SCOUR_MSR * 0.95, &r);
    feed_const(&fd, SCOUR_F * 0.98, SCOUR_MSR * 0.95, &r);
    assert_int_equal(r.cls, SCD_DECISION_SCOUR);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].alert_id, 5);
    scd_decision_free(fd.d);
}

/* Depth against a hand-computed curve: depth {0, 1, 2, 4} m, MSR {1.0, 0.95, 0.88, 0.70}
 * (relative {0, -5, -12, -30} %), f {2.0, 1.96, 1.90, 1.80} Hz (relative {0, -2, -5, -10} %).
 *   MSR -8.5 %  -> 1 + (8.5 - 5) / (12 - 5) * 1     = 1.5 m
 *   MSR -20 %   -> 2 + (20 - 12) / (30 - 12) * 2    = 2.888... m
 *   MSR -40 %   -> 4 m, beyond calibration
 *   f -3.5 %, MSR flat (masking) -> 1 + (3.5 - 2) / (5 - 2) = 1.5 m from f
 * Tolerance 1e-9 m: the relative change is computed from noise-free means (rounding ~1e-16). */
static void set_curve(struct scd_decision_params *p)
{
    const double dep[] = {0, 1, 2, 4}, msr[] = {1.0, 0.95, 0.88, 0.70},
                 f[] = {2.0, 1.96, 1.90, 1.80};
    p->n_cal = 4;
    for (int i = 0; i < 4; i++) {
        p->cal_depth_m[i] = dep[i];
        p->cal_msr[i] = msr[i];
        p->cal_f_hz[i] = f[i];
    }
}

static void test_depth_interpolation(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.pool_windows = 1;
    set_curve(&p);
    assert_int_equal(scd_decision_params_check(&p), 0);
    struct feeder fd;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 5);
    struct scd_decision_result r;

    feed_const(&fd, F0 * 0.98, MSR0 * (1 - 0.085), &r);
    assert_int_equal(r.cls, SCD_DECISION_SCOUR);
    assert_int_equal(r.depth_source, SCD_DECISION_DEPTH_MSR);
    assert_true(fabs(r.depth_m - 1.5) < 1e-9);
    assert_false(r.depth_beyond);
    feed_const(&fd, F0 * 0.98, MSR0 * (1 - 0.20), &r);
    assert_true(fabs(r.depth_m - (2.0 + 8.0 / 18.0 * 2.0)) < 1e-9);
    feed_const(&fd, F0 * 0.98, MSR0 * (1 - 0.40), &r);
    assert_true(fabs(r.depth_m - 4.0) < 1e-12);
    assert_true(r.depth_beyond);
    /* the raise event carries the depth of its window */
    assert_int_equal(r.n_events, 1);
    assert_true(fabs(r.events[0].depth_m - 4.0) < 1e-12 && r.events[0].depth_beyond);
    /* back to the baseline: against the scour episode both rise (refilling), and the scour
     * alert clears after M = 3 windows that are not scour against the baseline */
    for (int i = 0; i < 3; i++) {
        feed_const(&fd, F0, MSR0, &r);
        assert_int_equal(r.cls, SCD_DECISION_REFILLING);
        assert_int_equal(r.cls_baseline, SCD_DECISION_NORMAL);
    }
    /* events come in slot order: scour (cleared) first, then refilling (raised/updated) */
    assert_true(r.n_events >= 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_SCOUR);
    /* masking: depth from f */
    feed_const(&fd, F0 * (1 - 0.035), MSR0, &r);
    assert_int_equal(r.cls, SCD_DECISION_INDETERMINATE);
    assert_true(r.masking);
    assert_int_equal(r.depth_source, SCD_DECISION_DEPTH_F);
    assert_true(fabs(r.depth_m - 1.5) < 1e-9);
    /* warming: no depth */
    feed_const(&fd, F0 * 0.98, MSR0 * 1.05, &r);
    assert_int_equal(r.cls, SCD_DECISION_WARMING);
    assert_int_equal(r.depth_source, SCD_DECISION_DEPTH_NONE);
    scd_decision_free(fd.d);

    /* curve shape checks */
    set_curve(&p);
    p.cal_msr[2] = 0.96; /* not monotone */
    assert_int_equal(scd_decision_params_check(&p), -EINVAL);
    set_curve(&p);
    p.cal_depth_m[2] = 1.0; /* depth not strictly increasing */
    assert_int_equal(scd_decision_params_check(&p), -EINVAL);
    set_curve(&p);
    p.n_cal = 1;
    assert_int_equal(scd_decision_params_check(&p), -EINVAL);
    set_curve(&p);
    for (int i = 0; i < 4; i++)
        p.cal_f_hz[i] = 0.0; /* no f column: allowed */
    assert_int_equal(scd_decision_params_check(&p), 0);
}

/* Malformed input is rejected and changes nothing. */
/* A scoured bridge that warms, then refills (the scour episode, scd_decision.h): constant
 * segment values make every nonzero change significant, so the expected classes follow from the
 * signs alone: against the scoured state, f down / MSR up is warming and both up is refilling,
 * while against the baseline the bridge stays scoured (both down) until it is back. */
static void test_scour_episode(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.pool_windows = 1;
    struct feeder fd;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 5);
    struct scd_decision_result r;
    struct scd_decision_alert a;
    feed_const(&fd, F0 * 0.95, MSR0 * 0.86, &r); /* scour: 1st window */
    assert_int_equal(r.cls, SCD_DECISION_SCOUR);
    assert_false(r.episode);
    feed_const(&fd, F0 * 0.95, MSR0 * 0.86, &r); /* raised; the episode reference is set */
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    /* warm spell: f lower still, MSR up from the scoured state but still below the baseline */
    feed_const(&fd, F0 * 0.91, MSR0 * 0.92, &r);
    assert_int_equal(r.cls_baseline, SCD_DECISION_SCOUR);
    assert_int_equal(r.cls, SCD_DECISION_WARMING);
    assert_true(r.episode);
    assert_true(r.f_vs_episode.rel < 0 && r.msr_vs_episode.rel > 0);
    feed_const(&fd, F0 * 0.91, MSR0 * 0.92, &r); /* warming raised beside scour */
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_WARMING, &a), 0);
    assert_true(a.active);
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_SCOUR, &a), 0);
    assert_true(a.active);
    for (size_t i = 0; i < r.n_events; i++)
        if (r.events[i].cls == SCD_DECISION_WARMING) {
            assert_true(r.events[i].against_episode);
            assert_true(fabs(r.events[i].msr_change.rel - (0.92 / 0.86 - 1)) < 1e-12);
        }
    /* back to the temperature of the scoured state: no change against it, scour goes on */
    feed_const(&fd, F0 * 0.95, MSR0 * 0.86, &r);
    assert_int_equal(r.cls, SCD_DECISION_SCOUR);
    /* refilling: both up against the scoured state, and back at the baseline in the end */
    feed_const(&fd, F0 * 0.98, MSR0 * 0.95, &r);
    assert_int_equal(r.cls, SCD_DECISION_REFILLING);
    assert_int_equal(r.cls_baseline, SCD_DECISION_SCOUR);
    for (int i = 0; i < 3; i++)
        feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.cls, SCD_DECISION_REFILLING);
    assert_int_equal(r.cls_baseline, SCD_DECISION_NORMAL);
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_SCOUR, &a), 0);
    assert_false(a.active); /* cleared after M = 3 windows not scour against the baseline */
    assert_int_equal(scd_decision_alert_get(fd.d, SCD_DECISION_REFILLING, &a), 0);
    assert_true(a.active);
    /* the episode is over: the next window is judged against the baseline alone */
    feed_const(&fd, F0, MSR0, &r);
    assert_false(r.episode);
    assert_int_equal(r.cls, SCD_DECISION_NORMAL);
    scd_decision_free(fd.d);
}

static void test_bad_input(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    struct feeder fd;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 1);
    struct scd_decision_result r, keep;
    memset(&r, 0xA5, sizeof(r));
    keep = r;
    double f[NSEG], m[NSEG];
    for (int i = 0; i < NSEG; i++) {
        f[i] = F0;
        m[i] = MSR0;
    }
    struct scd_decision_window w = {.seq = fd.seq, .f_hz = f, .msr = m, .n_valid = NSEG};
    f[3] = NAN;
    assert_int_equal(scd_decision_step(fd.d, &w, &r), -EINVAL);
    f[3] = -1.0;
    assert_int_equal(scd_decision_step(fd.d, &w, &r), -EINVAL);
    f[3] = F0;
    m[4] = INFINITY;
    assert_int_equal(scd_decision_step(fd.d, &w, &r), -EINVAL);
    m[4] = MSR0;
    w.seq = fd.seq - 1; /* not increasing */
    assert_int_equal(scd_decision_step(fd.d, &w, &r), -EINVAL);
    w.seq = fd.seq;
    w.msr = NULL;
    assert_int_equal(scd_decision_step(fd.d, &w, &r), -EINVAL);
    assert_memory_equal(&r, &keep, sizeof(r));
    assert_int_equal(scd_decision_windows_seen(fd.d), 1);
    w.msr = m;
    assert_int_equal(scd_decision_step(fd.d, &w, &r), 0);
    assert_int_equal(r.baseline_windows, 2);

    /* bad params */
    struct scd_decision_params q = p;
    q.min_valid_segments = 1;
    assert_int_equal(scd_decision_set_params(fd.d, &q), -EINVAL);
    q = p;
    q.pool_windows = 0;
    assert_int_equal(scd_decision_params_check(&q), -EINVAL);
    q = p;
    q.alpha = 0.0;
    assert_int_equal(scd_decision_params_check(&q), -EINVAL);
    struct scd_decision *none = NULL;
    assert_int_equal(scd_decision_new(&q, &none), -EINVAL);
    assert_null(none);
    assert_int_equal(scd_decision_new(&p, NULL), -EINVAL);
    scd_decision_free(fd.d);
    assert_null(scd_decision_free(NULL));
}

/* Names round-trip; set_params with a smaller P trims the pool, a smaller B completes. */
static void test_names_and_set_params(void **state)
{
    (void)state;
    for (int c = 0; c < SCD_DECISION_N_CLASSES; c++) {
        enum scd_decision_class back;
        assert_int_equal(scd_decision_class_from_name(scd_decision_class_name(c), &back), 0);
        assert_int_equal(back, c);
    }
    enum scd_decision_class cls = SCD_DECISION_SCOUR;
    assert_int_equal(scd_decision_class_from_name("Scour", &cls), -EINVAL);
    assert_int_equal(cls, SCD_DECISION_SCOUR);
    enum scd_decision_test t;
    assert_int_equal(scd_decision_test_from_name("ksigma", &t), 0);
    assert_int_equal(t, SCD_DECISION_TEST_KSIGMA);
    assert_int_equal(scd_decision_test_from_name("ttest", &t), 0);
    assert_int_equal(t, SCD_DECISION_TEST_TTEST);
    assert_string_equal(scd_decision_severity_name(SCD_DECISION_SEV_CRITICAL), "critical");
    assert_string_equal(scd_decision_event_name(SCD_DECISION_EV_UPDATED), "updated");

    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.baseline_windows = 8;
    p.pool_windows = 4;
    struct feeder fd;
    feeder_init(&fd, &p, 1, 0, 0);
    const_baseline(&fd, 3);
    p.baseline_windows = 3;
    assert_int_equal(scd_decision_set_params(fd.d, &p), 0);
    assert_true(scd_decision_baseline_ready(fd.d));
    struct scd_decision_result r;
    for (int i = 0; i < 4; i++)
        feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.current_windows, 4);
    p.pool_windows = 2;
    assert_int_equal(scd_decision_set_params(fd.d, &p), 0);
    feed_const(&fd, F0, MSR0, &r);
    assert_int_equal(r.current_windows, 2);
    assert_int_equal(r.f_current.n, 2 * NSEG);
    scd_decision_free(fd.d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_four_classes),
        cmocka_unit_test(test_indeterminate_and_masking),
        cmocka_unit_test(test_statistics_defined),
        cmocka_unit_test(test_persistence_raise_clear),
        cmocka_unit_test(test_warning_raise_windows),
        cmocka_unit_test(test_invalid_windows_skipped),
        cmocka_unit_test(test_rebaseline_and_ids),
        cmocka_unit_test(test_depth_interpolation),
        cmocka_unit_test(test_scour_episode),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_names_and_set_params),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
