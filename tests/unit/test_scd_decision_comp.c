/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Decision-level tests of the compensation (scd_decision.h "Compensation"): windows built from
 * the physics table of bridge-sim modes (changes vs the healthy bridge at 10 degC: deck +8 degC:
 * f1 -0.60 %, MSR +8.07 %; pier +8 degC: f1 -1.10 %, MSR -4.65 %; scour 1.0 m: f1 -2.23 %, MSR
 * -4.83 %), taken as linear in the temperatures, with the segment scatter of the simulator (COV
 * f 0.96 %, MSR 3.8 %). A pier warmer than the deck moves f1 and the MSR the way scour does: the
 * engine without compensation calls it scour, with compensation it must not; real scour must
 * still raise the scour alert, which must not clear while the scour stays (a day of
 * temperature cycles); the state survives a restart. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"
#include "daemon/lib/scd_report.h"
#include "tests/unit/test_scd_decision_rng.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define F0   1.4247
#define MSR0 0.09488
#define NSEG 10
#define DAY  86.4 /* windows of 1000 s */

struct bridge {
    double deck, pier; /* degC */
    double scour_f, scour_msr;
};

static void feed(struct scd_decision *d, struct trng *g, uint64_t seq, const struct bridge *b,
                 struct scd_decision_result *r)
{
    double dd = b->deck - 10.0, dp = b->pier - 10.0;
    double rf = -0.0060 / 8 * dd - 0.0110 / 8 * dp + b->scour_f;
    double rm = 0.0807 / 8 * dd - 0.0465 / 8 * dp + b->scour_msr;
    double f[NSEG], m[NSEG];
    for (int i = 0; i < NSEG; i++) {
        f[i] = F0 * (1 + rf) * (1 + 0.0096 * trng_normal(g));
        m[i] = MSR0 * (1 + rm) * (1 + 0.038 * trng_normal(g));
    }
    /* S1, S3 on the deck, S2 on the pier top; the sensors scatter 0.1 degC */
    double t[3] = {b->deck + 0.1 * trng_normal(g), b->pier + 0.1 * trng_normal(g),
                   b->deck + 0.1 * trng_normal(g)};
    struct scd_decision_window w = {
        .seq = seq, .f_hz = f, .msr = m, .n_valid = NSEG, .temp_c = t, .n_temp = 3};
    assert_int_equal(scd_decision_step(d, &w, r), 0);
}

/* The daily cycle: deck 10 +- 6 degC, the pier 10 +- 3 degC, 3 h later. In the evening (k mod
 * DAY near 0.6 DAY) the deck has cooled and the pier is still warm. */
static void cycle(double k, struct bridge *b)
{
    double ph = 2.0 * M_PI * k / DAY;
    b->deck = 10.0 + 6.0 * sin(ph);
    b->pier = 10.0 + 3.0 * sin(ph - 2.0 * M_PI * 5.0 / 24.0);
}

static void params(struct scd_decision_params *p, bool comp)
{
    scd_pipeline_decision_defaults(p);
    p->comp.mode = comp ? SCD_ENVCOMP_COVARIATES : SCD_ENVCOMP_OFF;
    if (!comp)
        return;
    /* the config table's [compensation] defaults, mode covariates */
    struct scd_config cfg;
    scd_config_defaults(&cfg);
    cfg.compensation.mode = SCD_CFG_COMP_COVARIATES;
    cfg.compensation.training_h = 24; /* one day of cycles (the shipped 48 h: two) */
    cfg.compensation.range_margin_c = 1;
    scd_pipeline_decision_params(&cfg, p);
    assert_int_equal(p->comp.train_windows, 87); /* 24 h of 1000 s windows */
    assert_int_equal(p->comp.n_nodes, 3);
}

static void test_pier_warmer_than_deck(void **state)
{
    (void)state;
    struct scd_decision_params p;
    int scour_raw = 0, scour_comp = 0, scour_alerts = 0, compensated = 0, outside = 0;
    double temp_part_min = 0.0;
    for (int mode = 0; mode < 2; mode++) {
        params(&p, mode == 1);
        struct scd_decision *d;
        assert_int_equal(scd_decision_new(&p, &d), 0);
        struct trng g;
        trng_seed(&g, 42);
        struct scd_decision_result r;
        struct bridge b = {0};
        uint64_t seq = 1;
        /* commissioning: one day and a bit of cycles; then a second day */
        for (int k = 0; k < 200; k++, seq++) {
            cycle(k, &b);
            feed(d, &g, seq, &b, &r);
            if (mode == 1 && k < 87)
                assert_int_equal(r.comp.status, SCD_ENVCOMP_ST_TRAINING);
            if (getenv("DBG") && mode == 1 && k >= 87)
                print_message("k %d cls %s st %d f %.4f (raw %.4f temp %.4f p %.3g) m %.4f (raw "
                              "%.4f temp %.4f p %.3g) sd %.4f %.4f\n",
                              k, scd_decision_class_name(r.cls), r.comp.status, r.f_vs_baseline.rel,
                              r.comp.f_raw_rel, r.comp.f_temp_rel, r.f_vs_baseline.p,
                              r.msr_vs_baseline.rel, r.comp.msr_raw_rel, r.comp.msr_temp_rel,
                              r.msr_vs_baseline.p, r.comp.f_resid_sd, r.comp.msr_resid_sd);
            if (r.cls == SCD_DECISION_SCOUR && k >= 88)
                *(mode ? &scour_comp : &scour_raw) += 1;
            if (mode == 1 && k >= 87) {
                compensated += r.comp.status == SCD_ENVCOMP_ST_COMPENSATED;
                outside += r.comp.status == SCD_ENVCOMP_ST_OUTSIDE_RANGE;
                if (r.comp.status == SCD_ENVCOMP_ST_COMPENSATED)
                    temp_part_min = fmin(temp_part_min, r.comp.msr_temp_rel);
            }
            for (size_t e = 0; e < r.n_events; e++)
                if (mode == 1 && r.events[e].cls == SCD_DECISION_SCOUR && k >= 87 &&
                    r.events[e].type == SCD_DECISION_EV_RAISED)
                    scour_alerts++; /* raised (one of the training day may clear now) */
        }
        scd_decision_free(d);
    }
    print_message(
        "second day: scour verdicts, raw engine: %d of 112; compensated: %d of %d (%d outside the "
        "training range); MSR temperature part down to %.2f %%\n",
        scour_raw, scour_comp, compensated, outside, 100 * temp_part_min);
    assert_true(scour_raw >= 3); /* the problem: evenings read as scour */
    assert_int_equal(scour_comp, 0);
    assert_int_equal(scour_alerts, 0);
    assert_true(compensated >= 100);
    assert_true(temp_part_min < -0.02); /* the evening's MSR drop, explained */
}

static void test_scour_under_cycles(void **state)
{
    (void)state;
    struct scd_decision_params p;
    params(&p, true);
    struct scd_decision *d, *d2;
    assert_int_equal(scd_decision_new(&p, &d), 0);
    assert_int_equal(scd_decision_new(&p, &d2), 0);
    struct trng g;
    trng_seed(&g, 7);
    struct scd_decision_result r, r2;
    struct bridge b = {0};
    uint64_t seq = 1;
    for (int k = 0; k < 100; k++, seq++) {
        cycle(k, &b);
        feed(d, &g, seq, &b, &r);
    }
    assert_true(scd_envcomp_trained(scd_decision_envcomp(d)));
    /* 1.0 m of scour, for a full day of cycles */
    int raised_at = -1, cleared = 0, verdicts = 0, scour_verdicts = 0;
    for (int k = 100; k < 190; k++, seq++) {
        cycle(k, &b);
        b.scour_f = -0.0223;
        b.scour_msr = -0.0483;
        if (k == 150) { /* restart half-way: the state round trip */
            char *js = scd_decision_state_to_json(d);
            assert_non_null(js);
            assert_int_equal(scd_decision_state_from_json(d2, js), 0);
            char *js2 = scd_decision_state_to_json(d2);
            assert_string_equal(js, js2);
            /* restarted with another mode: the state is kept, the model retrained */
            struct scd_decision_params po = p;
            po.comp.mode = SCD_ENVCOMP_OUTPUT_ONLY;
            struct scd_decision *d3;
            assert_int_equal(scd_decision_new(&po, &d3), 0);
            assert_int_equal(scd_decision_state_from_json(d3, js), 0);
            assert_false(scd_envcomp_trained(scd_decision_envcomp(d3)));
            assert_int_equal(scd_decision_next_alert_id(d3), scd_decision_next_alert_id(d));
            struct scd_decision_alert a3;
            assert_int_equal(scd_decision_alert_get(d3, SCD_DECISION_SCOUR, &a3), 0);
            assert_true(a3.active);
            scd_decision_free(d3);
            free(js);
            free(js2);
            struct trng g2 = g;
            feed(d2, &g2, seq, &b, &r2);
        }
        feed(d, &g, seq, &b, &r);
        if (k == 150)
            assert_memory_equal(&r, &r2, sizeof(r));
        if (getenv("DBG"))
            print_message("k %d cls %s/%s st %d f %.4f (p %.3g) m %.4f (p %.3g) temp %.4f %.4f\n",
                          k, scd_decision_class_name(r.cls),
                          scd_decision_class_name(r.cls_baseline), r.comp.status,
                          r.f_vs_baseline.rel, r.f_vs_baseline.p, r.msr_vs_baseline.rel,
                          r.msr_vs_baseline.p, r.comp.f_temp_rel, r.comp.msr_temp_rel);
        if (r.cls != SCD_DECISION_INVALID) {
            verdicts++;
            scour_verdicts += r.cls_baseline == SCD_DECISION_SCOUR;
        }
        for (size_t e = 0; e < r.n_events; e++)
            if (r.events[e].cls == SCD_DECISION_SCOUR) {
                if (r.events[e].type == SCD_DECISION_EV_RAISED && raised_at < 0) {
                    raised_at = k - 100;
                    char text[400];
                    scd_report_alert_text(&r.events[e], text, sizeof(text));
                    assert_non_null(strstr(text, "against the baseline, compensated for "
                                                 "temperature"));
                    /* the alert message says so in a field of its own */
                    json_t *a = scd_report_alert(&r.events[e], NULL);
                    assert_non_null(a);
                    assert_string_equal(json_string_value(json_object_get(a, "compensation")),
                                        "compensated");
                    json_decref(a);
                }
                cleared += r.events[e].type == SCD_DECISION_EV_CLEARED;
            }
    }
    print_message("scour alert raised at monitoring window %d; %d of %d verdicts scour; cleared "
                  "%d times\n",
                  raised_at, scour_verdicts, verdicts, cleared);
    assert_true(raised_at >= 0 && raised_at <= 4);
    assert_int_equal(cleared, 0);
    assert_true(scour_verdicts >= verdicts * 9 / 10);
    struct scd_decision_alert a;
    assert_int_equal(scd_decision_alert_get(d, SCD_DECISION_SCOUR, &a), 0);
    assert_true(a.active);
    /* a rebaseline retrains */
    scd_decision_rebaseline(d);
    assert_false(scd_envcomp_trained(scd_decision_envcomp(d)));
    scd_decision_free(d);
    scd_decision_free(d2);
}

/* A trained copy of d (its state through JSON into a new engine with params p, as a restart
 * does; test_scour_under_cycles shows the copy decides as the original). */
static struct scd_decision *trained_copy(const struct scd_decision *d,
                                         const struct scd_decision_params *p)
{
    char *js = scd_decision_state_to_json(d);
    assert_non_null(js);
    struct scd_decision *c;
    assert_int_equal(scd_decision_new(p, &c), 0);
    assert_int_equal(scd_decision_state_from_json(c, js), 0);
    free(js);
    assert_true(scd_envcomp_trained(scd_decision_envcomp(c)));
    return c;
}

/* A config reload (scd_decision_set_params) of the compensation: the structural keys (mode,
 * training_h, a time constant) restart the training (return 1; the next window is training
 * window 1 of the new length, with the pool restarted), as scd_envcomp.h says; other keys and
 * unchanged parameters keep the trained model: the window after is decided exactly as by a copy of
 * the engine that had no reload. Off drops the model and the compensated pool; on again starts a
 * model that trains from the next window. */
static void test_reload(void **state)
{
    (void)state;
    struct scd_decision_params p;
    params(&p, true);
    struct scd_decision *d;
    assert_int_equal(scd_decision_new(&p, &d), 0);
    struct trng g;
    trng_seed(&g, 11);
    struct scd_decision_result r, r2;
    struct bridge b = {0};
    uint64_t seq = 1;
    int k = 0;
    for (; k < 100; k++, seq++) {
        cycle(k, &b);
        feed(d, &g, seq, &b, &r);
    }
    assert_true(scd_envcomp_trained(scd_decision_envcomp(d)));
    assert_int_equal(r.comp.status, SCD_ENVCOMP_ST_COMPENSATED);
    cycle(k, &b);

    /* unchanged parameters, and a key that does not touch the training: the same decision */
    struct scd_decision_params same = p, margin = p;
    margin.comp.range_margin_c = 1.5;
    const struct scd_decision_params *keep[] = {&same, &margin};
    for (int i = 0; i < 2; i++) {
        struct scd_decision *c = trained_copy(d, &p), *twin = trained_copy(d, keep[i]);
        assert_int_equal(scd_decision_set_params(c, keep[i]), 0);
        assert_true(scd_envcomp_trained(scd_decision_envcomp(c)));
        struct trng g1 = g, g2 = g;
        feed(c, &g1, seq, &b, &r);
        feed(twin, &g2, seq, &b, &r2);
        assert_int_equal(r.comp.status, SCD_ENVCOMP_ST_COMPENSATED);
        assert_true(r.comp.training_windows >= 87);
        assert_memory_equal(&r, &r2, sizeof(r));
        scd_decision_free(c);
        scd_decision_free(twin);
    }

    /* the structural keys: mode, training_h (87 -> 100 windows), tau_mid_h (3 -> 6 h) */
    struct scd_decision_params mode = p, train = p, tau = p;
    mode.comp.mode = SCD_ENVCOMP_OUTPUT_ONLY;
    train.comp.train_windows = 100;
    tau.comp.tau_s[1] = 6 * 3600.0;
    const struct scd_decision_params *restart[] = {&mode, &train, &tau};
    for (int i = 0; i < 3; i++) {
        struct scd_decision *c = trained_copy(d, &p);
        assert_int_equal(scd_decision_set_params(c, restart[i]), 1);
        assert_false(scd_envcomp_trained(scd_decision_envcomp(c)));
        struct trng g1 = g;
        feed(c, &g1, seq, &b, &r);
        assert_int_equal(r.comp.status, SCD_ENVCOMP_ST_TRAINING);
        assert_int_equal(r.comp.training_windows, 1);
        assert_int_equal(r.comp.training_needed, restart[i]->comp.train_windows);
        assert_int_equal(r.current_windows, 1); /* the compensated pool dropped */
        assert_int_not_equal(r.cls, SCD_DECISION_INVALID);
        scd_decision_free(c);
    }

    /* off: no model, the compensated pool dropped; on again: a model training from scratch */
    struct scd_decision_params off = p;
    off.comp.mode = SCD_ENVCOMP_OFF;
    assert_int_equal(scd_decision_set_params(d, &off), 0);
    assert_null(scd_decision_envcomp(d));
    feed(d, &g, seq++, &b, &r);
    assert_int_equal(r.comp.status, SCD_ENVCOMP_ST_OFF);
    assert_int_equal(r.current_windows, 1);
    cycle(++k, &b);
    assert_int_equal(scd_decision_set_params(d, &p), 1);
    assert_non_null(scd_decision_envcomp(d));
    feed(d, &g, seq++, &b, &r);
    assert_int_equal(r.comp.status, SCD_ENVCOMP_ST_TRAINING);
    assert_int_equal(r.comp.training_windows, 1);
    assert_int_equal(r.current_windows, 2); /* the raw pool goes on (P = 2) */
    scd_decision_free(d);
}

static void test_off_is_untouched(void **state)
{
    (void)state;
    /* comp.mode off with temperatures given: the same results as without them */
    struct scd_decision_params p;
    params(&p, false);
    struct scd_decision *a, *b;
    assert_int_equal(scd_decision_new(&p, &a), 0);
    assert_int_equal(scd_decision_new(&p, &b), 0);
    assert_null(scd_decision_envcomp(a));
    struct trng g;
    trng_seed(&g, 3);
    for (uint64_t k = 1; k < 40; k++) {
        double f[NSEG], m[NSEG], t[3] = {1, 2, 3};
        for (int i = 0; i < NSEG; i++) {
            f[i] = F0 * (1 + 0.0096 * trng_normal(&g)) * (k > 20 ? 0.98 : 1.0);
            m[i] = MSR0 * (1 + 0.038 * trng_normal(&g)) * (k > 20 ? 0.95 : 1.0);
        }
        struct scd_decision_window w1 = {.seq = k, .f_hz = f, .msr = m, .n_valid = NSEG};
        struct scd_decision_window w2 = w1;
        w2.temp_c = t;
        w2.n_temp = 3;
        w2.f2_hz = 5.6;
        struct scd_decision_result r1, r2;
        assert_int_equal(scd_decision_step(a, &w1, &r1), 0);
        assert_int_equal(scd_decision_step(b, &w2, &r2), 0);
        assert_memory_equal(&r1, &r2, sizeof(r1));
        assert_int_equal(r1.comp.status, SCD_ENVCOMP_ST_OFF);
    }
    char *ja = scd_decision_state_to_json(a);
    assert_null(strstr(ja, "compensation"));
    free(ja);
    scd_decision_free(a);
    scd_decision_free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pier_warmer_than_deck),
        cmocka_unit_test(test_scour_under_cycles),
        cmocka_unit_test(test_off_is_untouched),
        cmocka_unit_test(test_reload),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
