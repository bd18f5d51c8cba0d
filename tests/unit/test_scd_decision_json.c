/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Tests of the decision engine's state persistence (scd_decision_state_to_json / _from_json).
 * Expectations: a restored engine re-serialises to the identical string and then behaves
 * identically to the original on the same further windows (bit-identical results: the
 * independent check that nothing was lost or rounded); every corruption is rejected with
 * -EINVAL and leaves the engine exactly as it was. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "daemon/lib/scd_decision.h"
#include "daemon/lib/scd_pipeline.h"
#include "tests/unit/test_scd_decision_rng.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NSEG 10

static void step(struct scd_decision *d, struct trng *rng, uint64_t seq, double rf, double rm,
                 size_t n, struct scd_decision_result *r)
{
    double f[NSEG], m[NSEG];
    for (size_t i = 0; i < n; i++) {
        f[i] = 1.8 * (1 + rf) * (1 + 0.0096 * trng_normal(rng));
        m[i] = 1.25 * (1 + rm) * (1 + 0.038 * trng_normal(rng));
    }
    struct scd_decision_window w = {.seq = seq, .f_hz = f, .msr = m, .n_valid = n};
    assert_int_equal(scd_decision_step(d, &w, r), 0);
}

/* An engine with every part of the state populated: baseline, pool, previous, alerts active
 * and cleared, ids > 1, runs in progress. */
static struct scd_decision *busy_engine(struct trng *rng, uint64_t *seq)
{
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    struct scd_decision *d;
    assert_int_equal(scd_decision_new(&p, &d), 0);
    struct scd_decision_result r;
    for (int i = 0; i < 5; i++)
        step(d, rng, (*seq)++, 0, 0, NSEG, &r);
    for (int i = 0; i < 4; i++)
        step(d, rng, (*seq)++, -0.06, +0.15, NSEG, &r); /* warming raised */
    for (int i = 0; i < 4; i++)
        step(d, rng, (*seq)++, -0.06, -0.15, NSEG, &r); /* scour raised, warming cleared */
    step(d, rng, (*seq)++, 0, 0, 3, &r);                /* an invalid window */
    step(d, rng, (*seq)++, -0.06, -0.15, NSEG, &r);
    assert_int_equal(r.cls, SCD_DECISION_SCOUR);
    assert_true(scd_decision_next_alert_id(d) == 3);
    return d;
}

static void same_result(const struct scd_decision_result *a, const struct scd_decision_result *b)
{
    assert_int_equal(a->cls, b->cls);
    assert_int_equal(a->masking, b->masking);
    assert_int_equal(a->current_windows, b->current_windows);
    assert_int_equal(a->baseline_windows, b->baseline_windows);
    /* bit-identical doubles: exact round trip */
    assert_memory_equal(&a->f_baseline, &b->f_baseline, sizeof(a->f_baseline));
    assert_memory_equal(&a->msr_baseline, &b->msr_baseline, sizeof(a->msr_baseline));
    assert_memory_equal(&a->f_current, &b->f_current, sizeof(a->f_current));
    assert_true(a->msr_vs_baseline.stat == b->msr_vs_baseline.stat);
    assert_true(a->f_vs_previous.p == b->f_vs_previous.p);
    assert_int_equal(a->n_events, b->n_events);
    for (size_t i = 0; i < a->n_events; i++) {
        assert_int_equal(a->events[i].type, b->events[i].type);
        assert_int_equal(a->events[i].alert_id, b->events[i].alert_id);
        assert_int_equal(a->events[i].windows, b->events[i].windows);
    }
}

static void test_round_trip_exact(void **state)
{
    (void)state;
    struct trng rng, rng2;
    trng_seed(&rng, 42);
    uint64_t seq = 7;
    struct scd_decision *a = busy_engine(&rng, &seq);
    char *js = scd_decision_state_to_json(a);
    assert_non_null(js);

    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    struct scd_decision *b;
    assert_int_equal(scd_decision_new(&p, &b), 0);
    assert_int_equal(scd_decision_state_from_json(b, js), 0);
    char *js2 = scd_decision_state_to_json(b);
    assert_string_equal(js, js2);
    assert_int_equal(scd_decision_last_seq(b), seq - 1);
    assert_int_equal(scd_decision_windows_seen(b), 15);
    assert_int_equal(scd_decision_next_alert_id(b), 3);
    struct scd_decision_alert al;
    assert_int_equal(scd_decision_alert_get(b, SCD_DECISION_SCOUR, &al), 0);
    assert_true(al.active && al.alert_id == 2);

    /* the same further windows give identical results in both engines: healthy windows are
     * refilling against the scour episode (alert id 3 after N = 2) and clear scour after
     * M = 3, then warming raises a new id 4 in both */
    rng2 = rng;
    struct scd_decision_result ra, rb;
    for (int i = 0; i < 8; i++) {
        double rf = i < 4 ? 0 : -0.06, rm = i < 4 ? 0 : 0.15;
        step(a, &rng, seq, rf, rm, NSEG, &ra);
        step(b, &rng2, seq, rf, rm, NSEG, &rb);
        seq++;
        same_result(&ra, &rb);
    }
    assert_int_equal(scd_decision_next_alert_id(b), 5);
    free(js);
    free(js2);
    /* the empty state round-trips too */
    scd_decision_free(b);
    assert_int_equal(scd_decision_new(&p, &b), 0);
    js = scd_decision_state_to_json(b);
    assert_int_equal(scd_decision_state_from_json(a, js), 0);
    js2 = scd_decision_state_to_json(a);
    assert_string_equal(js, js2);
    assert_false(scd_decision_baseline_ready(a));
    free(js);
    free(js2);
    scd_decision_free(a);
    scd_decision_free(b);
}

/* Replace the first occurrence of from by to in s (into buf). */
static const char *edit(const char *s, const char *from, const char *to, char *buf, size_t cap)
{
    const char *at = strstr(s, from);
    assert_non_null(at);
    int n = snprintf(buf, cap, "%.*s%s%s", (int)(at - s), s, to, at + strlen(from));
    assert_true(n > 0 && (size_t)n < cap);
    return buf;
}

static void test_corrupt_rejected(void **state)
{
    (void)state;
    struct trng rng;
    trng_seed(&rng, 43);
    uint64_t seq = 1;
    struct scd_decision *d = busy_engine(&rng, &seq);
    char *good = scd_decision_state_to_json(d);
    assert_non_null(good);
    static char buf[16384];

    /* each edit makes the state malformed or inconsistent */
    static const struct {
        const char *from, *to, *why;
    } edits[] = {
        {"\"version\":1", "\"version\":2", "unknown version"},
        {"\"version\":1,", "", "missing key"},
        {"\"version\":1", "\"version\":1,\"extra\":0", "unknown key"},
        {"\"version\":1", "\"version\":1,\"version\":1", "duplicate key"},
        {"\"windows_seen\":", "\"windows_seen\":-", "negative count"},
        {"\"windows_seen\":", "\"windows_seen\":1e", "real where integer"},
        {"\"next_alert_id\":3", "\"next_alert_id\":2", "active id >= next id"},
        {"\"next_alert_id\":3", "\"next_alert_id\":0", "next id 0"},
        {"\"ready\":true", "\"ready\":1", "int where bool"},
        {"\"m2\":", "\"m2\":-", "negative M2"},
        {"\"mean\":", "\"mean\":\"x\"", "string where number"},
        {"\"pool\":[", "\"pool\":[7,", "pool entry not an object"},
        {"\"scour\":{", "\"scour\":{\"x\":1,", "unknown key in an alert"},
        {"\"active\":true", "\"active\":true,\"active\":false", "duplicate key in an alert"},
        {"\"alerts\":{", "\"alerts\":{\"bogus\":{},", "unknown alert class"},
        {"\"have_seq\":true", "\"have_seq\":false", "windows without a seq"},
        {"\"previous\":{\"seq\":", "\"previous\":{\"seq\":9", "previous seq beyond last_seq"},
    };
    for (size_t i = 0; i < sizeof(edits) / sizeof(edits[0]); i++) {
        const char *bad = edit(good, edits[i].from, edits[i].to, buf, sizeof(buf));
        int r = scd_decision_state_from_json(d, bad);
        if (r != -EINVAL)
            fail_msg("edit %zu (%s) returned %d", i, edits[i].why, r);
    }
    /* inconsistent numbers: the pool's seq beyond last_seq; baseline n below 2 per window;
     * f and MSR with different segment counts */
    char seqbuf[64];
    snprintf(seqbuf, sizeof(seqbuf), "\"last_seq\":%llu", (unsigned long long)(seq - 1));
    assert_int_equal(
        scd_decision_state_from_json(d, edit(good, seqbuf, "\"last_seq\":2", buf, sizeof(buf))),
        -EINVAL);
    /* every truncation is rejected (a prefix of one object is never a complete object) */
    size_t len = strlen(good);
    for (size_t k = 0; k < len; k++) {
        memcpy(buf, good, k);
        buf[k] = '\0';
        assert_int_equal(scd_decision_state_from_json(d, buf), -EINVAL);
    }
    assert_int_equal(scd_decision_state_from_json(d, "not json"), -EINVAL);
    assert_int_equal(scd_decision_state_from_json(d, "[]"), -EINVAL);
    assert_int_equal(scd_decision_state_from_json(d, NULL), -EINVAL);
    /* nothing of that touched the engine */
    char *after = scd_decision_state_to_json(d);
    assert_string_equal(good, after);
    /* and the untouched text is still accepted */
    assert_int_equal(scd_decision_state_from_json(d, good), 0);
    free(after);
    free(good);
    scd_decision_free(d);
}

/* Segment-count consistency inside summaries, on a hand-written minimal state. */
static void test_hand_written_state(void **state)
{
    (void)state;
    const char *tmpl =
        "{\"version\":1,\"windows_seen\":6,\"have_seq\":true,\"last_seq\":20,"
        "\"baseline\":{\"ready\":true,\"windows\":5,\"f\":{\"n\":%d,\"mean\":1.8,\"m2\":0.01},"
        "\"msr\":{\"n\":50,\"mean\":1.25,\"m2\":0.2}},\"clear_pending\":false,"
        "\"previous\":{\"seq\":20,\"f\":{\"n\":10,\"mean\":1.8,\"m2\":0.001},"
        "\"msr\":{\"n\":10,\"mean\":1.25,\"m2\":0.02}},"
        "\"pool\":[{\"seq\":20,\"f\":{\"n\":10,\"mean\":1.8,\"m2\":0.001},"
        "\"msr\":{\"n\":10,\"mean\":1.25,\"m2\":0.02}}],\"next_alert_id\":1,\"alerts\":{"
        "\"scour\":{\"active\":false,\"id\":0,\"raised_seq\":0,\"windows\":0,\"agree_run\":0,"
        "\"other_run\":1},"
        "\"warming\":{\"active\":false,\"id\":0,\"raised_seq\":0,\"windows\":0,\"agree_run\":0,"
        "\"other_run\":1},"
        "\"refilling\":{\"active\":false,\"id\":0,\"raised_seq\":0,\"windows\":0,\"agree_run\":0,"
        "\"other_run\":1},"
        "\"cooling\":{\"active\":false,\"id\":0,\"raised_seq\":0,\"windows\":0,\"agree_run\":0,"
        "\"other_run\":1},"
        "\"indeterminate\":{\"active\":false,\"id\":0,\"raised_seq\":0,\"windows\":0,"
        "\"agree_run\":0,\"other_run\":1}}}";
    char buf[4096];
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    struct scd_decision *d;
    assert_int_equal(scd_decision_new(&p, &d), 0);
    snprintf(buf, sizeof(buf), tmpl, 50);
    assert_int_equal(scd_decision_state_from_json(d, buf), 0);
    assert_true(scd_decision_baseline_ready(d));
    assert_int_equal(scd_decision_last_seq(d), 20);
    snprintf(buf, sizeof(buf), tmpl, 49); /* f and MSR counts differ */
    assert_int_equal(scd_decision_state_from_json(d, buf), -EINVAL);
    snprintf(buf, sizeof(buf), tmpl, 1); /* n = 1 with m2 != 0, and < 2 per window */
    assert_int_equal(scd_decision_state_from_json(d, buf), -EINVAL);
    /* a restored engine continues: the next seq must exceed 20 */
    double f[NSEG], m[NSEG];
    for (int i = 0; i < NSEG; i++) {
        f[i] = 1.8 + 0.001 * (i % 3);
        m[i] = 1.25 + 0.01 * (i % 2);
    }
    struct scd_decision_window w = {.seq = 20, .f_hz = f, .msr = m, .n_valid = NSEG};
    struct scd_decision_result r;
    assert_int_equal(scd_decision_step(d, &w, &r), -EINVAL);
    w.seq = 21;
    assert_int_equal(scd_decision_step(d, &w, &r), 0);
    assert_int_equal(r.current_windows, 2); /* the restored pool entry plus this one */
    assert_int_equal(r.f_current.n, 20);
    scd_decision_free(d);
}

static void step_const(struct scd_decision *d, uint64_t seq, double f_hz, double msr,
                       struct scd_decision_result *r)
{
    double f[NSEG], m[NSEG];
    for (int i = 0; i < NSEG; i++)
        f[i] = f_hz, m[i] = msr;
    struct scd_decision_window w = {.seq = seq, .f_hz = f, .msr = m, .n_valid = NSEG};
    assert_int_equal(scd_decision_step(d, &w, r), 0);
}

/* A state saved under the engine of before raise_windows_warning (every class raised after
 * N = 2: raise_windows_warning = 0) loads into an engine with the default N_w = 3 and goes on
 * under the new rule. Noise-free windows, P = 1, M = 3. Before: baseline, refilling x2 (raised,
 * id 1), indeterminate x1 (its agree_run 1, refilling's other_run 1), saved. After the load:
 * indeterminate at agree_run 2 raises nothing (the old engine would raise here); at 3 it raises
 * (id 2) and refilling, 3 windows of another class, clears with its id 1: the active alert and
 * both runs came through. */
static void test_state_before_warning_key(void **state)
{
    (void)state;
    struct scd_decision_params p;
    scd_pipeline_decision_defaults(&p);
    p.pool_windows = 1;
    p.raise_windows_warning = 0;
    struct scd_decision *old, *d;
    assert_int_equal(scd_decision_new(&p, &old), 0);
    struct scd_decision_result r;
    uint64_t seq = 1;
    for (int i = 0; i < 5; i++)
        step_const(old, seq++, 1.8, 1.25, &r);
    step_const(old, seq++, 1.8 * 1.02, 1.25 * 1.05, &r);
    step_const(old, seq++, 1.8 * 1.02, 1.25 * 1.05, &r);
    assert_int_equal(r.n_events, 1);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_REFILLING);
    step_const(old, seq++, 1.8 * 0.98, 1.25, &r);
    assert_int_equal(r.cls, SCD_DECISION_INDETERMINATE);
    char *json = scd_decision_state_to_json(old);
    assert_non_null(json);
    old = scd_decision_free(old);

    p.raise_windows_warning = 3;
    assert_int_equal(scd_decision_new(&p, &d), 0);
    assert_int_equal(scd_decision_state_from_json(d, json), 0);
    free(json);
    step_const(d, seq++, 1.8 * 0.98, 1.25, &r);
    assert_int_equal(r.cls, SCD_DECISION_INDETERMINATE);
    assert_int_equal(r.n_events, 0);
    step_const(d, seq++, 1.8 * 0.98, 1.25, &r);
    assert_int_equal(r.n_events, 2);
    assert_int_equal(r.events[0].type, SCD_DECISION_EV_CLEARED);
    assert_int_equal(r.events[0].cls, SCD_DECISION_REFILLING);
    assert_int_equal(r.events[0].alert_id, 1);
    assert_int_equal(r.events[1].type, SCD_DECISION_EV_RAISED);
    assert_int_equal(r.events[1].cls, SCD_DECISION_INDETERMINATE);
    assert_int_equal(r.events[1].alert_id, 2);
    assert_int_equal(r.events[1].windows, 3);
    scd_decision_free(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_exact),
        cmocka_unit_test(test_corrupt_rejected),
        cmocka_unit_test(test_hand_written_state),
        cmocka_unit_test(test_state_before_warning_key),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
