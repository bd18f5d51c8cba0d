/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Detection / false-alarm sanity check of the decision engine's DEFAULTS against DESIGN.md's
 * independent prototype figures (Decision section): per-segment COV of f 0.96 %, of MSR 3.8 %,
 * segments independent; 1.0 m of scour moves MSR by -4.9 % and f by -2.2 %; the prototype
 * (pooled baseline of 5 windows, latest 2 windows tested together) caught 1.0 m by the second
 * scoured window in ~98 % of runs with no false scour verdict in 20 000 healthy windows.
 *
 * Here the segment estimates are normal draws with those COVs (10 segments per window), not
 * FDD output: this checks the statistics and the defaults, not the dsp (issue 8 does that).
 *
 * Tolerance logic.
 * - Detection: expected power at the 2nd scoured window, from the figures above: the pooled
 *   MSR change is -4.9 % with a standard error of 3.8 % * sqrt(1/50 + 1/20) = 1.005 %, i.e.
 *   4.87 SE, against a Welch critical value of ~2.65 (df ~ 40): power ~ Phi(2.2) = 0.986 for
 *   MSR, ~1 for f (8.7 SE); the 1st scoured window adds a little. So ~98 %, as the prototype.
 *   With 500 runs the binomial standard deviation is 0.6 %; the threshold 90 % is > 10 sd
 *   below, so a correct engine cannot fail it by chance, while a loss of power (one window
 *   against one window: ~50 %, per DESIGN.md) fails it.
 * - False alarms: a false scour verdict needs both f and MSR significantly DOWN at once; at
 *   alpha = 0.01 two-sided each has probability 0.005 per window, so ~2.5e-5 per window if
 *   independent, 0.125 expected in 5000 windows; the assertion "none" holds with probability
 *   ~0.88 for an arbitrary seed, and the seed is fixed. To show the count is not zero because
 *   the test is blind, the single-quantity false "down" rates are asserted too: expected 0.5 %
 *   of windows each (25 of 5000); pooled windows and the shared baseline make consecutive
 *   windows correlated (runs of ~2-3), so the band is wide: 5..75.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"
#include "tests/unit/test_scd_decision_rng.h"

#include <stdio.h>
#include <stdlib.h>

#define NSEG    10
#define COV_F   0.0096
#define COV_MSR 0.038
#define F0      1.8
#define MSR0    1.25

static void window(struct scd_decision *d, struct trng *rng, uint64_t seq, double rf, double rm,
                   struct scd_decision_result *r)
{
    double f[NSEG], m[NSEG];
    for (int i = 0; i < NSEG; i++) {
        f[i] = F0 * (1 + rf + COV_F * trng_normal(rng));
        m[i] = MSR0 * (1 + rm + COV_MSR * trng_normal(rng));
    }
    struct scd_decision_window w = {.seq = seq, .f_hz = f, .msr = m, .n_valid = NSEG};
    assert_int_equal(scd_decision_step(d, &w, r), 0);
}

/* A new decision engine with its baseline windows fed (healthy), rng seeded with seed first;
 * *ret_seq is the next window's seq. */
static struct scd_decision *commissioned(const struct scd_decision_params *p, struct trng *rng,
                                         uint64_t seed, uint64_t *ret_seq)
{
    trng_seed(rng, seed);
    struct scd_decision *d;
    assert_int_equal(scd_decision_new(p, &d), 0);
    struct scd_decision_result r;
    uint64_t seq = 0;
    for (unsigned i = 0; i < p->baseline_windows; i++)
        window(d, rng, seq++, 0, 0, &r);
    *ret_seq = seq;
    return d;
}

/* Fraction of runs with a scour verdict at the 1st or 2nd scoured window. */
static double detection(const struct scd_decision_params *p, int runs, uint64_t seed0,
                        int *ret_alert3)
{
    int hit = 0, alert3 = 0;
    for (int run = 0; run < runs; run++) {
        struct trng rng;
        struct scd_decision_result r;
        uint64_t seq;
        struct scd_decision *d = commissioned(p, &rng, seed0 + (uint64_t)run, &seq);
        window(d, &rng, seq++, 0, 0, &r); /* one healthy monitoring window before the scour */
        bool seen = false, raised = false;
        for (int w = 0; w < 3; w++) {
            window(d, &rng, seq++, -0.022, -0.049, &r);
            if (w < 2 && r.cls == SCD_DECISION_SCOUR)
                seen = true;
            for (size_t e = 0; e < r.n_events; e++)
                if (r.events[e].cls == SCD_DECISION_SCOUR &&
                    r.events[e].type == SCD_DECISION_EV_RAISED)
                    raised = true;
        }
        hit += seen;
        alert3 += raised;
        scd_decision_free(d);
    }
    *ret_alert3 = alert3;
    return (double)hit / runs;
}

struct healthy {
    int windows, scour, f_down, msr_down, scour_alerts;
};

static void healthy(const struct scd_decision_params *p, int runs, int per_run, uint64_t seed0,
                    struct healthy *h)
{
    *h = (struct healthy){0};
    for (int run = 0; run < runs; run++) {
        struct trng rng;
        struct scd_decision_result r;
        uint64_t seq;
        struct scd_decision *d = commissioned(p, &rng, seed0 + (uint64_t)run, &seq);
        for (int w = 0; w < per_run; w++) {
            window(d, &rng, seq++, 0, 0, &r);
            h->windows++;
            h->scour += r.cls == SCD_DECISION_SCOUR;
            h->f_down += r.f_vs_baseline.direction < 0;
            h->msr_down += r.msr_vs_baseline.direction < 0;
            for (size_t e = 0; e < r.n_events; e++)
                h->scour_alerts += r.events[e].cls == SCD_DECISION_SCOUR &&
                                   r.events[e].type == SCD_DECISION_EV_RAISED;
        }
        scd_decision_free(d);
    }
}

static void test_detection_defaults(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    int alert3;
    double pd = detection(&p, 500, 0x5c0u << 20, &alert3);
    printf("# ttest defaults: 1.0 m detected by the 2nd scoured window in %.1f %% of 500 runs; "
           "scour alert raised by the 3rd in %.1f %%\n",
           100 * pd, 100.0 * alert3 / 500);
    assert_true(pd >= 0.90);

    /* the paper's rule at the equivalent k detects as well (same reasoning, z critical 2.576) */
    p.test = SCD_DECISION_TEST_KSIGMA;
    pd = detection(&p, 500, 0x5c1u << 20, &alert3);
    printf("# ksigma k=%.3f: detected by the 2nd scoured window in %.1f %%\n", p.k, 100 * pd);
    assert_true(pd >= 0.90);

    /* the design's negative example: one window against one baseline window (B = 1, P = 1)
     * catches 1.0 m only about half the time (DESIGN.md); expected power at one window: MSR
     * 4.9 / (3.8 sqrt(2/10)) = 2.9 SE against ~2.9 critical (df ~ 18): ~0.5 per window; two
     * tries sharing one baseline: measured ~0.65.
     * Asserting < 0.90 shows the 90 % threshold above separates the designs. */
    scd_pipeline_decision_defaults(&p);
    p.baseline_windows = 1;
    p.pool_windows = 1;
    pd = detection(&p, 500, 0x5c2u << 20, &alert3);
    printf("# B=1, P=1: detected by the 2nd scoured window in %.1f %%\n", 100 * pd);
    assert_true(pd < 0.90);
}

static void test_false_alarms_defaults(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    struct healthy h;
    healthy(&p, 100, 50, 0xfa15eu << 16, &h);
    printf("# healthy: %d windows, scour verdicts %d, scour alerts %d, f down %d, MSR down %d\n",
           h.windows, h.scour, h.scour_alerts, h.f_down, h.msr_down);
    assert_int_equal(h.windows, 5000);
    assert_int_equal(h.scour, 0);
    assert_int_equal(h.scour_alerts, 0);
    assert_in_range(h.f_down, 5, 75);
    assert_in_range(h.msr_down, 5, 75);

    /* optional wider sweep (not run by make check): SCD_DECISION_MC_SWEEP=R runs R x 50
     * healthy windows; expected ~0.025 false scour verdicts per 1000 (0.005^2), asserted
     * below 0.1 per 1000 (4x: the correlation of pooled windows clusters them) */
    const char *sweep = getenv("SCD_DECISION_MC_SWEEP");
    if (sweep && atoi(sweep) > 0) {
        healthy(&p, atoi(sweep), 50, 0x5eedu << 24, &h);
        printf("# sweep: %d healthy windows, %d false scour verdicts (%.3f per 1000), %d scour "
               "alerts\n",
               h.windows, h.scour, 1000.0 * h.scour / h.windows, h.scour_alerts);
        assert_true(1000.0 * h.scour / h.windows < 0.1);
    }

    /* the paper's rule at k = 2.576: same reasoning (normal instead of t quantile, scatter
     * from the baseline only: single-quantity rate ~0.5-0.6 % per direction) */
    p.test = SCD_DECISION_TEST_KSIGMA;
    healthy(&p, 100, 50, 0xfa15fu << 16, &h);
    printf("# healthy ksigma: %d windows, scour verdicts %d, scour alerts %d, f down %d, "
           "MSR down %d\n",
           h.windows, h.scour, h.scour_alerts, h.f_down, h.msr_down);
    assert_int_equal(h.scour, 0);
    assert_int_equal(h.scour_alerts, 0);
    assert_in_range(h.f_down, 5, 75);
    assert_in_range(h.msr_down, 5, 75);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_detection_defaults),
        cmocka_unit_test(test_false_alarms_defaults),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
